// Sweep YAML: names, axes, methods, depth sources, features, bounds.
#include "experiments/sweep_spec.h"
#include "fuzz/fuzz_target.h"

JANUS_FUZZ_TARGET { janus::experiments::LoadSweepSpec(janus::fuzz::WriteScratch("s.yaml", input)); }

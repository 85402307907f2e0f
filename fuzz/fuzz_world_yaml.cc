// Scene (world) YAML: route, density, rig, traverses, conditions.
#include "fuzz/fuzz_target.h"
#include "sim/world_options.h"

JANUS_FUZZ_TARGET { janus::sim::LoadWorldSpecFromString(input, "fuzz.yaml"); }

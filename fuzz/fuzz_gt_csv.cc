// Ground-truth CSV (query,ref[,ref...]) and matches CSV.
#include "analysis/ground_truth.h"
#include "analysis/metrics.h"
#include "fuzz/fuzz_target.h"

JANUS_FUZZ_TARGET {
  if (input.empty()) return;
  const auto path = janus::fuzz::WriteScratch("f.csv", input.substr(1));
  if (input[0] & 1)
    janus::ReadGroundTruthCsv(path, 8, 8);
  else
    janus::ReadMatchesCsv(path);
}

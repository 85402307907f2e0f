// The tiny learned model of the `model` fuzz target and its seeds (fuzz/make_seeds.cc):
// 32 x 32 input, stages of 2 channels, 4 output channels, a 4-long global descriptor
// (2 KB of weights), initialised with seed 1; and a whitening of it.
#pragma once

#include "matcher/learned_model.h"

namespace janus::fuzz {

inline LearnedModelInfo TinyModelInfo() {
  LearnedModelInfo info;
  info.input_width = 32;
  info.input_height = 32;
  info.widths = {2, 2, 2, 2};
  info.channels = 4;
  info.global_dims = 4;
  info.created = "2026-12-15T00:00:00Z";  // fixed, so the seed YAML is reproducible
  return info;
}

// The tiny model with a whitening of its 4-long global descriptor to 2 dims (weight 0.5), fixed
// values, so that the seed files are reproducible.
inline void AddTinyWhitening(LearnedModel& model) {
  ModelProvenance fit;
  fit.created = "2026-12-24T00:00:00Z";
  model.SetWhitening({0.1f, -0.2f, 0.3f, 0.f}, {1, 0, 0.5f, 0, 0, 1, 0, -0.5f}, 2, 0.5, fit);
}

}  // namespace janus::fuzz

// The tiny learned model of the `model` fuzz target and its seeds (fuzz/make_seeds.cc):
// 32 x 32 input, stages of 2 channels, 4 output channels, a 4-long global descriptor
// (2 KB of weights), initialised with seed 1.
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

}  // namespace janus::fuzz

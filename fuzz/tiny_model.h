// The tiny learned model of the `model` fuzz target and its seeds (fuzz/make_seeds.cc):
// 32 x 32 input, stages of 2 channels, 4 output channels, a 4-long global descriptor
// (2 KB of weights), initialised with seed 1; a whitening of it; and a facade_colour model
// with a cell VLAD.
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

// A tiny facade_colour model (colours, a tensor_mean part, the half means; dark images by their
// half means) of 4 channels, with a cell VLAD of 2 fixed unit centres: what the committed
// models are, small.
inline LearnedModelInfo TinyColourModelInfo() {
  LearnedModelInfo info = TinyModelInfo();
  info.global_head = "facade_colour";
  info.global_tensor_weight = 0.5;
  info.colour_min_luminance = 0.23;
  info.global_half_mean_weight = 0.8;
  info.global_dims = 128 + 4;
  info.global_widths = {2, 2, 2, 2};
  return info;
}

inline void AddTinyCellVlad(LearnedModel& model) {
  ModelProvenance fit;
  fit.created = "2026-12-24T00:00:00Z";
  model.SetCellVlad({1, 0, 0, 0, 0, 0.6f, 0.8f, 0}, 2, 30, 0.1, 0.5, fit);
}

// A VLAD context on the tiny colour model with a cell VLAD: 2 axes of its 2 x 4 VLAD values.
inline void AddTinyVladProjection(LearnedModel& model) {
  ModelProvenance fit;
  fit.created = "2026-12-24T00:00:00Z";
  model.SetVladProjection(std::vector<float>(8, 0.f), {1, 0, 0, 0, 0, 0, 0, 0, 0, 0.6f, 0.8f, 0, 0, 0, 0, 0}, 2, 0.1,
                          fit);
}

// A condition gate on the tiny colour model with a cell VLAD that fires on every bright image.
inline void AddTinyGate(LearnedModel& model) {
  ModelProvenance fit;
  fit.created = "2026-12-24T00:00:00Z";
  const std::vector<double> zero(kConditionFeatures, 0.0), one(kConditionFeatures, 1.0);
  model.SetGate("dawn_winter", zero, one, zero, 1.0, {1, 1, 2, 0.5, 1, 3}, fit);
}

}  // namespace janus::fuzz

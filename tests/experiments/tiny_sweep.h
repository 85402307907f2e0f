// The tiny sweep shared by the experiments tests: scenes/tiny.yaml rendered once, a sweep over
// it (2 query traverses, 2 depth sources, a 3 x 3 x 2 grid), a tiny learned model, small colour
// models and a noise image.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "matcher/learned_model.h"
#include "tests/test_util.h"

namespace janus::testing_util {

// The tiny learned model of the experiments tests (tensor_mean head): the tiny scene is
// 160x120, resized to 160x128 (multiples of 16); stages of 8-32 channels, C = 32, a 16-long
// global descriptor.
inline LearnedModelInfo TinyLearnedModel() {
  LearnedModelInfo m;
  m.input_width = 160;
  m.input_height = 128;
  m.widths = {8, 16, 16, 32};
  m.channels = 32;
  m.global_dims = 16;
  return m;
}

// A small facade_colour model with a tensor_mean part: 6 x 4 cells of 8 channels at 96 x 64, the
// colour branch's stages as small (the committed models' kind, small).
inline LearnedModelInfo SmallColourModelInfo() {
  LearnedModelInfo info;
  info.input_width = 96;
  info.input_height = 64;
  info.widths = {4, 4, 8, 8};
  info.channels = 8;
  info.global_head = "facade_colour";
  info.global_tensor_weight = 0.5;
  info.global_dims = 128 + 8;
  info.global_widths = {4, 4, 8, 8};
  return info;
}

// SmallColourModelInfo as the committed models are made beside their colours: dark images
// (mean luminance below 0.23) by their half means alone, the half means weighted 0.8.
inline LearnedModelInfo SmallColourHalfMeanModelInfo() {
  LearnedModelInfo info = SmallColourModelInfo();
  info.colour_min_luminance = 0.23;
  info.global_half_mean_weight = 0.8;
  return info;
}

// A 96 x 64 image of uniform noise (cv::RNG seeded with `seed`) times `brightness`.
inline cv::Mat NoiseImage(int seed, double brightness) {
  cv::Mat img(64, 96, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 255);
  return img * brightness;
}

// Renders scenes/tiny.yaml into `folder` with the janus binary (ASSERTs success).
inline void GenerateTinyDataset(const std::filesystem::path& folder) {
  const auto r = RunJanus("-q generate " + (SourceDir() / "scenes/tiny.yaml").string() + " -o " +
                          folder.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// Writes the tiny sweep YAML over `dataset` to `path`; `extra` is appended verbatim
// (e.g. "threads: 2\n").
inline void WriteTinySweep(const std::filesystem::path& path, const std::filesystem::path& dataset,
                           const std::string& output, const std::string& extra) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << "name: tiny\n"
                      << "dataset: " << dataset.string() << "\n"
                      << "output: " << output << "\n"
                      << "reference: {traverse: forward_summer, camera: rear}\n"
                      << "queries:\n"
                      << "  - {traverse: forward_summer, camera: front}\n"
                      << "  - {traverse: backward_night, camera: front}\n"
                      << "features: {type: builtin, builtin: {channels: 32, working_width: 160}}\n"
                      << "vlad: {num_clusters: 8}\n"
                      << "top_n: 3\n"
                      << "methods: [seq2single, netvlad_top1]\n"
                      << "depth_sources:\n"
                      << "  - {name: gt, type: gt}\n"
                      << "  - {name: noisy, type: noisy, noisy: {models: [{type: multiplicative_gaussian, severity: 0.2}]}}\n"
                      << "depth_threshold_m: [5, 15, 40]\n"
                      << "seq_len: [1, 3, 4]\n"
                      << "frame_skip: [1, 2]\n"
                      << "radius_m: 10\n"
                      << "radii_m: [0, 10, 25]\n"
                      << extra;
}

}  // namespace janus::testing_util

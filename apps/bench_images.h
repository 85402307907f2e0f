// What `janus bench features` and `janus bench depth` share: the image size, frame count
// and worker options, and the seeded synthetic images both measure on.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/rng.h"

namespace janus::apps {

struct BenchImageArgs {
  int width = 320, height = 240;      // Image size, pixels.
  int frames = 200;                   // Frames per measurement.
  std::vector<int> threads = {1, 2};  // Worker counts to measure.
};

inline void AddBenchImageOptions(CLI::App* cmd, BenchImageArgs* a) {
  cmd->add_option("--width", a->width, "Image width (default 320)");
  cmd->add_option("--height", a->height, "Image height (default 240)");
  cmd->add_option("--frames", a->frames, "Frames per measurement (default 200)");
  cmd->add_option("--threads", a->threads, "Worker counts to measure (default 1 2)");
}

// InputError ("<who>: --width/--height must be in [16, 8192]", likewise --frames).
inline void CheckBenchImageArgs(const BenchImageArgs& a, const std::string& who) {
  if (a.width < 16 || a.height < 16 || a.width > 8192 || a.height > 8192)
    JANUS_INPUT_ERROR(who << ": --width/--height must be in [16, 8192]");
  if (a.frames < 1 || a.frames > 100000) JANUS_INPUT_ERROR(who << ": --frames must be in [1, 100000]");
}

// 8 distinct seeded BGR images with structure at several scales (blurred noise).
inline std::vector<cv::Mat> SeededBenchImages(int width, int height) {
  std::vector<cv::Mat> images;
  Rng rng(5);
  for (int i = 0; i < 8; ++i) {
    cv::Mat img(height, width, CV_8UC3);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols * 3; ++x) img.ptr<uint8_t>(y)[x] = static_cast<uint8_t>(rng.UniformInt(0, 255));
    cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0 + i);
    images.push_back(img);
  }
  return images;
}

}  // namespace janus::apps

// What every `janus train` run shares (features and depth): where its data and model go,
// how long it runs, checkpoints, threads and seed, and the summary it returns. Free of
// libtorch (experiments/train_common.h has the shared training machinery).
#pragma once

#include <filesystem>
#include <vector>

namespace janus::experiments {

// The options of a training run that do not depend on what is trained; TrainFeaturesOptions
// and TrainDepthOptions add theirs (and their `model` description).
struct TrainRunOptions {
  std::vector<std::filesystem::path> datasets;  // Training datasets (rendered from scenes/train).
  std::filesystem::path validation;   // Held-out training-side dataset for validation ("" = none).
  std::filesystem::path output;       // Model YAML to write (the .pt goes beside it).
  std::filesystem::path checkpoint_dir;  // "" = <output without extension>.ckpt
  bool resume = false;                // Continue from the checkpoint in checkpoint_dir.
  // Start from the parameters of these model YAMLs where names and shapes agree, a later one
  // over an earlier one (the rest freshly initialised); none = fresh. Ignored when resuming.
  std::vector<std::filesystem::path> init_from;
  // With init_from: each tensor the mean of the init_from models that have it (same name and
  // shape) instead of the last one's, a model soup of runs from one starting point.
  bool init_average = false;
  long steps = 3000;                  // Optimiser steps in all (a resumed run continues to this).
  double max_minutes = 0;             // Stop early (checkpoint + model) after this wall time; 0 = off.
  int checkpoint_every = 100;         // Steps between checkpoints.
  int threads = 0;                    // libtorch threads (0 = all cores).
  unsigned long long seed = 1;        // Seed of initialisation, sampling and augmentation.
};

// What a training run returns; Point is its validation record.
template <class Point>
struct TrainRunSummary {
  long first_step = 0;        // 0, or where a resumed run started.
  long steps = 0;             // Step reached.
  double first_loss = 0;      // Mean loss of the first 10 steps of this run.
  double last_loss = 0;       // Mean loss of the last 10 steps of this run.
  double seconds = 0;         // Wall time of this run.
  bool interrupted = false;   // Stopped by SIGINT/SIGTERM or max_minutes.
  std::vector<Point> validation;
  std::filesystem::path model;  // The written model YAML.
};

}  // namespace janus::experiments

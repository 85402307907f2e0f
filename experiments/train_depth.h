// `janus train depth`: learns a DepthModel (matcher/depth/depth_model.h), monocular log depth
// from one RGB image, on rendered datasets with ground-truth depth for every frame (all
// conditions, front and rear cameras; docs/depth_and_baselines.md).
//
// Each step draws `batch` frames uniformly over every (traverse, camera, frame) of the
// training datasets, each mirrored left-right with probability 1/2 and photometrically
// augmented (experiments/train_common.h). Loss per image, on the pixels with gt depth in
// (0, max_depth_m] (sky, missing and farther pixels are masked out of it):
//  - scale-invariant log loss (Eigen et al., NIPS 2014): mean(e^2) - lambda mean(e)^2 with
//    e = log pred - log gt;
//  - edge-aware smoothness (Godard et al., CVPR 2017) of the log depth:
//    mean(|d_x z| exp(-|d_x I|)) + the same in y, I the image in [0, 1] (channel mean);
//  - a far hinge on sky (label 1) and beyond-max pixels: mean(relu(log(0.9 max) - z)), so the
//    net learns that they are far without regressing a depth the gt does not have.
// Determinism, progress, checkpoints, resume and Ctrl-C as `janus train features`: batches
// and augmentation come from janus's Rng seeded by (seed, step); weights reproduce for a seed
// at a fixed thread count.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "experiments/train_run.h"
#include "matcher/depth/depth_model.h"

namespace janus::experiments {

struct TrainDepthOptions : TrainRunOptions {
  int batch = 8;                      // Images per step.
  double learning_rate = 1e-3;        // Adam, cosine decay to 1 % after 5 % warm-up.
  double si_lambda = 0.5;             // Lambda of the scale-invariant loss (0 = plain log L2, 1 = fully scale-invariant).
  double smoothness_weight = 1e-3;    // Weight of the edge-aware smoothness term.
  double far_weight = 0.1;            // Weight of the far hinge on sky / beyond-max pixels.
  bool augment = true;                // Photometric augmentation.
  bool flip = true;                   // Mirror half of the images left-right.
  int validate_every = 500;           // Steps between validations (0 = only at the end).
  int validation_frames = 200;        // Frames of the validation dataset, evenly spaced.
  double validation_max_depth_m = 50; // Validation metrics on gt in (0, this], after median scaling.
  DepthModelInfo model;               // Architecture; provenance is filled in here.
  void Check() const;
};

// Depth quality on validation frames after per-frame median scaling (gt in (0, max]).
struct DepthValidationPoint {
  long step = 0;
  double abs_rel = 0, rmse = 0, delta1 = 0;  // All frames.
  double abs_rel_day = 0, delta1_day = 0;    // Frames of day conditions (condition_params night < 0.5).
  double abs_rel_night = 0, delta1_night = 0;
  double abs_rel_metric = 0;                 // Without median scaling (the network's metric output).
  int frames = 0;
};

using TrainDepthSummary = TrainRunSummary<DepthValidationPoint>;

TrainDepthSummary TrainDepth(const TrainDepthOptions& options);

}  // namespace janus::experiments

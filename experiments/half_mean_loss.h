// The half-mean place loss of `janus train features` (TrainFeaturesOptions::half_mean_weight):
// place-level supervision of the descriptor that the learned model's cell_half_mean_weight and
// global_half_mean_weight keys build at inference, the mean of each image half's cells. A
// front view shows the facades a rear view showed, in the other half; so A's half means must
// rank its pair's B, halves exchanged, above the batch's other B's and frame negatives.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace janus::experiments {

// [N, C, rows, cols] dense tensors -> [N, 2C]: [left, right] / sqrt(2), each the L2-normalised
// mean of its image half's L2-normalised cells (an odd middle column in neither half), as
// LearnedModel computes them at inference; so the descriptor has unit length.
torch::Tensor HalfMeanDescriptors(const torch::Tensor& dense);

// InfoNCE of half-mean descriptors hm [P + X, 2C]: the P anchors (A's), then X candidates whose
// first P are the anchors' positives (candidate p for row p). exchange[x] turns candidate x's
// halves round (its pair's cameras look in opposite directions). `valid` [P, X] bool, if
// defined, says which candidates row p may rank (its positive and frames far enough from it).
torch::Tensor HalfMeanPlaceLoss(const torch::Tensor& hm, long P, const std::vector<uint8_t>& exchange,
                                const torch::Tensor& valid, double temperature);

}  // namespace janus::experiments

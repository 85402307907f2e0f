// The frame loss of `janus train features` (TrainFeaturesOptions::frame.weight): seq2single's
// own decision as a training signal. A query frame A's score against a reference-side frame X
// is the mean over A's cells of the highest cosine to X's cells closer than a depth threshold
// (seq2single's depth filter on the reference keypoints); A must score its pair's B above the
// other frames of the batch (InfoNCE).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

namespace janus::experiments {

// What the frame loss needs besides the tensors: which cells of each reference-side frame
// (the pairs' B's, then the negatives) are near, and which of those frames may serve as a
// candidate for each A.
struct FrameBatch {
  torch::Tensor near;   // [P + N, cells] bool.
  torch::Tensor valid;  // [P, P + N] bool: the positive (column p for row p), or a frame far enough from A.
  long negatives = 0;   // N.
};

// The cells (row-major, `stride` pixels square) of a CV_32FC1 depth image whose centre pixel
// is closer than depth_m (NaN, infinite, zero and negative depths are not near), their columns
// mirrored when `flipped`; fewer than 4 such cells: every cell with a finite positive depth;
// fewer than 4 of those: every cell (a frame always has cells to match).
std::vector<uint8_t> NearCells(const cv::Mat& depth, int stride, bool flipped, double depth_m);

// desc: [2P + N, cells, C] L2-normalised cell descriptors, A's, B's, then the negatives.
// Cross-entropy of the scores / temperature over the valid columns, B_p the target of A_p.
torch::Tensor FrameLoss(const torch::Tensor& desc, const FrameBatch& batch, double temperature);

}  // namespace janus::experiments

// Per-channel keypoints of a dense tensor (Garg et al., ICRA 2019, section III-A).
//
// Keypoint k of a frame is the spatial argmax of channel k (first maximum in row-major order,
// as numpy.argmax) for each of the tensor's keypoint channels (TensorView::KeypointChannels(),
// all C unless a model extends its cells); its descriptor is the C-vector at that cell,
// L2-normalised, so keypoints
// of two frames correspond by channel index and compare by cosine distance. Computed once per
// frame: the argmax cell of every channel and the inverse norm of every cell, so the
// normalised descriptor of keypoint k is tensor.Cell(cell[k]) * inv_norm[cell[k]] and the
// (possibly memory-mapped) tensor is never copied.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "matcher/dense_tensor.h"

namespace janus {

struct FrameKeypoints {
  int rows = 0;                  // Grid rows of the tensor.
  int cols = 0;                  // Grid columns.
  int channels = 0;              // K, the number of keypoints (the tensor's keypoint channels).
  int dims = 0;                  // C, the descriptor's length (the tensor's channels; >= K).
  std::vector<int32_t> cell;     // [K] argmax cell (row * cols + col) of channel k.
  std::vector<float> inv_norm;   // [rows * cols] 1 / L2 norm of each cell's C-vector; 0 for a zero vector.
  std::vector<int32_t> order;    // [K] channels sorted by cell (stable): the cache-friendly visit order.

  int Row(int k) const { return cell[k] / cols; }
  int Col(int k) const { return cell[k] % cols; }
  // Writes keypoint k's normalised descriptor (dims floats) of `tensor` into `out`.
  void Descriptor(const TensorView& tensor, int k, float* out) const;
};

FrameKeypoints ComputeKeypoints(const TensorView& tensor);

// Cosine distance 1 - <a, b> between keypoint k of frame a and keypoint k of frame b, for
// every channel k: out[k]. A zero descriptor has cosine 0 with anything (distance 1).
// Both tensors must have the same channel and keypoint-channel counts (checked by the caller);
// out holds ka.channels values.
// With `b_depth` (frame b's keypoint depths), channels whose b keypoint fails the depth
// filter (!(0 < depth < max_depth_m)) are not computed (out[k] = 1): seq2single never reads
// them for that threshold.
void KeypointDistances(const TensorView& a, const FrameKeypoints& ka, const TensorView& b,
                       const FrameKeypoints& kb, float* out, const float* b_depth = nullptr,
                       double max_depth_m = 0);

struct KeypointDepthOptions {
  // false: pixel (floor(row * H / rows), floor(col * W / cols)) as the reference code does;
  // true: the cell centre (floor((row + 0.5) * H / rows), floor((col + 0.5) * W / cols)).
  bool sample_cell_centre = false;
};

// Pixel (x = column, y = row) of the depth map of size W x H sampled for grid cell (row, col).
cv::Point KeypointPixel(int row, int col, int rows, int cols, int width, int height,
                        const KeypointDepthOptions& options);

// Depth (metres, 0 = no return) of every keypoint: out[k] = depth_m at KeypointPixel of
// keypoint k. depth_m is CV_32FC1. InputError naming `what` if the map is not CV_32FC1, is
// smaller than the grid, or holds a negative or non-finite value at a sampled pixel;
// if expected_size is non-empty, the map must have exactly that size.
std::vector<float> KeypointDepths(const FrameKeypoints& keypoints, const cv::Mat& depth_m,
                                  const KeypointDepthOptions& options, const std::string& what,
                                  cv::Size expected_size = cv::Size());

}  // namespace janus

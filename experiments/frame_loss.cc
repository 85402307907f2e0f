#include "experiments/frame_loss.h"

#include <cmath>

namespace F = torch::nn::functional;

namespace janus::experiments {

std::vector<uint8_t> NearCells(const cv::Mat& depth, int stride, bool flipped, double depth_m) {
  const int rows = depth.rows / stride, cols = depth.cols / stride;
  std::vector<uint8_t> near(static_cast<size_t>(rows) * cols, 0), valid(near.size(), 0);
  int n_near = 0, n_valid = 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const float z = depth.at<float>(r * stride + stride / 2, c * stride + stride / 2);
      const int cell = r * cols + (flipped ? cols - 1 - c : c);
      if (std::isfinite(z) && z > 0) {
        valid[cell] = 1;
        ++n_valid;
        if (z < depth_m) near[cell] = 1, ++n_near;
      }
    }
  if (n_near >= 4) return near;
  if (n_valid >= 4) return valid;
  return std::vector<uint8_t>(near.size(), 1);
}

torch::Tensor FrameLoss(const torch::Tensor& desc, const FrameBatch& batch, double temperature) {
  const long P = batch.valid.size(0), X = batch.valid.size(1), cells = desc.size(1), C = desc.size(2);
  const torch::Tensor a = desc.slice(0, 0, P).reshape({P * cells, C});
  const torch::Tensor x = desc.slice(0, P, P + X).reshape({X * cells, C});
  torch::Tensor cosine = a.mm(x.t()).view({P, cells, X, cells});
  cosine = cosine.masked_fill(batch.near.logical_not().view({1, 1, X, cells}), -2.0);
  const torch::Tensor score = std::get<0>(cosine.max(3)).mean(1);  // [P, X]
  const torch::Tensor logits = (score / temperature).masked_fill(batch.valid.logical_not(), -1e9);
  return F::cross_entropy(logits, torch::arange(P, torch::kLong));
}

}  // namespace janus::experiments

// The libtorch module of a LearnedModel (matcher/learned_model.h). Included only by the
// files that run or train it, so the rest of janus compiles without torch headers.
#pragma once

#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "matcher/learned_model.h"

namespace janus {

// janus-fcn-v1: four stride-2 stages of 3x3 convolutions with ReLU (stages 1-2 one
// convolution, stage 3 two, stage 4 a strided and a dilated one for context), then a 1x1
// projection to C channels (no ReLU: the dense tensor). Global head: the mean of the
// L2-normalised cell descriptors, per-channel standardisation (BatchNorm without affine:
// batch statistics in training, running ones at inference), a linear layer, L2.
struct LearnedNetImpl : torch::nn::Module {
  explicit LearnedNetImpl(const LearnedModelInfo& info);
  // [B, 3, H, W] normalised RGB -> [B, C, H/16, W/16].
  torch::Tensor Dense(torch::Tensor x);
  // tensor_mean head: [B, C, h, w] dense tensor -> [B, D], rows L2-normalised.
  torch::Tensor Global(const torch::Tensor& dense);
  // image_halves head: [B, 3, H, W] normalised RGB -> [B, D] = [left, right] / sqrt(2),
  // each half L2-normalised.
  // weight_logits (optional): the per-cell pooling weights before softplus, [B, 1, h, w]
  // (what --attention-weight supervises).
  // pooling_weights (optional, [B, 1, h, w]): pool with these instead of the learned weights
  // (training with the ground-truth attention, --attention-teacher).
  torch::Tensor GlobalOfImage(const torch::Tensor& x, torch::Tensor* weight_logits = nullptr,
                              const torch::Tensor* pooling_weights = nullptr);
  // The image_halves branch's cell grid (rows, cols) for an input of height x width.
  static std::pair<long, long> GlobalGrid(long height, long width);
  // The image_halves branch's parameters (what `janus train features --train global` trains).
  std::vector<torch::Tensor> GlobalBranchParameters();

  torch::nn::Sequential body{nullptr};
  torch::nn::Conv2d head{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};  // Standardises the pooled vector (no affine).
  torch::nn::Linear proj{nullptr};
  // image_halves branch (registered only for that head).
  torch::nn::Sequential gbody{nullptr};
  torch::nn::Conv2d gdesc{nullptr};    // 1x1: per-cell descriptor.
  torch::nn::InstanceNorm2d gnorm{nullptr};  // global_cell_norm instance: per channel over the image (no affine).
  torch::Tensor gcentre;                      // global_cell_norm running_mean: the subtracted mean.
  torch::nn::Conv2d gweight{nullptr};  // 1x1: per-cell pooling weight (softplus).
};
TORCH_MODULE(LearnedNet);

class LearnedNetHolder {
 public:
  explicit LearnedNetHolder(const LearnedModelInfo& info) : net(info) {}
  LearnedNet net;
};

// [B, 2D] -> [B, 2D] with the halves exchanged: what a view from the opposite direction
// would give for the same place.
torch::Tensor SwapHalves(const torch::Tensor& g);

// Images (CV_8UC3 BGR or CV_8UC1, any size) -> [B, 3, input_height, input_width] float,
// resized (INTER_AREA), RGB, (x / 255 - mean) / std.
torch::Tensor ImagesToInput(const std::vector<cv::Mat>& images, const LearnedModelInfo& info);

}  // namespace janus

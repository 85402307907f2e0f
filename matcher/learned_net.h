// The libtorch module of a LearnedModel (matcher/learned_model.h). Included only by the
// files that run or train it, so the rest of janus compiles without torch headers.
#pragma once

#include <string>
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
  // facade_colour head: the same signature; the descriptor is the per-half hue-saturation
  // histogram weighted by sigmoid(weight_logits) (pooling_weights replace it, as above).
  // The image branch's cell grid (rows, cols) for an input of height x width (global_head
  // image_halves or facade_colour).
  static std::pair<long, long> GlobalGrid(const std::string& global_head, long height, long width);
  // The image branch's parameters (what `janus train features --train global` trains).
  std::vector<torch::Tensor> GlobalBranchParameters();
  // facade_colour: the descriptor from the half-resolution input and the branch's features.
  torch::Tensor FacadeColour(const torch::Tensor& small, const torch::Tensor& f, torch::Tensor* weight_logits,
                             const torch::Tensor* pooling_weights);

  torch::nn::Sequential body{nullptr};
  torch::nn::Conv2d head{nullptr};
  torch::nn::BatchNorm1d norm{nullptr};  // Standardises the pooled vector (no affine).
  torch::nn::Linear proj{nullptr};
  // image_halves branch (registered only for that head).
  torch::nn::Sequential gbody{nullptr};
  torch::nn::Conv2d gdesc{nullptr};    // 1x1: per-cell descriptor.
  torch::nn::InstanceNorm2d gnorm{nullptr};  // global_cell_norm instance: per channel over the image (no affine).
  torch::Tensor gcentre;                      // global_cell_norm running_mean: the subtracted mean.
  torch::nn::Conv2d gweight{nullptr};  // 1x1: per-cell pooling weight (softplus; facade_colour: sigmoid).
  bool facade_colour = false;          // global_head facade_colour.
  torch::Tensor rgb_mean, rgb_std;     // facade_colour: [1, 3, 1, 1], to undo the input normalisation.
  bool grey_world = false;             // facade_colour: colour_balance grey_world.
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

// The libtorch module of a DepthModel (matcher/depth/depth_model.h). Included only by the
// files that run or train it.
#pragma once

#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

#include "matcher/depth/depth_model.h"

namespace janus {

// janus-depth-unet-v1. Input: normalised RGB plus one channel of the pixel row in [-1, 1]
// (the ground plane makes depth mostly a function of the row for a fixed camera height).
// Encoder: four stride-2 stages (widths w0..w3), each a strided 3x3 convolution and a 3x3
// convolution with ReLU (the last one dilated by 2 for context). Decoder: per level, bilinear
// upsampling to the skip's size, concatenation with the encoder stage of that size, one 3x3
// convolution with ReLU; at full resolution the skip is the input and the width head_width.
// A 3x3 convolution gives z; log depth = log min + sigmoid(z) (log max - log min).
struct DepthNetImpl : torch::nn::Module {
  explicit DepthNetImpl(const DepthModelInfo& info);
  // [B, 3, H, W] normalised RGB -> [B, 1, H, W] log depth (natural log of metres).
  torch::Tensor Forward(const torch::Tensor& rgb);

  torch::nn::ModuleList encoder{nullptr};  // 4 x Sequential(conv s2, relu, conv, relu).
  torch::nn::ModuleList decoder{nullptr};  // 4 x conv (levels 2, 1, 0, full resolution).
  torch::nn::Conv2d out{nullptr};
  double log_min = 0, log_max = 0;
};
TORCH_MODULE(DepthNet);

class DepthNetHolder {
 public:
  explicit DepthNetHolder(const DepthModelInfo& info) : net(info) {}
  DepthNet net;
};

// Images (CV_8UC3 BGR or CV_8UC1, any size) -> [B, 3, input_height, input_width] float,
// resized (INTER_AREA), RGB, (x / 255 - mean) / std.
torch::Tensor DepthImagesToInput(const std::vector<cv::Mat>& images, const DepthModelInfo& info);

}  // namespace janus

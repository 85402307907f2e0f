#include "matcher/learned_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/io.h"
#include "core/options.h"
#include "core/rng.h"
#include "matcher/learned_net.h"
#include "matcher/torch_model_file.h"

namespace fs = std::filesystem;

namespace janus {
namespace {

constexpr const char* kFormat = "janus-learned-features";
constexpr int kFormatVersion = 1;
// facade_colour: hue x saturation bins per image half.
constexpr int kHueBins = 16, kSaturationBins = 4, kFacadeColourBins = kHueBins * kSaturationBins;

torch::nn::Conv2d Conv(int in, int out, int stride, int dilation = 1) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3)
                               .stride(stride)
                               .padding(dilation)
                               .dilation(dilation));
}

}  // namespace

std::string LearnedWeightsId(const std::string& bytes) { return WeightsId(bytes); }

int64_t LearnedModelInfo::NumValues() const {
  const auto& w = widths;
  auto conv = [](int64_t in, int64_t out, int64_t k) { return in * out * k * k + out; };
  const int64_t trunk = conv(3, w[0], 3) + conv(w[0], w[1], 3) + conv(w[1], w[2], 3) + conv(w[2], w[2], 3) +
                        conv(w[2], w[3], 3) + conv(w[3], w[3], 3) + conv(w[3], channels, 1);
  if (global_head == "tensor_mean")  // Batch norm (mean, variance, count) + linear.
    return trunk + 2 * int64_t{channels} + 1 + int64_t{channels} * global_dims + global_dims;
  // Branch: bias-free convolutions, each with a group norm (weight + bias), then the 1x1
  // descriptor (no bias) and weight convolutions.
  const auto& g = global_widths;
  auto stage = [](int64_t in, int64_t out) { return in * out * 9 + 2 * out; };
  if (global_head == "facade_colour") {  // Five stages and the 1x1 weight; no descriptor convolution.
    const int64_t tensor_dims = global_dims - 2 * kFacadeColourBins;  // The tensor_mean part, if any.
    const int64_t tensor_head =
        tensor_dims > 0 ? 2 * int64_t{channels} + 1 + int64_t{channels} * tensor_dims + tensor_dims : 0;
    return trunk + stage(3, g[0]) + stage(g[0], g[1]) + stage(g[1], g[2]) + stage(g[2], g[3]) + stage(g[3], g[3]) +
           g[3] + 1 + tensor_head;
  }
  const int64_t centre = global_cell_norm == "running_mean" ? global_dims / 2 : 0;  // The running-mean buffer.
  return trunk + stage(3, g[0]) + stage(g[0], g[1]) + stage(g[1], g[2]) + stage(g[2], g[3]) + stage(g[3], g[3]) +
         int64_t{g[3]} * (global_dims / 2) + g[3] + 1 + centre;
}

void LearnedModelInfo::Check() const {
  JANUS_CHECK_OPTION(LearnedModelInfo, architecture, architecture == "janus-fcn-v1");
  JANUS_CHECK_OPTION(LearnedModelInfo, input_width, input_width >= 32 && input_width <= 4096 && input_width % 16 == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, input_height, input_height >= 32 && input_height <= 4096 && input_height % 16 == 0);
  // Of [0, 1] pixels: bounded so the per-pixel scale 1 / (255 std) fits a float.
  JANUS_CHECK_OPTION(LearnedModelInfo, mean, mean.size() == 3 && std::all_of(mean.begin(), mean.end(), [](double m) {
                       return std::abs(m) <= 1e3;
                     }));
  JANUS_CHECK_OPTION(LearnedModelInfo, std, std.size() == 3 && std::all_of(std.begin(), std.end(), [](double s) {
                       return s >= 1e-6 && s <= 1e3;
                     }));
  JANUS_CHECK_OPTION(LearnedModelInfo, widths,
                     widths.size() == 4 && std::all_of(widths.begin(), widths.end(), [](int w) {
                       return w >= 1 && w <= 4096;
                     }));
  JANUS_CHECK_OPTION(LearnedModelInfo, channels, channels >= 1 && channels <= 4096);
  JANUS_CHECK_OPTION(LearnedModelInfo, stride, stride == 16);
  JANUS_CHECK_OPTION(LearnedModelInfo, global_dims, global_dims >= 1 && global_dims <= 8192);
  JANUS_CHECK_OPTION(LearnedModelInfo, global_head,
                     global_head == "tensor_mean" || global_head == "image_halves" || global_head == "facade_colour");
  JANUS_CHECK_OPTION(LearnedModelInfo, global_tensor_weight,
                     global_tensor_weight >= 0 && global_tensor_weight < 1 &&
                         (global_tensor_weight == 0 || global_head == "facade_colour"));
  JANUS_CHECK_OPTION(LearnedModelInfo, colour_min_luminance,
                     colour_min_luminance >= 0 && colour_min_luminance < 1 &&
                         (colour_min_luminance == 0 || (global_head == "facade_colour" && global_tensor_weight > 0)));
  JANUS_CHECK_OPTION(LearnedModelInfo, colour_balance,
                     (colour_balance == "none" || colour_balance == "grey_world") &&
                         (colour_balance == "none" || global_head == "facade_colour"));
  // A tensor_mean head reads the stored (matcher's) tensor, so it cannot have its own cells.
  JANUS_CHECK_OPTION(LearnedModelInfo, descriptor_pooling,
                     descriptor_pooling >= 1 && descriptor_pooling <= 9 && descriptor_pooling % 2 == 1 &&
                         (descriptor_pooling == 1 || GlobalFromImage()));
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_context_weight,
                     cell_context_weight >= 0 && cell_context_weight < 1 &&
                         (cell_context_weight == 0 || global_head == "facade_colour"));
  JANUS_CHECK_OPTION(LearnedModelInfo, global_half_mean_weight,
                     global_half_mean_weight >= 0 && global_half_mean_weight < 1 &&
                         (global_half_mean_weight == 0 || global_head == "facade_colour"));
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_half_mean_weight,
                     cell_half_mean_weight >= 0 && cell_context_weight + cell_half_mean_weight < 1);
  JANUS_CHECK_OPTION(LearnedModelInfo, global_whitening_dims,
                     HasWhitening() ? global_whitening_dims >= 1 && global_whitening_dims <= GlobalDescriptorDims()
                                    : global_whitening_dims == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, global_whitening_weight,
                     HasWhitening() ? global_whitening_weight > 0 && global_whitening_weight < 1
                                    : global_whitening_weight == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_vlad_clusters,
                     HasCellVlad() ? cell_vlad_clusters >= 1 && cell_vlad_clusters <= 256 &&
                                         int64_t{cell_vlad_clusters} * channels <= 32768
                                   : cell_vlad_clusters == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_vlad, !HasCellVlad() || global_head == "facade_colour");
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_vlad_temperature,
                     HasCellVlad() ? cell_vlad_temperature > 0 && cell_vlad_temperature <= 1000
                                   : cell_vlad_temperature == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_vlad_scale,
                     HasCellVlad() ? cell_vlad_scale > 0 && cell_vlad_scale <= 10 : cell_vlad_scale == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_vlad_dark_scale,
                     HasCellVlad() ? cell_vlad_dark_scale >= 0 && cell_vlad_dark_scale <= 10 : cell_vlad_dark_scale == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_vlad_context_weight,
                     cell_vlad_context_weight >= 0 && cell_vlad_context_weight <= 1 &&
                         (cell_vlad_context_weight == 0 || HasCellVlad()));
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_vlad_projection,
                     HasVladContext() ? !cell_vlad_projection.empty() : cell_vlad_projection.empty());
  JANUS_CHECK_OPTION(LearnedModelInfo, cell_vlad_projection_dims,
                     HasVladContext() ? cell_vlad_projection_dims >= 1 && cell_vlad_projection_dims <= 512 &&
                                            cell_vlad_projection_dims <= int64_t{cell_vlad_clusters} * channels
                                      : cell_vlad_projection_dims == 0);
  if (HasGate()) {
    const auto finite = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    JANUS_CHECK_OPTION(LearnedModelInfo, gate_condition, HasCellVlad() && global_half_mean_weight > 0);
    JANUS_CHECK_OPTION(LearnedModelInfo, gate_mean, gate_mean.size() == kConditionFeatures && finite(gate_mean));
    JANUS_CHECK_OPTION(LearnedModelInfo, gate_std,
                       gate_std.size() == kConditionFeatures && finite(gate_std) &&
                           std::all_of(gate_std.begin(), gate_std.end(), [](double x) { return x > 0; }));
    JANUS_CHECK_OPTION(LearnedModelInfo, gate_weights, gate_weights.size() == kConditionFeatures && finite(gate_weights));
    JANUS_CHECK_OPTION(LearnedModelInfo, gate_bias, std::isfinite(gate_bias));
    JANUS_CHECK_OPTION(LearnedModelInfo, gate_block_weights,
                       gate_block_weights.size() == GlobalBlocks().size() && finite(gate_block_weights) &&
                           std::all_of(gate_block_weights.begin(), gate_block_weights.end(),
                                       [](double x) { return x >= 0 && x <= 1e6; }) &&
                           std::any_of(gate_block_weights.begin(), gate_block_weights.end(),
                                       [](double x) { return x > 0; }));
  } else {
    JANUS_CHECK_OPTION(LearnedModelInfo, gate_block_weights,
                       gate_mean.empty() && gate_std.empty() && gate_weights.empty() && gate_block_weights.empty());
  }
  if (global_head == "facade_colour")  // Two halves of 16 x 4 histogram bins, then the tensor_mean part.
    JANUS_CHECK_OPTION(LearnedModelInfo, global_dims,
                       global_tensor_weight == 0 ? global_dims == 2 * kFacadeColourBins
                                                 : global_dims > 2 * kFacadeColourBins);
  if (GlobalFromImage()) {
    JANUS_CHECK_OPTION(LearnedModelInfo, global_dims, global_dims % 2 == 0);
    // Group norm uses min(8, width) groups: a width of 8 or more must be a multiple of 8.
    JANUS_CHECK_OPTION(LearnedModelInfo, global_widths,
                       global_widths.size() == 4 &&
                           std::all_of(global_widths.begin(), global_widths.end(), [](int w) {
                             return w >= 1 && w <= 4096 && (w < 8 || w % 8 == 0);
                           }));
    JANUS_CHECK_OPTION(LearnedModelInfo, global_cell_norm,
                       global_cell_norm == "instance" || global_cell_norm == "running_mean");
  }
}

std::vector<std::pair<int, int>> LearnedModelInfo::GlobalBlocks() const {
  std::vector<std::pair<int, int>> b = {{0, global_dims}};
  int at = global_dims;
  if (global_half_mean_weight > 0) b.push_back({at, 2 * channels}), at += 2 * channels;
  if (HasCellVlad())
    for (int j = 0; j < 2 * cell_vlad_clusters; ++j) b.push_back({at, channels}), at += channels;
  return b;
}

std::vector<double> ImageConditionFeatures(const cv::Mat& image) {
  cv::Mat bgr = image;
  if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  JANUS_CHECK(bgr.type() == CV_8UC3 && bgr.rows >= 3 && bgr.cols >= 1);
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  auto stats = [&](int rows, double* out) {  // mean b, g, r, std of their mean, mean saturation
    double sum[3] = {0, 0, 0}, l = 0, ll = 0, sat = 0;
    for (int r = 0; r < rows; ++r) {
      const cv::Vec3b* p = bgr.ptr<cv::Vec3b>(r);
      const cv::Vec3b* h = hsv.ptr<cv::Vec3b>(r);
      for (int c = 0; c < bgr.cols; ++c) {
        double m = 0;
        for (int k = 0; k < 3; ++k) sum[k] += p[c][k] / 255.0, m += p[c][k] / 255.0;
        m /= 3;
        l += m;
        ll += m * m;
        sat += h[c][1] / 255.0;
      }
    }
    const double n = static_cast<double>(rows) * bgr.cols, mean = l / n;
    for (int k = 0; k < 3; ++k) out[k] = sum[k] / n;
    out[3] = std::sqrt(std::max(0.0, ll / n - mean * mean));
    out[4] = sat / n;
  };
  double all[5], top[5];
  stats(bgr.rows, all);
  stats(bgr.rows / 3, top);
  return {all[0], all[1], all[2], all[3], top[0], top[1], top[2], top[3], all[4], top[4]};
}

int LearnedModelInfo::HalvesDims() const {
  if (global_head == "facade_colour") return 2 * kFacadeColourBins;
  return global_head == "image_halves" ? global_dims : 0;
}

LearnedNetImpl::LearnedNetImpl(const LearnedModelInfo& info) {
  const auto& w = info.widths;
  body = torch::nn::Sequential(
      Conv(3, w[0], 2), torch::nn::ReLU(),
      Conv(w[0], w[1], 2), torch::nn::ReLU(),
      Conv(w[1], w[2], 2), torch::nn::ReLU(), Conv(w[2], w[2], 1), torch::nn::ReLU(),
      Conv(w[2], w[3], 2), torch::nn::ReLU(), Conv(w[3], w[3], 1, 2), torch::nn::ReLU());
  register_module("body", body);
  head = register_module("head", torch::nn::Conv2d(torch::nn::Conv2dOptions(w[3], info.channels, 1)));
  // The tensor_mean head: the whole descriptor, or its second part in a facade_colour model
  // with a global_tensor_weight.
  const int tensor_dims = info.global_head == "tensor_mean" ? info.global_dims
                          : info.global_tensor_weight > 0   ? info.global_dims - info.HalvesDims()
                                                            : 0;
  if (tensor_dims > 0) {
    norm = register_module(
        "norm", torch::nn::BatchNorm1d(torch::nn::BatchNorm1dOptions(info.channels).affine(false)));
    proj = register_module("proj", torch::nn::Linear(info.channels, tensor_dims));
  }
  if (info.GlobalFromImage()) {
    // Its own trunk on the image (colour and layout of the near facades are what tell places
    // apart across opposing views; the dense tensor is trained to be invariant to much of it).
    const auto& g = info.global_widths;
    // conv - group norm - ReLU stages; the per-cell descriptor is standardised per channel
    // over the image's cells (instance norm without affine) before its L2 norm, so no
    // component common to every cell dominates (measured without: every image's descriptor
    // alike, cosine 0.9998, the place loss stuck at ln P). No batch statistics: training
    // batches hold one condition pair each, so running averages would not fit any image.
    auto stage = [](torch::nn::Sequential& seq, int in, int out, int stride, int dilation) {
      seq->push_back(torch::nn::Conv2d(
          torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding(dilation).dilation(dilation).bias(false)));
      seq->push_back(torch::nn::GroupNorm(torch::nn::GroupNormOptions(std::min(8, out), out)));
      seq->push_back(torch::nn::ReLU());
    };
    gbody = torch::nn::Sequential();
    facade_colour = info.global_head == "facade_colour";
    stage(gbody, 3, g[0], 2, 1);
    stage(gbody, g[0], g[1], 2, 1);
    stage(gbody, g[1], g[2], 2, 1);
    if (facade_colour) {  // Stride 16 in input pixels; dilations for the context of a facade.
      stage(gbody, g[2], g[3], 1, 2);
      stage(gbody, g[3], g[3], 1, 4);
    } else {
      stage(gbody, g[2], g[3], 2, 1);
      stage(gbody, g[3], g[3], 1, 2);
    }
    register_module("gbody", gbody);
    if (facade_colour) {
      // Not parameters: the descriptor's colours are those of the input image before its
      // normalisation (LearnedModelInfo mean and std).
      rgb_mean = torch::tensor(std::vector<float>(info.mean.begin(), info.mean.end())).view({1, 3, 1, 1});
      rgb_std = torch::tensor(std::vector<float>(info.std.begin(), info.std.end())).view({1, 3, 1, 1});
      grey_world = info.colour_balance == "grey_world";
    } else {
      gdesc = register_module(
          "gdesc", torch::nn::Conv2d(torch::nn::Conv2dOptions(g[3], info.global_dims / 2, 1).bias(false)));
      if (info.global_cell_norm == "instance")
        gnorm = register_module(
            "gnorm", torch::nn::InstanceNorm2d(torch::nn::InstanceNorm2dOptions(info.global_dims / 2).affine(false)));
      else
        gcentre = register_buffer("gcentre", torch::zeros({info.global_dims / 2}));
    }
    gweight = register_module("gweight", torch::nn::Conv2d(torch::nn::Conv2dOptions(g[3], 1, 1)));
    torch::NoGradGuard no_grad;
    for (auto& m : gbody->modules(/*include_self=*/false))
      if (auto* c = m->as<torch::nn::Conv2dImpl>())
        torch::nn::init::kaiming_normal_(c->weight, 0.0, torch::kFanIn, torch::kReLU);
    if (gdesc) torch::nn::init::kaiming_normal_(gdesc->weight, 0.0, torch::kFanIn, torch::kLinear);
  }
}

torch::Tensor LearnedNetImpl::Dense(torch::Tensor x) { return head->forward(body->forward(x)); }

torch::Tensor LearnedNetImpl::Global(const torch::Tensor& dense) {
  namespace F = torch::nn::functional;
  // The mean of the L2-normalised cell descriptors (what the dense loss makes invariant to
  // viewpoint and condition; raw magnitudes mostly carry the lighting), standardised per
  // channel, projected, L2.
  const torch::Tensor pooled = F::normalize(dense, F::NormalizeFuncOptions().dim(1)).mean({2, 3});
  return F::normalize(proj->forward(norm->forward(pooled)), F::NormalizeFuncOptions().dim(1).eps(1e-12));
}

std::pair<long, long> LearnedNetImpl::GlobalGrid(const std::string& global_head, long height, long width) {
  // Half resolution (floor), then four (facade_colour: three) 3x3 stride-2 convolutions with
  // padding 1 (ceil).
  const int strided = global_head == "facade_colour" ? 3 : 4;
  auto stages = [strided](long n) {
    n /= 2;
    for (int i = 0; i < strided; ++i) n = (n + 1) / 2;
    return n;
  };
  return {stages(height), stages(width)};
}

torch::Tensor LearnedNetImpl::GlobalOfImage(const torch::Tensor& x, torch::Tensor* weight_logits,
                                            const torch::Tensor* pooling_weights) {
  namespace F = torch::nn::functional;
  // At half resolution: colours and layout, not fine texture, tell these places apart.
  const torch::Tensor small = F::avg_pool2d(x, F::AvgPool2dFuncOptions(2));
  const torch::Tensor f = gbody->forward(small);
  if (facade_colour) return FacadeColour(small, f, weight_logits, pooling_weights);
  torch::Tensor z = gdesc->forward(f);
  if (gnorm) {
    z = gnorm->forward(z);
  } else {
    if (is_training()) {  // Running mean of the batches' cells (momentum 0.1, as batch norm).
      torch::NoGradGuard no_grad;
      const torch::Tensor batch_mean = z.detach().mean({0, 2, 3});
      if (gcentre.abs().sum().item<double>() == 0)  // Never updated: the first batch's mean.
        gcentre.copy_(batch_mean);
      else
        gcentre.mul_(0.9).add_(batch_mean, 0.1);
    }
    z = z - gcentre.view({1, -1, 1, 1});
  }
  const torch::Tensor d = F::normalize(z, F::NormalizeFuncOptions().dim(1));  // [B, D, h, w]
  const torch::Tensor logits = gweight->forward(f);  // [B, 1, h, w]
  if (weight_logits) *weight_logits = logits;
  const torch::Tensor w = pooling_weights ? *pooling_weights : F::softplus(logits);
  const long cols = d.size(3), half = cols / 2;  // An odd middle column belongs to neither half.
  auto pool = [&](long c0) {
    const torch::Tensor ws = w.narrow(3, c0, half);
    const torch::Tensor v = (d.narrow(3, c0, half) * ws).sum({2, 3}) / (ws.sum({2, 3}) + 1e-6);
    return F::normalize(v, F::NormalizeFuncOptions().dim(1).eps(1e-12));
  };
  return torch::cat({pool(0), pool(cols - half)}, 1) * (1.0 / std::sqrt(2.0));
}

torch::Tensor LearnedNetImpl::FacadeColour(const torch::Tensor& small, const torch::Tensor& f,
                                           torch::Tensor* weight_logits, const torch::Tensor* pooling_weights) {
  namespace F = torch::nn::functional;
  const torch::Tensor logits = gweight->forward(f);  // [B, 1, h, w]
  if (weight_logits) *weight_logits = logits;
  const torch::Tensor cell_weight = pooling_weights ? *pooling_weights : torch::sigmoid(logits);
  const long rows = small.size(2), cols = small.size(3);
  // Per pixel of the half-resolution image, bilinear between cell centres.
  const torch::Tensor w = F::interpolate(cell_weight, F::InterpolateFuncOptions()
                                                          .size(std::vector<int64_t>{rows, cols})
                                                          .mode(torch::kBilinear)
                                                          .align_corners(false));  // [B, 1, H, W]
  // Hue and saturation of the [0, 1] RGB pixels (the HSV cone, as OpenCV's conversion).
  torch::Tensor rgb = (small * rgb_std + rgb_mean).clamp(0.0, 1.0).detach();
  if (grey_world) {  // Each channel times (mean of the three channel means) / (its own mean).
    const torch::Tensor channel_mean = rgb.mean({2, 3}, /*keepdim=*/true).clamp_min(1e-3);  // [B, 3, 1, 1]
    rgb = (rgb * (channel_mean.mean(1, /*keepdim=*/true) / channel_mean)).clamp(0.0, 1.0);
  }
  const torch::Tensor r = rgb.select(1, 0), g = rgb.select(1, 1), b = rgb.select(1, 2);
  const torch::Tensor vmax = std::get<0>(rgb.max(1)), vmin = std::get<0>(rgb.min(1));
  // Grey pixels (equal channels) have no hue: after the normalisation and its inverse their
  // channels differ by float rounding only (about 1e-7), far below one 8-bit step (0.004).
  const torch::Tensor delta = torch::where(vmax - vmin > 1e-4, vmax - vmin, torch::zeros_like(vmax));
  const torch::Tensor safe = torch::where(delta > 0, delta, torch::ones_like(delta));
  torch::Tensor hue = torch::where(vmax == r, torch::remainder((g - b) / safe, 6.0),
                                   torch::where(vmax == g, (b - r) / safe + 2.0, (r - g) / safe + 4.0));
  hue = torch::where(delta > 0, hue, torch::zeros_like(hue)) / 6.0;  // [0, 1)
  const torch::Tensor saturation = torch::where(vmax > 0, delta / torch::where(vmax > 0, vmax, torch::ones_like(vmax)),
                                                torch::zeros_like(vmax));
  const torch::Tensor hb = (hue * kHueBins).floor().clamp(0, kHueBins - 1).to(torch::kLong);
  const torch::Tensor sb = (saturation * kSaturationBins).floor().clamp(0, kSaturationBins - 1).to(torch::kLong);
  const torch::Tensor bins = F::one_hot(hb * kSaturationBins + sb, kFacadeColourBins)
                                 .to(torch::kFloat32)
                                 .permute({0, 3, 1, 2});  // [B, bins, H, W]
  const long half = cols / 2;  // An odd middle column belongs to neither half.
  auto histogram = [&](long c0) {
    const torch::Tensor ws = w.narrow(3, c0, half);
    const torch::Tensor h = (bins.narrow(3, c0, half) * ws).sum({2, 3}) / (ws.sum({2, 3}) + 1e-6);  // [B, bins]
    return (h + 1e-8).sqrt();  // Hellinger: the dot product of two is their Bhattacharyya coefficient.
  };
  const torch::Tensor left = histogram(0), right = histogram(cols - half);
  return F::normalize(torch::cat({left, right}, 1), F::NormalizeFuncOptions().dim(1).eps(1e-12));
}

std::vector<torch::Tensor> LearnedNetImpl::GlobalBranchParameters() {
  std::vector<torch::Tensor> out;
  auto add = [&](torch::nn::Module* m) {
    for (const torch::Tensor& p : m->parameters()) out.push_back(p);
  };
  if (gbody) add(gbody.get());
  if (gdesc) add(gdesc.get());
  if (gnorm) add(gnorm.get());
  if (gweight) add(gweight.get());
  return out;
}

torch::Tensor SwapHalves(const torch::Tensor& g) {
  const long half = g.size(1) / 2;
  return torch::cat({g.narrow(1, half, half), g.narrow(1, 0, half)}, 1);
}

torch::Tensor ImagesToInput(const std::vector<cv::Mat>& images, const LearnedModelInfo& info) {
  return ImagesToNormalisedRgb(images, info.input_width, info.input_height, info.mean, info.std,
                               "learned features");
}

LearnedModel::~LearnedModel() = default;

std::unique_ptr<LearnedModel> LearnedModel::Create(const LearnedModelInfo& info, uint64_t seed) {
  info.Check();
  torch::manual_seed(seed);
  std::unique_ptr<LearnedModel> m(new LearnedModel());
  m->info_ = info;
  m->holder_ = std::make_unique<LearnedNetHolder>(info);
  return m;
}

void LearnedModel::Save(const fs::path& yaml_path) const {
  const fs::path weights = fs::path(yaml_path).replace_extension(".pt");
  auto* self = const_cast<LearnedModel*>(this);
  self->weights_id_ = SaveModuleWeights(*holder_->net, weights);
  self->weights_path_ = weights;
  WriteDescription(yaml_path, weights);
}

void LearnedModel::SaveBesideWeights(const fs::path& yaml_path) const {
  if (weights_path_.empty()) return Save(yaml_path);  // Never saved: its weights go beside it.
  fs::path weights = weights_path_;
  const fs::path beside = yaml_path.parent_path() / weights.filename();
  std::error_code same_error;
  if (!fs::exists(beside) || !fs::equivalent(beside, weights, same_error)) {
    WriteFileAtomic(beside, ReadFile(weights));
    weights = beside;
  }
  WriteDescription(yaml_path, weights);
}

void LearnedModel::WriteDescription(const fs::path& yaml_path, const fs::path& weights) const {
  // The whitening first, so that the YAML never names a file that is not there yet.
  const fs::path whitening = fs::path(yaml_path).replace_extension(".whitening.bin");
  std::string whitening_id;
  if (info_.HasWhitening()) {
    std::string bytes(sizeof(float) * (whitening_mean_.size() + whitening_projection_.size()), '\0');
    std::memcpy(bytes.data(), whitening_mean_.data(), sizeof(float) * whitening_mean_.size());
    std::memcpy(bytes.data() + sizeof(float) * whitening_mean_.size(), whitening_projection_.data(),
                sizeof(float) * whitening_projection_.size());
    whitening_id = WeightsId(bytes);
    WriteFileAtomic(whitening, bytes);
    const_cast<LearnedModel*>(this)->info_.global_whitening = whitening.filename().string();
  }
  // A file of floats beside the YAML (atomically), named in `name`: its size:hash.
  auto write_floats = [&](const char* extension, const std::vector<float>& values, std::string* name) {
    const fs::path file = fs::path(yaml_path).replace_extension(extension);
    std::string bytes(sizeof(float) * values.size(), '\0');
    std::memcpy(bytes.data(), values.data(), bytes.size());
    WriteFileAtomic(file, bytes);
    *name = file.filename().string();
    return WeightsId(bytes);
  };
  LearnedModelInfo& named = const_cast<LearnedModel*>(this)->info_;
  const std::string vlad_id = info_.HasCellVlad() ? write_floats(".vlad.bin", vlad_centres_, &named.cell_vlad) : "";
  const std::string projection_id =
      info_.HasVladContext() ? write_floats(".vladproj.bin", vlad_projection_, &named.cell_vlad_projection) : "";
  YAML::Emitter e;
  e << YAML::BeginMap;
  EmitModelFileHead(e, kFormat, kFormatVersion, info_.architecture, weights, weights_id_);
  EmitModelInput(e, info_);
  e << YAML::Key << "channels" << YAML::Value << info_.channels;
  e << YAML::Key << "stride" << YAML::Value << info_.stride;
  e << YAML::Key << "global_dims" << YAML::Value << info_.global_dims;
  e << YAML::Key << "global_head" << YAML::Value << info_.global_head;
  if (info_.global_tensor_weight > 0)
    e << YAML::Key << "global_tensor_weight" << YAML::Value << info_.global_tensor_weight;
  if (info_.colour_min_luminance > 0)
    e << YAML::Key << "colour_min_luminance" << YAML::Value << info_.colour_min_luminance;
  if (info_.colour_balance != "none") e << YAML::Key << "colour_balance" << YAML::Value << info_.colour_balance;
  if (info_.descriptor_pooling != 1)
    e << YAML::Key << "descriptor_pooling" << YAML::Value << info_.descriptor_pooling;
  if (info_.cell_context_weight > 0)
    e << YAML::Key << "cell_context_weight" << YAML::Value << info_.cell_context_weight;
  if (info_.cell_half_mean_weight > 0)
    e << YAML::Key << "cell_half_mean_weight" << YAML::Value << info_.cell_half_mean_weight;
  if (info_.global_half_mean_weight > 0)
    e << YAML::Key << "global_half_mean_weight" << YAML::Value << info_.global_half_mean_weight;
  if (info_.GlobalFromImage()) {
    e << YAML::Key << "global_widths" << YAML::Value << YAML::Flow << info_.global_widths;
    if (info_.global_head == "image_halves") e << YAML::Key << "global_cell_norm" << YAML::Value << info_.global_cell_norm;
  }
  if (info_.HasWhitening()) {
    e << YAML::Key << "global_whitening" << YAML::Value << whitening.filename().string();
    e << YAML::Key << "global_whitening_id" << YAML::Value << whitening_id;
    e << YAML::Key << "global_whitening_dims" << YAML::Value << info_.global_whitening_dims;
    e << YAML::Key << "global_whitening_weight" << YAML::Value << info_.global_whitening_weight;
  }
  if (info_.HasCellVlad()) {
    e << YAML::Key << "cell_vlad" << YAML::Value << info_.cell_vlad;
    e << YAML::Key << "cell_vlad_id" << YAML::Value << vlad_id;
    e << YAML::Key << "cell_vlad_clusters" << YAML::Value << info_.cell_vlad_clusters;
    e << YAML::Key << "cell_vlad_temperature" << YAML::Value << info_.cell_vlad_temperature;
    e << YAML::Key << "cell_vlad_scale" << YAML::Value << info_.cell_vlad_scale;
    e << YAML::Key << "cell_vlad_dark_scale" << YAML::Value << info_.cell_vlad_dark_scale;
  }
  if (info_.HasVladContext()) {
    e << YAML::Key << "cell_vlad_context_weight" << YAML::Value << info_.cell_vlad_context_weight;
    e << YAML::Key << "cell_vlad_projection" << YAML::Value << info_.cell_vlad_projection;
    e << YAML::Key << "cell_vlad_projection_id" << YAML::Value << projection_id;
    e << YAML::Key << "cell_vlad_projection_dims" << YAML::Value << info_.cell_vlad_projection_dims;
  }
  if (info_.HasGate()) {
    e << YAML::Key << "gate_condition" << YAML::Value << info_.gate_condition;
    e << YAML::Key << "gate_mean" << YAML::Value << YAML::Flow << info_.gate_mean;
    e << YAML::Key << "gate_std" << YAML::Value << YAML::Flow << info_.gate_std;
    e << YAML::Key << "gate_weights" << YAML::Value << YAML::Flow << info_.gate_weights;
    e << YAML::Key << "gate_bias" << YAML::Value << info_.gate_bias;
    e << YAML::Key << "gate_block_weights" << YAML::Value << YAML::Flow << info_.gate_block_weights;
  }
  EmitTrainingRecord(e, info_);
  if (info_.HasWhitening()) EmitTrainingRecord(e, info_.whitening_training, "whitening_training");
  if (info_.HasCellVlad()) EmitTrainingRecord(e, info_.vlad_training, "vlad_training");
  if (info_.HasGate()) EmitTrainingRecord(e, info_.gate_training, "gate_training");
  if (info_.HasVladContext()) EmitTrainingRecord(e, info_.vlad_projection_training, "vlad_projection_training");
  e << YAML::EndMap;
  WriteFileAtomic(yaml_path, std::string(e.c_str()) + "\n");
}

std::unique_ptr<LearnedModel> LearnedModel::Load(const fs::path& yaml_path) {
  YamlMap map(LoadYamlFile(yaml_path), yaml_path.string());
  std::string weights_name, weights_id;
  LearnedModelInfo info;
  ReadModelFileHead(map, kFormat, kFormatVersion, &info.architecture, &weights_name, &weights_id);
  ReadModelInput(map, &info);
  map.Require("channels", &info.channels);
  map.Require("stride", &info.stride);
  map.Require("global_dims", &info.global_dims);
  map.Get("global_head", &info.global_head);  // Absent in the first models: tensor_mean.
  map.Get("global_widths", &info.global_widths);
  map.Get("global_cell_norm", &info.global_cell_norm);  // Absent in the first image_halves models: instance.
  map.Get("global_tensor_weight", &info.global_tensor_weight);  // Absent: 0 (colours only or no facade_colour head).
  map.Get("colour_min_luminance", &info.colour_min_luminance);  // Absent: 0 (the colours always count).
  map.Get("colour_balance", &info.colour_balance);              // Absent: none.
  map.Get("descriptor_pooling", &info.descriptor_pooling);      // Absent: 1 (the network's own cells).
  map.Get("cell_context_weight", &info.cell_context_weight);    // Absent: 0 (the cells alone).
  map.Get("cell_half_mean_weight", &info.cell_half_mean_weight);  // Absent: 0.
  map.Get("global_half_mean_weight", &info.global_half_mean_weight);  // Absent: 0.
  map.Get("global_whitening", &info.global_whitening);                // Absent: none.
  map.Get("global_whitening_dims", &info.global_whitening_dims);
  map.Get("global_whitening_weight", &info.global_whitening_weight);
  std::string whitening_id;
  if (info.HasWhitening()) map.Require("global_whitening_id", &whitening_id);
  map.Get("cell_vlad", &info.cell_vlad);  // Absent: none.
  map.Get("cell_vlad_clusters", &info.cell_vlad_clusters);
  map.Get("cell_vlad_temperature", &info.cell_vlad_temperature);
  map.Get("cell_vlad_scale", &info.cell_vlad_scale);
  map.Get("cell_vlad_dark_scale", &info.cell_vlad_dark_scale);
  std::string vlad_id;
  if (info.HasCellVlad()) map.Require("cell_vlad_id", &vlad_id);
  map.Get("cell_vlad_context_weight", &info.cell_vlad_context_weight);  // Absent: 0 (no VLAD context).
  map.Get("cell_vlad_projection", &info.cell_vlad_projection);
  map.Get("cell_vlad_projection_dims", &info.cell_vlad_projection_dims);
  std::string projection_id;
  if (!info.cell_vlad_projection.empty()) map.Require("cell_vlad_projection_id", &projection_id);
  map.Get("gate_condition", &info.gate_condition);  // Absent: none.
  map.Get("gate_mean", &info.gate_mean);
  map.Get("gate_std", &info.gate_std);
  map.Get("gate_weights", &info.gate_weights);
  map.Get("gate_bias", &info.gate_bias);
  map.Get("gate_block_weights", &info.gate_block_weights);
  ReadTrainingRecord(map, &info);
  if (info.HasWhitening()) ReadTrainingRecord(map, &info.whitening_training, "whitening_training");
  if (info.HasCellVlad()) ReadTrainingRecord(map, &info.vlad_training, "vlad_training");
  if (info.HasGate()) ReadTrainingRecord(map, &info.gate_training, "gate_training");
  if (info.HasVladContext()) ReadTrainingRecord(map, &info.vlad_projection_training, "vlad_projection_training");
  map.Finish();
  CheckAt(map, [&] { info.Check(); });
  const fs::path weights = RequireWeightsBeside(map, yaml_path, weights_name);
  // The network is built before its weights are read: one that needs more than the file
  // holds (4 bytes a value) is refused before it is allocated (a description with four
  // 4096-wide stages would allocate 3 GB for a file of a few KB).
  std::error_code size_error;
  const auto file_bytes = fs::is_regular_file(weights) ? fs::file_size(weights, size_error) : 0;
  if (!size_error && file_bytes > 0 && info.NumValues() > static_cast<int64_t>(file_bytes / 4))
    JANUS_INPUT_ERROR(weights.string() << ": weights do not fit the architecture described by "
                                       << yaml_path.string() << ": it has " << info.NumValues()
                                       << " values (" << 4 * info.NumValues()
                                       << " bytes), the file holds " << file_bytes
                                       << " bytes. Violated constraint: the weights hold every "
                                          "value of the network");
  std::unique_ptr<LearnedModel> m(new LearnedModel());
  m->info_ = info;
  m->holder_ = std::make_unique<LearnedNetHolder>(info);
  LoadModuleWeights(*m->holder_->net, weights, yaml_path, weights_id);
  m->holder_->net->eval();
  m->weights_id_ = weights_id;
  m->weights_path_ = weights;
  if (info.HasCellVlad()) m->ReadCellVlad(map, yaml_path, vlad_id);
  if (info.HasVladContext()) m->ReadVladProjection(map, yaml_path, projection_id);
  if (info.HasWhitening()) m->ReadWhitening(map, yaml_path, whitening_id);
  return m;
}

namespace {

// The dense tensor the matcher sees (LearnedModelInfo::descriptor_pooling).
torch::Tensor MatcherDense(LearnedNetImpl& net, const LearnedModelInfo& info, const torch::Tensor& input) {
  const torch::Tensor dense = net.Dense(input);
  const int k = info.descriptor_pooling;
  if (k == 1) return dense;
  namespace F = torch::nn::functional;
  return F::avg_pool2d(dense, F::AvgPool2dFuncOptions(k).stride(1).padding(k / 2).count_include_pad(false));
}

// True when the image is too dark for its colours to count (colour_min_luminance).
bool TooDarkForColours(const cv::Mat& image, const LearnedModelInfo& info) {
  if (info.colour_min_luminance <= 0) return false;
  const cv::Scalar m = cv::mean(image);
  const double luminance =
      image.channels() == 1 ? m[0] / 255.0 : (0.114 * m[0] + 0.587 * m[1] + 0.299 * m[2]) / 255.0;
  return luminance < info.colour_min_luminance;
}

// The image half of column c of a grid `cols` wide: 0 left, 1 right, -1 for the middle column
// of an odd grid, which belongs to neither (as in the colour branch).
int HalfOf(int c, int cols) { return cols % 2 == 1 && c == cols / 2 ? -1 : (c < cols / 2 ? 0 : 1); }

// The L2 norm of x[0, n), summed in double.
double Norm(const float* x, int n) {
  double xx = 0;
  for (int k = 0; k < n; ++k) xx += static_cast<double>(x[k]) * x[k];
  return std::sqrt(xx);
}

// The mean of each image half's unit cells, each mean L2-normalised (zeros for a half without
// cells): [left (C), right (C)]. `cells` is rows x cols cells of `stride` floats, of which the
// first C are the network's. Summed in double in the cells' order (deterministic).
std::vector<float> HalfMeans(const float* cells, int rows, int cols, int C, int stride) {
  std::vector<double> mean(2 * static_cast<size_t>(C), 0.0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int h = HalfOf(c, cols);
      if (h < 0) continue;
      const float* x = cells + (static_cast<size_t>(r) * cols + c) * stride;
      const double n = Norm(x, C);
      if (n == 0) continue;
      for (int k = 0; k < C; ++k) mean[h * C + k] += x[k] / n;
    }
  std::vector<float> out(2 * static_cast<size_t>(C), 0.f);
  for (int h = 0; h < 2; ++h) {
    double mm = 0;
    for (int k = 0; k < C; ++k) mm += mean[h * C + k] * mean[h * C + k];
    const double n = std::sqrt(mm);
    if (n > 0)
      for (int k = 0; k < C; ++k) out[h * C + k] = static_cast<float>(mean[h * C + k] / n);
  }
  return out;
}

// The VLAD of each image half's unit cells (LearnedModelInfo::cell_vlad): [left (K x C), right
// (K x C)], each half's intra-normalised residual sums L2-normalised (zeros for a half without
// cells), each half then divided by sqrt(2). `cells` as for HalfMeans; `centres` K x C, unit
// rows. In double, in the cells' order (deterministic).
std::vector<float> HalfVlads(const float* cells, int rows, int cols, int C, int stride, const std::vector<float>& centres,
                             int K, double temperature) {
  std::vector<double> v(2 * static_cast<size_t>(K) * C, 0.0), x(C), s(K);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const int h = HalfOf(c, cols);
      if (h < 0) continue;
      const float* cell = cells + (static_cast<size_t>(r) * cols + c) * stride;
      const double n = Norm(cell, C);
      if (n == 0) continue;
      for (int k = 0; k < C; ++k) x[k] = cell[k] / n;
      double top = -1e300;
      for (int j = 0; j < K; ++j) {
        const float* cj = centres.data() + static_cast<size_t>(j) * C;
        double d = 0;
        for (int k = 0; k < C; ++k) d += x[k] * cj[k];
        s[j] = temperature * d;
        top = std::max(top, s[j]);
      }
      double z = 0;
      for (int j = 0; j < K; ++j) z += (s[j] = std::exp(s[j] - top));
      for (int j = 0; j < K; ++j) {
        const double a = s[j] / z;
        const float* cj = centres.data() + static_cast<size_t>(j) * C;
        double* vj = v.data() + (static_cast<size_t>(h) * K + j) * C;
        for (int k = 0; k < C; ++k) vj[k] += a * (x[k] - cj[k]);
      }
    }
  std::vector<float> out(v.size(), 0.f);
  for (int h = 0; h < 2; ++h) {
    double* vh = v.data() + static_cast<size_t>(h) * K * C;
    for (int j = 0; j < K; ++j) {  // Intra-normalisation.
      double* vj = vh + static_cast<size_t>(j) * C;
      double vv = 0;
      for (int k = 0; k < C; ++k) vv += vj[k] * vj[k];
      const double n = std::sqrt(vv);
      for (int k = 0; k < C; ++k) vj[k] = n > 0 ? vj[k] / n : 0.0;
    }
    double hh = 0;
    for (size_t k = 0; k < static_cast<size_t>(K) * C; ++k) hh += vh[k] * vh[k];
    const double n = std::sqrt(hh) * std::sqrt(2.0);
    if (n > 0)
      for (size_t k = 0; k < static_cast<size_t>(K) * C; ++k)
        out[static_cast<size_t>(h) * K * C + k] = static_cast<float>(vh[k] / n);
  }
  return out;
}

// LearnedModelInfo::cell_vlad_context_weight: each half of `vlads` (HalfVlads: [left, right],
// each K x C = kc values of length 1 / sqrt(2), or zeros) at unit length, minus the projection's
// mean, times its `dims` axes, L2-normalised: [left, right], dims values each (zeros for a half
// without a VLAD). `projection`: kc mean values, then dims rows of kc.
std::vector<float> ProjectedHalfVlads(const std::vector<float>& vlads, const std::vector<float>& projection, int kc,
                                      int dims) {
  JANUS_CHECK(vlads.size() == 2 * static_cast<size_t>(kc) &&
              projection.size() == static_cast<size_t>(kc) * (dims + 1));
  std::vector<float> out(2 * static_cast<size_t>(dims), 0.f);
  std::vector<double> x(kc), y(dims);
  for (int h = 0; h < 2; ++h) {
    const float* v = vlads.data() + static_cast<size_t>(h) * kc;
    if (Norm(v, kc) == 0) continue;
    for (int k = 0; k < kc; ++k) x[k] = std::sqrt(2.0) * v[k] - projection[k];
    double yy = 0;
    for (int p = 0; p < dims; ++p) {
      const float* axis = projection.data() + static_cast<size_t>(p + 1) * kc;
      double d = 0;
      for (int k = 0; k < kc; ++k) d += axis[k] * x[k];
      y[p] = d;
      yy += d * d;
    }
    const double n = std::sqrt(yy);
    if (n > 0)
      for (int p = 0; p < dims; ++p) out[static_cast<size_t>(h) * dims + p] = static_cast<float>(y[p] / n);
  }
  return out;
}

// InputError naming `what` unless every C-long row of `centres` is finite and of unit length.
void CheckUnitCentres(const std::vector<float>& centres, int C, const std::string& what) {
  for (size_t j = 0; j * C < centres.size(); ++j) {
    const double n = Norm(centres.data() + j * C, C);
    if (!std::isfinite(n) || std::abs(n - 1) > 1e-3)
      JANUS_INPUT_ERROR(what << ": centre " << j << " has length " << n
                             << ". Violated constraint: every centre is finite and of unit length");
  }
}

}  // namespace

DenseTensor LearnedModel::Extract(const cv::Mat& image) const {
  c10::InferenceMode guard;
  const torch::Tensor input = ImagesToInput({image}, info_);
  const torch::Tensor dense = MatcherDense(*holder_->net, info_, input).permute({0, 2, 3, 1}).contiguous();
  const int rows = static_cast<int>(dense.size(1)), cols = static_cast<int>(dense.size(2));
  const int stride = std::max(1, image.cols / cols);
  const int C = info_.channels;
  if (!info_.HasCellContext()) {
    DenseTensor t(rows, cols, C, stride);
    std::memcpy(t.data.data(), dense.data_ptr<float>(), t.data.size() * sizeof(float));
    return t;
  }
  const float* src = dense.data_ptr<float>();
  // Each half's context, [half][dims], L2-normalised; all zeros where a half has none.
  std::vector<std::vector<float>> context(2);
  const double w = info_.cell_context_weight, v = info_.cell_half_mean_weight;
  int bins = 0;
  if (w > 0) {
    // The branch's colours of each half, each L2-normalised (Hellinger: their dot product is the
    // Bhattacharyya coefficient of the two histograms); none for a dark image.
    namespace F = torch::nn::functional;
    const torch::Tensor colours = holder_->net->GlobalOfImage(input).contiguous();  // [1, 2 x bins]
    bins = static_cast<int>(colours.size(1) / 2);
    const bool dark = TooDarkForColours(image, info_);
    for (int h = 0; h < 2; ++h) {
      const torch::Tensor one =
          F::normalize(colours.narrow(1, h * bins, bins), F::NormalizeFuncOptions().dim(1).eps(1e-12)).contiguous();
      context[h].assign(bins, 0.f);
      if (!dark) std::copy_n(one.data_ptr<float>(), bins, context[h].begin());
    }
  }
  if (v > 0) {
    const std::vector<float> means = HalfMeans(src, rows, cols, C, C);
    for (int h = 0; h < 2; ++h) context[h].insert(context[h].end(), means.begin() + h * C, means.begin() + (h + 1) * C);
  }
  const size_t means_end = context[0].size();
  const double u = info_.cell_vlad_context_weight;
  if (u > 0) {
    const std::vector<float> vlads =
        ProjectedHalfVlads(HalfVlads(src, rows, cols, C, C, vlad_centres_, info_.cell_vlad_clusters,
                                     info_.cell_vlad_temperature),
                           vlad_projection_, info_.cell_vlad_clusters * C, info_.cell_vlad_projection_dims);
    const int P = info_.cell_vlad_projection_dims;
    for (int h = 0; h < 2; ++h) context[h].insert(context[h].end(), vlads.begin() + h * P, vlads.begin() + (h + 1) * P);
  }
  // A cell's context parts are scaled by its own norm so that its cosine with another cell is
  // [(1 - w - v) cos(cells) + w cos(colours) + v cos(half means) + u cos(projected VLADs)] / (1 + u).
  const double colour_scale = std::sqrt(w / (1 - w - v)), mean_scale = std::sqrt(v / (1 - w - v)),
               vlad_scale = std::sqrt(u / (1 - w - v));
  const int D = C + static_cast<int>(context[0].size());
  DenseTensor t(rows, cols, D, stride);
  t.keypoint_channels = C;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const size_t i = static_cast<size_t>(r) * cols + c;
      const float* x = src + i * C;
      float* out = t.data.data() + i * D;
      std::copy_n(x, C, out);
      const int h = HalfOf(c, cols);
      if (h < 0) continue;
      const double n = Norm(x, C);
      const std::vector<float>& ctx = context[h];
      for (int k = 0; k < bins; ++k) out[C + k] = static_cast<float>(n * colour_scale * ctx[k]);
      for (size_t k = bins; k < means_end; ++k) out[C + k] = static_cast<float>(n * mean_scale * ctx[k]);
      for (size_t k = means_end; k < ctx.size(); ++k) out[C + k] = static_cast<float>(n * vlad_scale * ctx[k]);
    }
  return t;
}

std::vector<float> LearnedModel::Global(const TensorView& tensor) const {
  if (GlobalFromImage())
    JANUS_INPUT_ERROR("learned global descriptor: this model's head (" << info_.global_head << ") needs the image, not the tensor");
  return TensorMean(tensor);
}

std::vector<float> LearnedModel::TensorMean(const TensorView& tensor) const {
  // The head reads the network's C channels; the context channels after them
  // (cell_context_weight, cell_half_mean_weight) are not its input.
  if (tensor.KeypointChannels() != info_.channels ||
      (tensor.channels != info_.channels && !info_.HasCellContext()))
    JANUS_INPUT_ERROR("learned global descriptor: tensor has " << tensor.channels << " channels ("
                      << tensor.KeypointChannels() << " keypoint channels), the model's head expects "
                      << info_.channels);
  // The network's channels, contiguous as a plain tensor's, so the head computes exactly what
  // it computes for the model without the key.
  const int C = info_.channels, D = tensor.channels;
  std::vector<float> cells;
  const float* data = tensor.data;
  if (D != C) {
    cells.resize(static_cast<size_t>(tensor.cells()) * C);
    for (int i = 0; i < tensor.cells(); ++i) std::copy_n(tensor.Cell(i), C, cells.data() + static_cast<size_t>(i) * C);
    data = cells.data();
  }
  const torch::Tensor t =
      torch::from_blob(const_cast<float*>(data), {1, tensor.rows, tensor.cols, C}, torch::kFloat32)
          .permute({0, 3, 1, 2});
  c10::InferenceMode guard;
  const torch::Tensor g = holder_->net->Global(t).contiguous();
  return std::vector<float>(g.data_ptr<float>(), g.data_ptr<float>() + g.numel());
}

void LearnedModel::ExchangeHalves(float* descriptor) const {
  const int n = info_.HalvesDims();
  std::rotate(descriptor, descriptor + n / 2, descriptor + n);
  if (info_.global_half_mean_weight > 0) {  // The half means after global_dims values.
    float* means = descriptor + info_.global_dims;
    std::rotate(means, means + info_.channels, means + 2 * info_.channels);
  }
  if (info_.HasCellVlad()) {  // The half VLADs last.
    const int n = info_.CellVladDims();
    float* vlads = descriptor + info_.GlobalDescriptorDims() - n;
    std::rotate(vlads, vlads + n / 2, vlads + n);
  }
}

std::vector<float> LearnedModel::GlobalOfImage(const cv::Mat& image, const TensorView* tensor) const {
  if (!GlobalFromImage())
    JANUS_INPUT_ERROR("learned global descriptor: this model's head (tensor_mean) is computed from the tensor");
  c10::InferenceMode guard;
  const torch::Tensor input = ImagesToInput({image}, info_);
  const torch::Tensor g = holder_->net->GlobalOfImage(input).contiguous();
  std::vector<float> out(g.data_ptr<float>(), g.data_ptr<float>() + g.numel());
  const bool dark = TooDarkForColours(image, info_);
  // The heads below read the network's own cells: `tensor` when it holds them (it may have
  // context channels after them), else computed once here (a pooled tensor is not them).
  const bool use_tensor = tensor != nullptr && info_.descriptor_pooling == 1;
  torch::Tensor own;  // [1, C, h, w]
  auto own_cells = [&]() -> const torch::Tensor& {
    if (!own.defined()) own = holder_->net->Dense(input);
    return own;
  };
  if (info_.global_tensor_weight > 0) {  // [sqrt(1 - w) colour, sqrt(w) tensor_mean].
    const float w = static_cast<float>(info_.global_tensor_weight);
    std::vector<float> t;
    if (use_tensor) {
      t = TensorMean(*tensor);
    } else {
      const torch::Tensor dense = holder_->net->Global(own_cells()).contiguous();
      t.assign(dense.data_ptr<float>(), dense.data_ptr<float>() + dense.numel());
    }
    // Under street lights (a dark image) the colour part is zeros: the tensor part ranks alone.
    const float colour_scale = dark ? 0.f : std::sqrt(1 - w);
    for (float& v : out) v *= colour_scale;
    for (float v : t) out.push_back(v * std::sqrt(w));
  }
  const double h = info_.global_half_mean_weight;
  if (h > 0) {  // [sqrt(1 - h) (colour, tensor_mean), sqrt(h) [left, right] / sqrt(2)].
    const int C = info_.channels;
    std::vector<float> means;
    if (use_tensor) {
      means = HalfMeans(tensor->data, tensor->rows, tensor->cols, C, tensor->channels);
    } else {
      const torch::Tensor d = own_cells().permute({0, 2, 3, 1}).contiguous();
      means = HalfMeans(d.data_ptr<float>(), static_cast<int>(d.size(1)), static_cast<int>(d.size(2)), C, C);
    }
    // A dark image: its half means alone, at unit length.
    const double rest = dark ? 0.0 : std::sqrt(1 - h), halves = (dark ? 1.0 : std::sqrt(h)) / std::sqrt(2.0);
    for (float& v : out) v = static_cast<float>(v * rest);
    for (float v : means) out.push_back(static_cast<float>(v * halves));
  }
  if (info_.HasCellVlad()) {  // [rest, scale [left, right] / sqrt(2)], L2-normalised.
    const int C = info_.channels, K = info_.cell_vlad_clusters;
    std::vector<float> vlads;
    if (use_tensor) {
      vlads = HalfVlads(tensor->data, tensor->rows, tensor->cols, C, tensor->channels, vlad_centres_, K,
                        info_.cell_vlad_temperature);
    } else {
      const torch::Tensor d = own_cells().permute({0, 2, 3, 1}).contiguous();
      vlads = HalfVlads(d.data_ptr<float>(), static_cast<int>(d.size(1)), static_cast<int>(d.size(2)), C, C,
                        vlad_centres_, K, info_.cell_vlad_temperature);
    }
    const double scale = dark ? info_.cell_vlad_dark_scale : info_.cell_vlad_scale;
    for (float v : vlads) out.push_back(static_cast<float>(v * scale));
    const double n = Norm(out.data(), static_cast<int>(out.size()));
    if (n > 0)
      for (float& v : out) v = static_cast<float>(v / n);
  }
  if (info_.HasGate() && !dark && GateProbability(image) > 0.5) {  // Each block weighted, then unit.
    const auto blocks = info_.GlobalBlocks();
    for (size_t b = 0; b < blocks.size(); ++b)
      for (int k = 0; k < blocks[b].second; ++k)
        out[blocks[b].first + k] = static_cast<float>(out[blocks[b].first + k] * info_.gate_block_weights[b]);
    const double n = Norm(out.data(), static_cast<int>(out.size()));
    if (n > 0)
      for (float& v : out) v = static_cast<float>(v / n);
  }
  return out;
}

double LearnedModel::GateProbability(const cv::Mat& image) const {
  if (!info_.HasGate()) return 0;
  const std::vector<double> f = ImageConditionFeatures(image);
  double z = info_.gate_bias;
  for (int k = 0; k < kConditionFeatures; ++k) z += info_.gate_weights[k] * (f[k] - info_.gate_mean[k]) / info_.gate_std[k];
  return 1 / (1 + std::exp(-z));
}

bool LearnedModel::GateFires(const cv::Mat& image) const {
  return info_.HasGate() && !TooDark(image) && GateProbability(image) > 0.5;
}

void LearnedModel::SetGate(const std::string& condition, std::vector<double> mean, std::vector<double> std,
                           std::vector<double> weights, double bias, std::vector<double> block_weights,
                           const ModelProvenance& provenance) {
  LearnedModelInfo info = info_;
  info.gate_condition = condition.empty() ? "(unnamed)" : condition;
  info.gate_mean = std::move(mean);
  info.gate_std = std::move(std);
  info.gate_weights = std::move(weights);
  info.gate_bias = bias;
  info.gate_block_weights = std::move(block_weights);
  info.gate_training = provenance;
  info.Check();
  info_ = info;
}

namespace {

// The `count` floats of the file a model YAML names beside it under `key` (a bare file name, else
// the key is named), whose size:hash must be `id` (the YAML's `<key>_id`); `what` says what the
// file holds in errors, `layout` how `count` is made up. InputError naming the file otherwise.
std::vector<float> ReadFloatsBeside(YamlMap& map, const fs::path& yaml_path, const std::string& key,
                                    const std::string& name, const std::string& id, size_t count,
                                    const std::string& what, const std::string& layout) {
  const fs::path file = WeightsBeside(yaml_path, name);
  if (file.empty()) map.Fail(key, "must be a file name beside the YAML (no folders), got '" + name + "'");
  const std::string bytes = ReadFile(file);
  if (bytes.size() != sizeof(float) * count)
    JANUS_INPUT_ERROR(file.string() << ": the " << what << " of " << yaml_path.string() << " holds " << bytes.size()
                                    << " bytes, expected " << sizeof(float) * count << " (" << count
                                    << " floats). Violated constraint: the file holds " << layout);
  if (WeightsId(bytes) != id)
    JANUS_INPUT_ERROR(file.string() << ": its size:hash is " << WeightsId(bytes) << ", " << yaml_path.string()
                                    << " says " << key << "_id " << id << ". Violated constraint: the " << what
                                    << " is the one the YAML names");
  std::vector<float> values(count);
  std::memcpy(values.data(), bytes.data(), bytes.size());
  return values;
}

}  // namespace

void LearnedModel::ReadCellVlad(YamlMap& map, const fs::path& yaml_path, const std::string& vlad_id) {
  const size_t C = info_.channels, K = info_.cell_vlad_clusters;
  std::vector<float> centres =
      ReadFloatsBeside(map, yaml_path, "cell_vlad", info_.cell_vlad, vlad_id, K * C, "cell VLAD centres",
                       "cell_vlad_clusters centres of channels values (" + std::to_string(K) + " x " +
                           std::to_string(C) + ")");
  CheckUnitCentres(centres, static_cast<int>(C), WeightsBeside(yaml_path, info_.cell_vlad).string());
  vlad_centres_ = std::move(centres);
}

void LearnedModel::SetCellVlad(std::vector<float> centres, int clusters, double temperature, double scale,
                               double dark_scale, const ModelProvenance& provenance) {
  LearnedModelInfo info = info_;
  info.cell_vlad = "(unsaved)";  // The file's name is set when it is written (Save): <yaml stem>.vlad.bin.
  info.cell_vlad_clusters = clusters;
  info.cell_vlad_temperature = temperature;
  info.cell_vlad_scale = scale;
  info.cell_vlad_dark_scale = dark_scale;
  info.vlad_training = provenance;
  if (info.HasWhitening())
    JANUS_INPUT_ERROR("cell VLAD: the model has a whitening of its global descriptor, which a cell VLAD would "
                      "lengthen. Violated constraint: a cell VLAD is added before any whitening");
  info.Check();
  const size_t C = info.channels;
  if (centres.size() != static_cast<size_t>(clusters) * C)
    JANUS_INPUT_ERROR("cell VLAD: " << centres.size() << " values for " << clusters << " centres of " << C
                                    << ". Violated constraint: clusters x channels values");
  CheckUnitCentres(centres, static_cast<int>(C), "cell VLAD");
  vlad_centres_ = std::move(centres);
  info_ = info;
}

std::vector<float> LearnedModel::HalfCellVlads(const TensorView& tensor) const {
  if (!info_.HasCellVlad())
    JANUS_INPUT_ERROR("cell VLAD: the model has none. Violated constraint: a model with cell_vlad");
  if (tensor.KeypointChannels() != info_.channels)
    JANUS_INPUT_ERROR("cell VLAD: tensor has " << tensor.KeypointChannels() << " network channels, the model "
                                               << info_.channels);
  std::vector<float> v = HalfVlads(tensor.data, tensor.rows, tensor.cols, info_.channels, tensor.channels,
                                   vlad_centres_, info_.cell_vlad_clusters, info_.cell_vlad_temperature);
  for (float& x : v) x = static_cast<float>(x * std::sqrt(2.0));
  return v;
}

namespace {

// The mean and axes of a VLAD projection (`what` names them in errors): finite, unit axes.
void CheckVladProjection(const std::vector<float>& projection, size_t kc, const std::string& what) {
  for (size_t i = 0; i < projection.size(); ++i)
    if (!std::isfinite(projection[i]))
      JANUS_INPUT_ERROR(what << ": value " << i << " is not finite. Violated constraint: a finite mean and axes");
  for (size_t p = 1; p * kc < projection.size(); ++p) {
    const double n = Norm(projection.data() + p * kc, static_cast<int>(kc));
    if (!(std::abs(n - 1) <= 1e-3))
      JANUS_INPUT_ERROR(what << ": axis " << p - 1 << " has length " << n
                             << ". Violated constraint: every axis is of unit length");
  }
}

}  // namespace

void LearnedModel::ReadVladProjection(YamlMap& map, const fs::path& yaml_path, const std::string& projection_id) {
  const size_t kc = static_cast<size_t>(info_.cell_vlad_clusters) * info_.channels,
               P = info_.cell_vlad_projection_dims;
  std::vector<float> projection = ReadFloatsBeside(
      map, yaml_path, "cell_vlad_projection", info_.cell_vlad_projection, projection_id, kc * (P + 1),
      "cell VLAD projection",
      "the mean and cell_vlad_projection_dims axes of cell_vlad_clusters x channels values ((1 + " +
          std::to_string(P) + ") x " + std::to_string(kc) + ")");
  CheckVladProjection(projection, kc, WeightsBeside(yaml_path, info_.cell_vlad_projection).string());
  vlad_projection_ = std::move(projection);
}

void LearnedModel::SetVladProjection(std::vector<float> mean, std::vector<float> axes, int dims, double weight,
                                     const ModelProvenance& provenance) {
  LearnedModelInfo info = info_;
  info.cell_vlad_context_weight = weight;
  info.cell_vlad_projection = "(unsaved)";  // Named when written (Save): <yaml stem>.vladproj.bin.
  info.cell_vlad_projection_dims = dims;
  info.vlad_projection_training = provenance;
  if (!(weight > 0))
    JANUS_INPUT_ERROR("cell VLAD projection: weight " << weight << ". Violated constraint: 0 < weight <= 1");
  info.Check();
  const size_t kc = static_cast<size_t>(info.cell_vlad_clusters) * info.channels;
  if (mean.size() != kc || axes.size() != kc * static_cast<size_t>(dims))
    JANUS_INPUT_ERROR("cell VLAD projection: a mean of " << mean.size() << " and axes of " << axes.size()
                                                         << " values for " << dims << " axes of " << kc
                                                         << ". Violated constraint: clusters x channels values each");
  mean.insert(mean.end(), axes.begin(), axes.end());
  CheckVladProjection(mean, kc, "cell VLAD projection");
  vlad_projection_ = std::move(mean);
  info_ = info;
}

bool LearnedModel::TooDark(const cv::Mat& image) const { return TooDarkForColours(image, info_); }

void LearnedModel::ReadWhitening(YamlMap& map, const fs::path& yaml_path, const std::string& whitening_id) {
  const size_t in = info_.GlobalDescriptorDims(), out = info_.global_whitening_dims;
  const std::vector<float> values = ReadFloatsBeside(
      map, yaml_path, "global_whitening", info_.global_whitening, whitening_id, in * (out + 1), "whitening",
      "the mean and global_whitening_dims rows (a mean of " + std::to_string(in) + " floats and " +
          std::to_string(out) + " x " + std::to_string(in) + " projection)");
  for (float v : values)
    if (!std::isfinite(v))
      JANUS_INPUT_ERROR(WeightsBeside(yaml_path, info_.global_whitening).string()
                        << ": a non-finite value in the whitening. Violated constraint: every value is finite");
  whitening_mean_.assign(values.begin(), values.begin() + static_cast<long>(in));
  whitening_projection_.assign(values.begin() + static_cast<long>(in), values.end());
}

void LearnedModel::SetWhitening(std::vector<float> mean, std::vector<float> projection, int dims, double weight,
                                const ModelProvenance& provenance) {
  const size_t in = info_.GlobalDescriptorDims();
  if (mean.size() != in || dims < 1 || dims > static_cast<int>(in) || projection.size() != in * dims)
    JANUS_INPUT_ERROR("whitening: a mean of " << mean.size() << " values and a projection of " << projection.size()
                                              << " for " << dims << " dims; the model's global descriptor has "
                                              << in << ". Violated constraint: mean " << in << ", projection dims x "
                                              << in << ", 1 <= dims <= " << in);
  if (!(weight > 0 && weight < 1))
    JANUS_INPUT_ERROR("whitening: weight " << weight << ". Violated constraint: 0 < weight < 1");
  for (const auto* v : {&mean, &projection})
    for (float x : *v)
      if (!std::isfinite(x)) JANUS_INPUT_ERROR("whitening: a non-finite value. Violated constraint: finite values");
  whitening_mean_ = std::move(mean);
  whitening_projection_ = std::move(projection);
  // The file's name is set when it is written (Save): <yaml stem>.whitening.bin.
  info_.global_whitening = "(unsaved)";
  info_.global_whitening_dims = dims;
  info_.global_whitening_weight = weight;
  info_.whitening_training = provenance;
}

std::vector<float> LearnedModel::RetrievalDescriptor(std::vector<float> g, bool dark) const {
  if (!info_.HasWhitening()) return g;
  const int in = info_.GlobalDescriptorDims(), out = info_.global_whitening_dims;
  JANUS_CHECK(static_cast<int>(g.size()) == in);
  if (dark) {  // g alone, its whitened part zeros.
    g.resize(static_cast<size_t>(in) + out, 0.f);
    return g;
  }
  std::vector<double> centred(in);
  for (int k = 0; k < in; ++k) centred[k] = static_cast<double>(g[k]) - whitening_mean_[k];
  std::vector<double> w(out, 0.0);
  double ww = 0;
  for (int r = 0; r < out; ++r) {
    const float* row = whitening_projection_.data() + static_cast<size_t>(r) * in;
    double v = 0;
    for (int k = 0; k < in; ++k) v += row[k] * centred[k];
    w[r] = v;
    ww += v * v;
  }
  // [sqrt(1 - a) g, sqrt(a) unit(P (g - m))].
  const double a = info_.global_whitening_weight, norm = std::sqrt(ww);
  const double g_scale = std::sqrt(1 - a), w_scale = norm == 0 ? 0.0 : std::sqrt(a) / norm;
  for (float& v : g) v = static_cast<float>(v * g_scale);
  for (double v : w) g.push_back(static_cast<float>(v * w_scale));
  return g;
}

}  // namespace janus

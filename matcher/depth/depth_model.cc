#include "matcher/depth/depth_model.h"

#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/io.h"
#include "core/options.h"
#include "matcher/depth/depth_net.h"
#include "matcher/torch_model_file.h"

namespace fs = std::filesystem;
namespace F = torch::nn::functional;

namespace janus {
namespace {

constexpr const char* kFormat = "janus-learned-depth";
constexpr int kFormatVersion = 1;

torch::nn::Conv2d Conv(int in, int out, int stride = 1, int dilation = 1) {
  return torch::nn::Conv2d(
      torch::nn::Conv2dOptions(in, out, 3).stride(stride).padding(dilation).dilation(dilation));
}

// [B, 1, H, W]: the pixel row in [-1, 1].
torch::Tensor RowChannel(const torch::Tensor& like) {
  const long B = like.size(0), H = like.size(2), W = like.size(3);
  return torch::linspace(-1, 1, H, like.options()).view({1, 1, H, 1}).expand({B, 1, H, W});
}

torch::Tensor UpTo(const torch::Tensor& x, const torch::Tensor& like) {
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{like.size(2), like.size(3)})
                               .mode(torch::kBilinear)
                               .align_corners(false));
}

}  // namespace

void DepthModelInfo::Check() const {
  JANUS_CHECK_OPTION(DepthModelInfo, architecture, architecture == "janus-depth-unet-v1");
  JANUS_CHECK_OPTION(DepthModelInfo, input_width, input_width >= 32 && input_width <= 4096 && input_width % 8 == 0);
  JANUS_CHECK_OPTION(DepthModelInfo, input_height, input_height >= 32 && input_height <= 4096 && input_height % 8 == 0);
  JANUS_CHECK_OPTION(DepthModelInfo, mean, mean.size() == 3);
  JANUS_CHECK_OPTION(DepthModelInfo, std, std.size() == 3 && std[0] > 0 && std[1] > 0 && std[2] > 0);
  JANUS_CHECK_OPTION(DepthModelInfo, widths, widths.size() == 4 && widths[0] >= 1 && widths[1] >= 1 &&
                                                 widths[2] >= 1 && widths[3] >= 1 && widths[3] <= 4096);
  JANUS_CHECK_OPTION(DepthModelInfo, head_width, head_width >= 1 && head_width <= 1024);
  JANUS_CHECK_OPTION(DepthModelInfo, min_depth_m, std::isfinite(min_depth_m) && min_depth_m > 0);
  JANUS_CHECK_OPTION(DepthModelInfo, max_depth_m, std::isfinite(max_depth_m) && max_depth_m > min_depth_m);
}

DepthNetImpl::DepthNetImpl(const DepthModelInfo& info)
    : log_min(std::log(info.min_depth_m)), log_max(std::log(info.max_depth_m)) {
  const auto& w = info.widths;
  encoder = register_module("encoder", torch::nn::ModuleList());
  int in = 4;  // RGB + row.
  for (int i = 0; i < 4; ++i) {
    encoder->push_back(torch::nn::Sequential(Conv(in, w[i], 2), torch::nn::ReLU(),
                                             Conv(w[i], w[i], 1, i == 3 ? 2 : 1), torch::nn::ReLU()));
    in = w[i];
  }
  decoder = register_module("decoder", torch::nn::ModuleList());
  // Level 2: up(enc3) ++ enc2 -> w2; level 1: ++ enc1 -> w1; level 0: ++ enc0 -> w0;
  // full resolution: ++ input (4) -> head_width.
  decoder->push_back(Conv(w[3] + w[2], w[2]));
  decoder->push_back(Conv(w[2] + w[1], w[1]));
  decoder->push_back(Conv(w[1] + w[0], w[0]));
  decoder->push_back(Conv(w[0] + 4, info.head_width));
  out = register_module("out", Conv(info.head_width, 1));
}

torch::Tensor DepthNetImpl::Forward(const torch::Tensor& rgb) {
  const torch::Tensor x = torch::cat({rgb, RowChannel(rgb)}, 1);
  std::vector<torch::Tensor> skips;
  torch::Tensor h = x;
  for (size_t i = 0; i < encoder->size(); ++i) {
    h = encoder[i]->as<torch::nn::Sequential>()->forward(h);
    skips.push_back(h);
  }
  // skips: [s/2, s/4, s/8, s/16].
  const torch::Tensor* targets[4] = {&skips[2], &skips[1], &skips[0], &x};
  for (int l = 0; l < 4; ++l) {
    h = torch::cat({UpTo(h, *targets[l]), *targets[l]}, 1);
    h = torch::relu(decoder[l]->as<torch::nn::Conv2d>()->forward(h));
  }
  return log_min + torch::sigmoid(out->forward(h)) * (log_max - log_min);
}

torch::Tensor DepthImagesToInput(const std::vector<cv::Mat>& images, const DepthModelInfo& info) {
  return ImagesToNormalisedRgb(images, info.input_width, info.input_height, info.mean, info.std,
                               "learned depth");
}

DepthModel::~DepthModel() = default;

std::unique_ptr<DepthModel> DepthModel::Create(const DepthModelInfo& info, uint64_t seed) {
  info.Check();
  torch::manual_seed(seed);
  std::unique_ptr<DepthModel> m(new DepthModel());
  m->info_ = info;
  m->holder_ = std::make_unique<DepthNetHolder>(info);
  return m;
}

void DepthModel::Save(const fs::path& yaml_path) const {
  const fs::path weights = fs::path(yaml_path).replace_extension(".pt");
  const_cast<DepthModel*>(this)->weights_id_ = SaveModuleWeights(*holder_->net, weights);
  YAML::Emitter e;
  e << YAML::BeginMap;
  EmitModelFileHead(e, kFormat, kFormatVersion, info_.architecture, weights, weights_id_);
  e << YAML::Key << "output" << YAML::Value << "log_depth";
  EmitModelInput(e, info_);
  e << YAML::Key << "head_width" << YAML::Value << info_.head_width;
  e << YAML::Key << "min_depth_m" << YAML::Value << info_.min_depth_m;
  e << YAML::Key << "max_depth_m" << YAML::Value << info_.max_depth_m;
  EmitTrainingRecord(e, info_);
  e << YAML::EndMap;
  WriteFileAtomic(yaml_path, std::string(e.c_str()) + "\n");
}

std::unique_ptr<DepthModel> DepthModel::Load(const fs::path& yaml_path) {
  if (!fs::is_regular_file(yaml_path))
    JANUS_INPUT_ERROR(yaml_path.string() << ": depth model file is missing or not a regular file");
  YamlMap map(LoadYamlFile(yaml_path), yaml_path.string());
  std::string weights_name, weights_id, output;
  DepthModelInfo info;
  ReadModelFileHead(map, kFormat, kFormatVersion, &info.architecture, &weights_name, &weights_id);
  map.Require("output", &output);
  if (output != "log_depth") map.Fail("output", "expected 'log_depth', got '" + output + "'");
  ReadModelInput(map, &info);
  map.Require("head_width", &info.head_width);
  map.Require("min_depth_m", &info.min_depth_m);
  map.Require("max_depth_m", &info.max_depth_m);
  ReadTrainingRecord(map, &info);
  map.Finish();
  CheckAt(map, [&] { info.Check(); });
  const fs::path weights = RequireWeightsBeside(map, yaml_path, weights_name);
  std::unique_ptr<DepthModel> m(new DepthModel());
  m->info_ = info;
  m->holder_ = std::make_unique<DepthNetHolder>(info);
  LoadModuleWeights(*m->holder_->net, weights, yaml_path, weights_id);
  m->holder_->net->eval();
  m->weights_id_ = weights_id;
  return m;
}

cv::Mat DepthModel::Predict(const cv::Mat& image) const {
  c10::InferenceMode guard;
  const torch::Tensor input = DepthImagesToInput({image}, info_);
  const torch::Tensor log_depth = holder_->net->Forward(input).contiguous();
  cv::Mat small(static_cast<int>(log_depth.size(2)), static_cast<int>(log_depth.size(3)), CV_32FC1);
  std::memcpy(small.ptr<float>(0), log_depth.data_ptr<float>(), small.total() * sizeof(float));
  cv::Mat full = small;
  if (small.cols != image.cols || small.rows != image.rows)
    cv::resize(small, full, image.size(), 0, 0, cv::INTER_LINEAR);
  cv::Mat depth;
  cv::exp(full, depth);
  return depth;
}

void UseOneTorchThreadPerCall() { torch::set_num_threads(1); }

std::string DepthModelWeightsId(const fs::path& yaml_path) {
  try {
    const YAML::Node n = YAML::LoadFile(yaml_path.string());
    if (n.IsMap() && n["weights_id"]) return n["weights_id"].as<std::string>();
  } catch (const std::exception&) {
  }
  return "";
}

}  // namespace janus

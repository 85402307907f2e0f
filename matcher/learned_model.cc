#include "matcher/learned_model.h"

#include <chrono>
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

torch::nn::Conv2d Conv(int in, int out, int stride, int dilation = 1) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3)
                               .stride(stride)
                               .padding(dilation)
                               .dilation(dilation));
}

}  // namespace

void LearnedModelInfo::Check() const {
  JANUS_CHECK_OPTION(LearnedModelInfo, architecture, architecture == "janus-fcn-v1");
  JANUS_CHECK_OPTION(LearnedModelInfo, input_width, input_width >= 32 && input_width <= 4096 && input_width % 16 == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, input_height, input_height >= 32 && input_height <= 4096 && input_height % 16 == 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, mean, mean.size() == 3);
  JANUS_CHECK_OPTION(LearnedModelInfo, std, std.size() == 3 && std[0] > 0 && std[1] > 0 && std[2] > 0);
  JANUS_CHECK_OPTION(LearnedModelInfo, widths, widths.size() == 4 && widths[0] >= 1 && widths[1] >= 1 &&
                                                  widths[2] >= 1 && widths[3] >= 1 && widths[3] <= 4096);
  JANUS_CHECK_OPTION(LearnedModelInfo, channels, channels >= 1 && channels <= 4096);
  JANUS_CHECK_OPTION(LearnedModelInfo, stride, stride == 16);
  JANUS_CHECK_OPTION(LearnedModelInfo, global_dims, global_dims >= 1 && global_dims <= 8192);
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
  norm = register_module(
      "norm", torch::nn::BatchNorm1d(torch::nn::BatchNorm1dOptions(info.channels).affine(false)));
  proj = register_module("proj", torch::nn::Linear(info.channels, info.global_dims));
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
  const_cast<LearnedModel*>(this)->weights_id_ = SaveModuleWeights(*holder_->net, weights);
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << kFormat;
  e << YAML::Key << "format_version" << YAML::Value << kFormatVersion;
  e << YAML::Key << "architecture" << YAML::Value << info_.architecture;
  e << YAML::Key << "weights" << YAML::Value << weights.filename().string();
  e << YAML::Key << "weights_id" << YAML::Value << weights_id_;
  e << YAML::Key << "input_width" << YAML::Value << info_.input_width;
  e << YAML::Key << "input_height" << YAML::Value << info_.input_height;
  e << YAML::Key << "mean" << YAML::Value << YAML::Flow << info_.mean;
  e << YAML::Key << "std" << YAML::Value << YAML::Flow << info_.std;
  e << YAML::Key << "widths" << YAML::Value << YAML::Flow << info_.widths;
  e << YAML::Key << "channels" << YAML::Value << info_.channels;
  e << YAML::Key << "stride" << YAML::Value << info_.stride;
  e << YAML::Key << "global_dims" << YAML::Value << info_.global_dims;
  e << YAML::Key << "training" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "janus_version" << YAML::Value << info_.janus_version;
  e << YAML::Key << "command" << YAML::Value << info_.command;
  e << YAML::Key << "worlds" << YAML::Value << YAML::Flow << info_.training_worlds;
  e << YAML::Key << "steps" << YAML::Value << info_.steps;
  e << YAML::Key << "seconds" << YAML::Value << info_.training_seconds;
  e << YAML::Key << "seed" << YAML::Value << info_.seed;
  e << YAML::Key << "created" << YAML::Value << (info_.created.empty() ? UtcNow() : info_.created);
  e << YAML::EndMap;
  e << YAML::EndMap;
  WriteFileAtomic(yaml_path, std::string(e.c_str()) + "\n");
}

std::unique_ptr<LearnedModel> LearnedModel::Load(const fs::path& yaml_path) {
  YamlMap map(LoadYamlFile(yaml_path), yaml_path.string());
  std::string format, weights_name, weights_id;
  int version = 0;
  map.Require("format", &format);
  if (format != kFormat) map.Fail("format", "expected '" + std::string(kFormat) + "', got '" + format + "'");
  map.Require("format_version", &version);
  if (version != kFormatVersion)
    map.Fail("format_version", "this janus reads version " + std::to_string(kFormatVersion) + ", got " +
                                   std::to_string(version));
  LearnedModelInfo info;
  map.Require("architecture", &info.architecture);
  map.Require("weights", &weights_name);
  map.Require("weights_id", &weights_id);
  map.Require("input_width", &info.input_width);
  map.Require("input_height", &info.input_height);
  map.Require("mean", &info.mean);
  map.Require("std", &info.std);
  map.Require("widths", &info.widths);
  map.Require("channels", &info.channels);
  map.Require("stride", &info.stride);
  map.Require("global_dims", &info.global_dims);
  {
    YamlMap t = map.Child("training");
    t.Get("janus_version", &info.janus_version);
    t.Get("command", &info.command);
    t.Get("worlds", &info.training_worlds);
    t.Get("steps", &info.steps);
    t.Get("seconds", &info.training_seconds);
    t.Get("seed", &info.seed);
    t.Get("created", &info.created);
    t.Finish();
  }
  map.Finish();
  CheckAt(map, [&] { info.Check(); });
  const fs::path weights = WeightsBeside(yaml_path, weights_name);
  if (weights.empty())
    map.Fail("weights", "must be a file name beside the YAML (no folders), got '" + weights_name + "'");
  std::unique_ptr<LearnedModel> m(new LearnedModel());
  m->info_ = info;
  m->holder_ = std::make_unique<LearnedNetHolder>(info);
  LoadModuleWeights(*m->holder_->net, weights, yaml_path, weights_id);
  m->holder_->net->eval();
  m->weights_id_ = weights_id;
  return m;
}

DenseTensor LearnedModel::Extract(const cv::Mat& image) const {
  c10::InferenceMode guard;
  const torch::Tensor input = ImagesToInput({image}, info_);
  const torch::Tensor dense = holder_->net->Dense(input).permute({0, 2, 3, 1}).contiguous();
  const int rows = static_cast<int>(dense.size(1)), cols = static_cast<int>(dense.size(2));
  const int stride = std::max(1, image.cols / cols);
  DenseTensor t(rows, cols, info_.channels, stride);
  std::memcpy(t.data.data(), dense.data_ptr<float>(), t.data.size() * sizeof(float));
  return t;
}

std::vector<float> LearnedModel::Global(const TensorView& tensor) const {
  if (tensor.channels != info_.channels)
    JANUS_INPUT_ERROR("learned global descriptor: tensor has " << tensor.channels
                      << " channels, the model's head expects " << info_.channels);
  c10::InferenceMode guard;
  const torch::Tensor t =
      torch::from_blob(const_cast<float*>(tensor.data), {1, tensor.rows, tensor.cols, tensor.channels},
                       torch::kFloat32)
          .permute({0, 3, 1, 2});
  const torch::Tensor g = holder_->net->Global(t).contiguous();
  return std::vector<float>(g.data_ptr<float>(), g.data_ptr<float>() + g.numel());
}

}  // namespace janus

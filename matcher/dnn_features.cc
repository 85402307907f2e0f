#include "matcher/dnn_features.h"

#include <filesystem>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/options.h"

namespace janus {

void DnnFeatureOptions::Read(YamlMap& map, const std::filesystem::path& base) {
  ReadFeaturePath(map, "model", base, &model);
  ReadFeaturePath(map, "config", base, &config);
  GetYamlFields(&map, this);
}

void DnnFeatureOptions::Emit(YAML::Emitter& e) const {
  e << YAML::Key << "model" << YAML::Value << model;
  e << YAML::Key << "config" << YAML::Value << config;
  EmitYamlFields(e, *this);
}

void DnnFeatureOptions::Check() const {
  JANUS_CHECK_OPTION(DnnFeatureOptions, model, !model.empty());
  JANUS_CHECK_OPTION(DnnFeatureOptions, input_width, input_width >= 1);
  JANUS_CHECK_OPTION(DnnFeatureOptions, input_height, input_height >= 1);
  JANUS_CHECK_OPTION(DnnFeatureOptions, scale, scale > 0);
  JANUS_CHECK_OPTION(DnnFeatureOptions, stride, stride >= 0);
}

std::string DnnFeatureOptions::ConfigString() const {
  std::ostringstream s;
  // v2: tensors extracted before the fix of the shared-output-buffer race in
  // DnnFeatureExtractor::Extract (multi-threaded extraction could mix frames) must not be
  // reused from feature stores and stage caches.
  s << "dnn;v2;model=" << model << ";config=" << config << ";layer=" << output_layer
    << ";in=" << input_width << "x" << input_height << ";scale=" << scale << ";mean=" << mean_r
    << "," << mean_g << "," << mean_b << ";swap_rb=" << swap_rb << ";stride=" << stride;
  return s.str();
}

void RegisterDnnFeatures() {
  RegisterFeatureExtractor<DnnFeatureOptions>();
}

DnnFeatureExtractor::DnnFeatureExtractor(const DnnFeatureOptions& options) : options_(options) {
  options_.Check();
  for (const std::string& f : {options_.model, options_.config})
    if (!f.empty() && !std::filesystem::exists(f))
      JANUS_INPUT_ERROR("dnn features: model file '" << f << "' does not exist");
  try {
    net_ = cv::dnn::readNet(options_.model, options_.config);
  } catch (const cv::Exception& e) {
    JANUS_INPUT_ERROR("dnn features: OpenCV cannot load '" << options_.model << "'"
                                                           << (options_.config.empty() ? "" : " with '" + options_.config + "'")
                                                           << ": " << e.err);
  }
  if (net_.empty()) JANUS_INPUT_ERROR("dnn features: OpenCV loaded an empty network from '" << options_.model << "'");
  net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  if (!options_.output_layer.empty()) {
    const auto names = LayerNames();
    if (std::find(names.begin(), names.end(), options_.output_layer) == names.end()) {
      const std::string dym = DidYouMean(options_.output_layer, names);
      JANUS_INPUT_ERROR("dnn features: '" << options_.model << "' has no layer '"
                                          << options_.output_layer << "'"
                                          << (dym.empty() ? "" : " (did you mean '" + dym + "'?)"));
    }
  }
}

std::vector<std::string> DnnFeatureExtractor::LayerNames() const {
  std::vector<std::string> names = net_.getLayerNames();
  for (const auto& n : net_.getUnconnectedOutLayersNames())
    if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

DenseTensor DnnFeatureExtractor::Extract(const cv::Mat& image) const {
  if (image.empty() || image.depth() != CV_8U)
    JANUS_INPUT_ERROR("dnn features: image must be 8-bit grey or BGR");
  cv::Mat bgr;
  if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  else bgr = image;
  // blobFromImage subtracts the mean in the channel order after the swap.
  const cv::Scalar mean = options_.swap_rb ? cv::Scalar(options_.mean_r, options_.mean_g, options_.mean_b)
                                           : cv::Scalar(options_.mean_b, options_.mean_g, options_.mean_r);
  const cv::Mat blob = cv::dnn::blobFromImage(bgr, options_.scale,
                                              cv::Size(options_.input_width, options_.input_height),
                                              mean, options_.swap_rb, false, CV_32F);
  cv::Mat out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    net_.setInput(blob);
    try {
      // forward() returns a view of the network's own output buffer, which the next
      // forward pass (another thread's, once the lock is released) overwrites: copy it
      // while the lock is held.
      out = (options_.output_layer.empty() ? net_.forward() : net_.forward(options_.output_layer)).clone();
    } catch (const cv::Exception& e) {
      JANUS_INPUT_ERROR("dnn features: forward pass of '" << options_.model << "' failed: " << e.err);
    }
  }
  if (out.dims != 4 || out.size[0] != 1)
    JANUS_INPUT_ERROR("dnn features: layer '" << options_.output_layer << "' of '" << options_.model
                                              << "' gives a " << out.dims
                                              << "-D blob; a 1 x C x h x w feature map is required");
  const int C = out.size[1], h = out.size[2], w = out.size[3];
  const int stride = options_.stride > 0 ? options_.stride : std::max(1, options_.input_width / w);
  DenseTensor t(h, w, C, stride);
  const float* src = out.ptr<float>();
  for (int k = 0; k < C; ++k)
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) t.At(r, c, k) = src[(static_cast<size_t>(k) * h + r) * w + c];
  return t;
}

}  // namespace janus

// Dense features from any OpenCV DNN model: the output blob (1 x C x h x w) of a named layer
// becomes an h x w x C tensor.
#pragma once

#include <mutex>

#include <opencv2/dnn.hpp>

#include "core/yaml_fields.h"
#include "matcher/feature_extractor.h"

namespace janus {

class DnnFeatureExtractor;

struct DnnFeatureOptions : FeatureBackendOptionsFor<DnnFeatureOptions, DnnFeatureExtractor> {
  static constexpr const char* kBackend = "dnn";
  std::string model;              // Model file (.onnx, .caffemodel, .pb, .weights); required.
  std::string config;             // Companion file (.prototxt, .pbtxt, .cfg); "" if none.
  std::string output_layer;       // Name of the layer whose output is the tensor; "" = last.
  int input_width = 640;          // Network input width, pixels.
  int input_height = 480;         // Network input height, pixels.
  double scale = 1.0 / 255.0;     // Pixel scale applied after mean subtraction.
  double mean_r = 0, mean_g = 0, mean_b = 0;  // Mean subtracted per channel (0-255 units).
  bool swap_rb = true;            // Feed RGB (true) or BGR (false).
  int stride = 0;                 // Grid stride in input pixels; 0 = input_width / output cols.

  // The `dnn` YAML map after its two paths (model, config, resolved against the file's folder).
  JANUS_YAML_FIELDS(output_layer, input_width, input_height, scale, mean_r, mean_g, mean_b, swap_rb,
                    stride)
  // `model` and `config` given relative resolve against `base`.
  void Read(YamlMap& map, const std::filesystem::path& base) override;
  void Emit(YAML::Emitter& e) const override;
  void Check() const override;
  std::string ConfigString() const override;
};

// Registers "dnn" (matcher/feature_backends.h calls it).
void RegisterDnnFeatures();

class DnnFeatureExtractor : public FeatureExtractor {
 public:
  // Loads the network; InputError naming the file when it is missing or unreadable.
  explicit DnnFeatureExtractor(const DnnFeatureOptions& options);
  std::string Name() const override { return "dnn"; }
  std::string ConfigString() const override { return options_.ConfigString(); }
  DenseTensor Extract(const cv::Mat& image) const override;
  // Names of the network's layers (for messages and discovery).
  std::vector<std::string> LayerNames() const;

 private:
  DnnFeatureOptions options_;
  mutable cv::dnn::Net net_;
  mutable std::mutex mutex_;  // cv::dnn::Net::forward is not re-entrant.
};

}  // namespace janus

// Dense feature extraction: image -> DenseTensor (rows x cols x C with its stride).
//
// Backends, selected by name (FeatureExtractor::Create):
//   "builtin"  weight-free, deterministic multi-scale oriented + colour-opponent filter bank,
//              max-pooled to a stride-16 grid and randomly projected to C channels
//              (docs/method.md; ../shared/guides/FEATURES.md).
//   "dnn"      any OpenCV DNN model (ONNX, Caffe, TensorFlow, Darknet) and an output layer.
//   "npz"      precomputed tensors in seq2single's layout (kpDesc_C5Tensor/<name>/NNNNNNN.npz).
//   "learned"  a network trained in simulation by `janus train features` (matcher/learned_model.h).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "matcher/dense_tensor.h"

namespace YAML {
class Emitter;
}

namespace janus {

class YamlMap;

struct BuiltinFeatureOptions {
  int channels = 256;             // Output channels C (= keypoints per frame).
  int stride = 16;                // Output grid stride in input pixels (640x480 -> 30x40).
  int working_width = 320;        // Width the image is resized to before filtering; 0 = native.
  int pyramid_levels = 4;         // Pyramid levels (each pyrDown halves the size).
  int orientations = 8;           // Filter orientations theta = k * pi / orientations.
  std::string filter = "gabor";   // "gabor" (29x29, lambda 4) or "dog" (derivative of Gaussian).
  bool colour = true;             // Colour-opponent block (off automatically on greyscale input).
  double colour_weight = 0.5;     // Weight of the colour block against the texture block.
  unsigned long long seed = 1;    // Seed of the fixed random projection.
  void Check() const;
  std::string ConfigString() const;  // Canonical "key=value;..." (hashed into the store key).
};

struct DnnFeatureOptions {
  std::string model;              // Model file (.onnx, .caffemodel, .pb, .weights); required.
  std::string config;             // Companion file (.prototxt, .pbtxt, .cfg); "" if none.
  std::string output_layer;       // Name of the layer whose output is the tensor; "" = last.
  int input_width = 640;          // Network input width, pixels.
  int input_height = 480;         // Network input height, pixels.
  double scale = 1.0 / 255.0;     // Pixel scale applied after mean subtraction.
  double mean_r = 0, mean_g = 0, mean_b = 0;  // Mean subtracted per channel (0-255 units).
  bool swap_rb = true;            // Feed RGB (true) or BGR (false).
  int stride = 0;                 // Grid stride in input pixels; 0 = input_width / output cols.
  void Check() const;
  std::string ConfigString() const;
};

struct NpzFeatureOptions {
  std::string folder;             // kpDesc_C5Tensor/<name>/ holding NNNNNNN.npz (arr_0 rows x cols x C).
  int stride = 16;                // Grid stride the tensors were computed at.
  void Check() const;
  std::string ConfigString() const;
};

struct LearnedFeatureOptions {
  // Model description (<name>.yaml beside <name>.pt). A relative path resolves against the
  // current directory, then against the janus source tree (the committed models/).
  std::string model = "models/janus-features-v1.yaml";
  void Check() const;
  // The model file as it will be opened (see above).
  std::string ResolvedModel() const;
};

struct FeatureExtractorOptions {
  std::string type = "builtin";   // "builtin", "dnn", "npz" or "learned".
  BuiltinFeatureOptions builtin;
  DnnFeatureOptions dnn;
  NpzFeatureOptions npz;
  LearnedFeatureOptions learned;
  void Check() const;
  // Canonical description of the selected backend: hashed into the feature-store key.
  std::string ConfigString() const;
};

// Reads FeatureExtractorOptions from a YAML map:
//   type: dnn
//   dnn: {model: x.onnx, output_layer: ..., input_width: 640, ...}
// Relative model paths resolve against the folder of the YAML file when
// `paths_relative_to_file` (a features file given with --features-config), else against
// the current directory (the features block of a sweep YAML, whose dataset and output
// paths are relative to the current directory too).
void ReadFeatureExtractorOptions(YamlMap& map, FeatureExtractorOptions* options,
                                 bool paths_relative_to_file = true);
// Writes `options` as the map ReadFeatureExtractorOptions reads (type and the type's own
// sub-map, every field), so that reading it back gives the same ConfigString.
void EmitFeatureExtractorOptions(YAML::Emitter& e, const FeatureExtractorOptions& options);

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  static std::unique_ptr<FeatureExtractor> Create(const FeatureExtractorOptions& options);

  virtual std::string Name() const = 0;
  // Canonical configuration (see FeatureExtractorOptions::ConfigString).
  virtual std::string ConfigString() const = 0;
  // True when tensors come from files (npz) rather than from images.
  virtual bool precomputed() const { return false; }
  // Dense tensor of an image (CV_8UC3 BGR or CV_8UC1 grey). Deterministic.
  virtual DenseTensor Extract(const cv::Mat& image) const = 0;
  // Precomputed backends: the tensor of frame `frame` (0-based); InputError if missing.
  virtual DenseTensor Load(int frame) const;
  // Precomputed backends: number of frames available.
  virtual int NumFrames() const { return 0; }
};

}  // namespace janus

// The weight-free builtin dense features (docs/method.md): a multi-scale bank of oriented
// even/odd filters (Gabor or derivative-of-Gaussian) on 4 pyramid levels, half-wave split,
// max-pooled to the stride grid, colour opponents, square root + L2 per block, and a fixed
// seeded random projection to C channels with ReLU and square root.
#pragma once

#include "core/yaml_fields.h"
#include "matcher/feature_extractor.h"

namespace janus {

class BuiltinFeatureExtractor;

struct BuiltinFeatureOptions : FeatureBackendOptionsFor<BuiltinFeatureOptions, BuiltinFeatureExtractor> {
  static constexpr const char* kBackend = "builtin";
  int channels = 256;             // Output channels C (= keypoints per frame).
  int stride = 16;                // Output grid stride in input pixels (640x480 -> 30x40).
  int working_width = 320;        // Width the image is resized to before filtering; 0 = native.
  int pyramid_levels = 4;         // Pyramid levels (each pyrDown halves the size).
  int orientations = 8;           // Filter orientations theta = k * pi / orientations.
  std::string filter = "gabor";   // "gabor" (29x29, lambda 4) or "dog" (derivative of Gaussian).
  bool colour = true;             // Colour-opponent block (off automatically on greyscale input).
  double colour_weight = 0.5;     // Weight of the colour block against the texture block.
  unsigned long long seed = 1;    // Seed of the fixed random projection.

  // The `builtin` YAML map: Read and Emit.
  JANUS_YAML_FIELDS(channels, stride, working_width, pyramid_levels, orientations, filter, colour,
                    colour_weight, seed)
  void Read(YamlMap& map, const std::filesystem::path& base) override;
  void Emit(YAML::Emitter& e) const override;
  void Check() const override;
  std::string ConfigString() const override;  // Canonical "key=value;..." (hashed into the store key).
};

// Registers "builtin" (matcher/feature_backends.h calls it).
void RegisterBuiltinFeatures();

class BuiltinFeatureExtractor : public FeatureExtractor {
 public:
  explicit BuiltinFeatureExtractor(const BuiltinFeatureOptions& options);
  std::string Name() const override { return "builtin"; }
  std::string ConfigString() const override { return options_.ConfigString(); }
  DenseTensor Extract(const cv::Mat& image) const override;
  // Dimension of the pre-projection descriptor (texture + colour).
  int raw_dims() const { return raw_dims_; }

 private:
  BuiltinFeatureOptions options_;
  int texture_dims_ = 0;
  int raw_dims_ = 0;
  std::vector<cv::Mat> even_, odd_;   // Gabor kernels per orientation (filter = gabor).
  std::vector<float> projection_;     // C x raw_dims, row-major.
};

}  // namespace janus

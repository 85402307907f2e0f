// Precomputed tensors in seq2single's layout: <folder>/NNNNNNN.npz (7-digit frame index),
// arr_0 of shape rows x cols x C (float32 or float64).
#pragma once

#include "matcher/feature_extractor.h"

namespace janus {

class NpzFeatureExtractor;

struct NpzFeatureOptions : FeatureBackendOptionsFor<NpzFeatureOptions, NpzFeatureExtractor> {
  static constexpr const char* kBackend = "npz";
  std::string folder;             // kpDesc_C5Tensor/<name>/ holding NNNNNNN.npz (arr_0 rows x cols x C).
  int stride = 16;                // Grid stride the tensors were computed at.

  void Read(YamlMap& map, const std::filesystem::path& base) override;
  void Emit(YAML::Emitter& e) const override;
  void Check() const override;
  std::string ConfigString() const override;
};

// Registers "npz" (matcher/feature_backends.h calls it).
void RegisterNpzFeatures();

class NpzFeatureExtractor : public FeatureExtractor, public PrecomputedTensors {
 public:
  // Lists the folder; InputError if it is missing, empty or not numbered 0..N-1.
  explicit NpzFeatureExtractor(const NpzFeatureOptions& options);
  std::string Name() const override { return "npz"; }
  FeatureExtractorCapabilities Capabilities() const override {
    FeatureExtractorCapabilities c;
    c.precomputed = this;
    return c;
  }
  std::string ConfigString() const override { return options_.ConfigString(); }
  // Failure: npz tensors are loaded by frame.
  DenseTensor Extract(const cv::Mat& image) const override;
  DenseTensor Load(int frame) const override;
  int NumFrames() const override { return num_frames_; }

 private:
  NpzFeatureOptions options_;
  int num_frames_ = 0;
};

// "0000042.npz"
std::string Seq2SingleTensorName(int frame);
// Reads one seq2single tensor file (arr_0 rows x cols x C).
DenseTensor ReadSeq2SingleTensor(const std::filesystem::path& path, int stride);
void WriteSeq2SingleTensor(const std::filesystem::path& path, const TensorView& tensor);

}  // namespace janus

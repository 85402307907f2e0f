// Precomputed tensors in seq2single's layout: <folder>/NNNNNNN.npz (7-digit frame index),
// arr_0 of shape rows x cols x C (float32 or float64).
#pragma once

#include "matcher/feature_extractor.h"

namespace janus {

class NpzFeatureExtractor : public FeatureExtractor {
 public:
  // Lists the folder; InputError if it is missing, empty or not numbered 0..N-1.
  explicit NpzFeatureExtractor(const NpzFeatureOptions& options);
  std::string Name() const override { return "npz"; }
  std::string ConfigString() const override { return options_.ConfigString(); }
  bool precomputed() const override { return true; }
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

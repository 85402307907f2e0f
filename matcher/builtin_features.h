// The weight-free builtin dense features (docs/method.md): a multi-scale bank of oriented
// even/odd filters (Gabor or derivative-of-Gaussian) on 4 pyramid levels, half-wave split,
// max-pooled to the stride grid, colour opponents, square root + L2 per block, and a fixed
// seeded random projection to C channels with ReLU and square root.
#pragma once

#include "matcher/feature_extractor.h"

namespace janus {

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

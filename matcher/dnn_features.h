// Dense features from any OpenCV DNN model: the output blob (1 x C x h x w) of a named layer
// becomes an h x w x C tensor.
#pragma once

#include <mutex>

#include <opencv2/dnn.hpp>

#include "matcher/feature_extractor.h"

namespace janus {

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

// The "learned" feature backend: a network trained in simulation (matcher/learned_model.h)
// gives the dense tensor, and its global head gives the descriptor for top-N retrieval
// (`retrieval: learned` in a sweep, `janus match --retrieval learned`).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "matcher/feature_extractor.h"
#include "matcher/global_descriptor.h"
#include "matcher/learned_model.h"

namespace janus {

class LearnedFeatureExtractor : public FeatureExtractor {
 public:
  // Loads the model (InputError naming the file when it is missing or mismatched). Sets
  // libtorch to one intra-op thread: frames are extracted in parallel by the caller, which
  // keeps the tensors identical whatever the thread count.
  explicit LearnedFeatureExtractor(const LearnedFeatureOptions& options);
  std::string Name() const override { return "learned"; }
  std::string ConfigString() const override;
  DenseTensor Extract(const cv::Mat& image) const override;
  const LearnedModel& model() const { return *model_; }

 private:
  LearnedFeatureOptions options_;
  std::unique_ptr<LearnedModel> model_;
};

// Global descriptors of every tensor from the model's head (rows L2-normalised), computed
// in parallel over tensors (`threads`, 0 = all cores).
GlobalDescriptors LearnedGlobalDescriptors(const LearnedModel& model,
                                           const std::vector<TensorView>& tensors, int threads = 0);

}  // namespace janus

#include "matcher/learned_features.h"

#include <sstream>

#include <torch/torch.h>

#include "core/error.h"
#include "matcher/parallel.h"

namespace janus {

LearnedFeatureExtractor::LearnedFeatureExtractor(const LearnedFeatureOptions& options)
    : options_(options) {
  options_.Check();
  torch::set_num_threads(1);
  model_ = LearnedModel::Load(options_.ResolvedModel());
}

std::string LearnedFeatureExtractor::ConfigString() const {
  // The weights' size and hash, not the path: a retrained model never reuses a store entry.
  std::ostringstream s;
  s << "learned;v1;weights=" << model_->weights_id() << ";C=" << model_->info().channels
    << ";in=" << model_->info().input_width << "x" << model_->info().input_height;
  return s.str();
}

DenseTensor LearnedFeatureExtractor::Extract(const cv::Mat& image) const { return model_->Extract(image); }

GlobalDescriptors LearnedGlobalDescriptors(const LearnedModel& model,
                                           const std::vector<TensorView>& tensors, int threads) {
  GlobalDescriptors out;
  out.source = "learned";
  out.rows.resize(static_cast<long>(tensors.size()), model.info().global_dims);
  ParallelFor(static_cast<long>(tensors.size()), threads, [&](long i) {
    const std::vector<float> g = model.Global(tensors[i]);
    for (int d = 0; d < model.info().global_dims; ++d) out.rows(i, d) = g[d];
  });
  return out;
}

}  // namespace janus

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
#include "matcher/place_matcher.h"

namespace janus {

class LearnedFeatureExtractor;

struct LearnedFeatureOptions : FeatureBackendOptionsFor<LearnedFeatureOptions, LearnedFeatureExtractor> {
  static constexpr const char* kBackend = "learned";
  // Model description (<name>.yaml beside <name>.pt). A relative path resolves against the
  // current directory, then against the janus source tree (the committed models/).
  std::string model = "models/janus-features-v14.yaml";

  // The model file as it will be opened (see above).
  std::string ResolvedModel() const;

  // A `model` given relative resolves against `base`.
  void Read(YamlMap& map, const std::filesystem::path& base) override;
  void Emit(YAML::Emitter& e) const override;
  void Check() const override;
  // The path, the weights' size:hash and the size:hash of the model YAML's description (every
  // key but the provenance: also the inference-time keys the weights do not hold, such as
  // global_tensor_weight), so that sweep units and caches computed with other weights or
  // another description under the same path are never reused.
  std::string ConfigString() const override;
};

// Registers "learned" (matcher/feature_backends.h calls it).
void RegisterLearnedFeatures();

class LearnedFeatureExtractor : public FeatureExtractor {
 public:
  // Loads the model (InputError naming the file when it is missing or mismatched). Sets
  // libtorch to one intra-op thread: frames are extracted in parallel by the caller, which
  // keeps the tensors identical whatever the thread count.
  explicit LearnedFeatureExtractor(const LearnedFeatureOptions& options);
  std::string Name() const override { return "learned"; }
  std::string ConfigString() const override;
  // The key of the global descriptors this model's head gives: ConfigString (the tensor's
  // key) plus the size:hash of the model YAML's description (as LearnedFeatureOptions's),
  // whose inference-time keys change the descriptors but not the tensor.
  std::string GlobalConfigString() const;
  // The model's global head (and GlobalConfigString) for top-N retrieval.
  FeatureExtractorCapabilities Capabilities() const override;
  DenseTensor Extract(const cv::Mat& image) const override;
  const LearnedModel& model() const { return *model_; }

 private:
  LearnedFeatureOptions options_;
  std::unique_ptr<LearnedModel> model_;
  std::string description_id_;  // Of the model YAML as loaded (see GlobalConfigString).
};

// Global descriptors of every frame of a traverse from the model's head (rows L2-normalised),
// in parallel over frames (`threads`, 0 = all cores): from the tensors (tensor_mean head) or
// from the traverse's images (image_halves head: needs traverse.dataset). With
// `exchange_halves` an image_halves row is [right, left]: what the reference would see of the
// same place when the two cameras look in opposite directions (ignored by tensor_mean).
GlobalDescriptors LearnedGlobalDescriptors(const LearnedModel& model, const MatchTraverse& traverse,
                                           int threads = 0, bool exchange_halves = false);

// Whether two traverse cameras look in opposite directions along the route, from the
// metadata alone (each camera's mounting and each traverse's direction, not the poses):
// false when either traverse's direction is unknown (imports) or a camera looks sideways.
bool CamerasLookOpposite(const Dataset& a, const std::string& traverse_a, const std::string& camera_a,
                         const Dataset& b, const std::string& traverse_b, const std::string& camera_b);

}  // namespace janus

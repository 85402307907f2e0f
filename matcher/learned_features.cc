#include "matcher/learned_features.h"

#include <cmath>
#include <sstream>
#include <utility>

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "core/dataset.h"
#include "core/error.h"
#include "core/options.h"
#include "matcher/parallel.h"

namespace janus {

std::string LearnedFeatureOptions::ResolvedModel() const {
  const std::filesystem::path p(model);
  if (p.is_absolute() || std::filesystem::exists(p)) return model;
  const std::filesystem::path shipped = std::filesystem::path(JANUS_SOURCE_DIR) / p;
  return std::filesystem::exists(shipped) ? shipped.string() : model;
}

void LearnedFeatureOptions::Read(YamlMap& map, const std::filesystem::path& base) {
  ReadFeaturePath(map, "model", base, &model);
}

void LearnedFeatureOptions::Emit(YAML::Emitter& e) const { e << YAML::Key << "model" << YAML::Value << model; }

void LearnedFeatureOptions::Check() const { JANUS_CHECK_OPTION(LearnedFeatureOptions, model, !model.empty()); }

namespace {

// The weights_id of a model YAML and the size:hash of its description: every key but the
// provenance (`training`, `whitening_training`, `vlad_training`), re-emitted so that layout and comments do not count. The
// description holds what the weights do not (global_tensor_weight, colour_min_luminance, and
// whatever key comes next), so a key built from it changes whenever the model computes
// something else. {"unreadable", "unreadable"} for a file that does not parse (loading it
// then fails with the reason).
std::pair<std::string, std::string> ModelIds(const std::string& yaml_path) {
  try {
    YAML::Node n = YAML::LoadFile(yaml_path);
    if (!n.IsMap()) return {"unreadable", "unreadable"};
    const std::string weights = n["weights_id"] ? n["weights_id"].as<std::string>() : "unreadable";
    n.remove("training");
    n.remove("whitening_training");
    n.remove("vlad_training");
    n.remove("gate_training");
    YAML::Emitter e;
    e << n;
    return {weights, LearnedWeightsId(e.c_str())};
  } catch (const std::exception&) {
    return {"unreadable", "unreadable"};
  }
}

}  // namespace

std::string LearnedFeatureOptions::ConfigString() const {
  const auto [weights, description] = ModelIds(ResolvedModel());
  return "learned;model=" + model + ";weights=" + weights + ";description=" + description;
}

void RegisterLearnedFeatures() {
  RegisterFeatureExtractor<LearnedFeatureOptions>();
}

LearnedFeatureExtractor::LearnedFeatureExtractor(const LearnedFeatureOptions& options)
    : options_(options) {
  options_.Check();
  torch::set_num_threads(1);
  model_ = LearnedModel::Load(options_.ResolvedModel());
  description_id_ = ModelIds(options_.ResolvedModel()).second;
}

std::string LearnedFeatureExtractor::ConfigString() const {
  // The weights' size and hash, not the path: a retrained model never reuses a store entry.
  std::ostringstream s;
  s << "learned;v1;weights=" << model_->weights_id() << ";C=" << model_->info().channels
    << ";in=" << model_->info().input_width << "x" << model_->info().input_height;
  // Absent at 1, so the stores of models without the key keep their entries.
  if (model_->info().descriptor_pooling != 1) s << ";pool=" << model_->info().descriptor_pooling;
  if (model_->info().cell_context_weight > 0) s << ";context=" << model_->info().cell_context_weight;
  if (model_->info().cell_half_mean_weight > 0) s << ";half_mean=" << model_->info().cell_half_mean_weight;
  // The VLAD context reads the centres and the projection files, which the description names.
  if (model_->info().HasVladContext())
    s << ";vlad_context=" << model_->info().cell_vlad_context_weight << ";description=" << description_id_;
  return s.str();
}

std::string LearnedFeatureExtractor::GlobalConfigString() const {
  return "learned-global;" + ConfigString() + ";description=" + description_id_;
}

FeatureExtractorCapabilities LearnedFeatureExtractor::Capabilities() const {
  FeatureExtractorCapabilities c;
  c.global_head = model_.get();
  c.global_head_key = GlobalConfigString();
  return c;
}

DenseTensor LearnedFeatureExtractor::Extract(const cv::Mat& image) const { return model_->Extract(image); }

GlobalDescriptors LearnedGlobalDescriptors(const LearnedModel& model, const MatchTraverse& traverse,
                                           int threads, bool exchange_halves) {
  GlobalDescriptors out;
  out.source = traverse.name + " (learned " + model.info().global_head + ")";
  const long n = traverse.num_frames();
  const int dims = model.info().RetrievalDims();
  out.rows.resize(n, dims);
  const bool from_image = model.GlobalFromImage();
  if (from_image && traverse.dataset == nullptr)
    JANUS_INPUT_ERROR(traverse.name << ": the learned global head (" << model.info().global_head << ") needs the traverse's images");
  ParallelFor(n, threads, [&](long i) {
    std::vector<float> g;
    bool dark = false;
    if (from_image) {
      const cv::Mat rgb = traverse.dataset->ReadRgb(traverse.traverse, traverse.camera, static_cast<int>(i));
      g = model.GlobalOfImage(rgb, &traverse.tensors[i]);  // This model's tensors, as for tensor_mean.
      dark = model.TooDark(rgb);
      if (exchange_halves) model.ExchangeHalves(g.data());
    } else {
      g = model.Global(traverse.tensors[i]);
    }
    g = model.RetrievalDescriptor(std::move(g), dark);
    for (int d = 0; d < dims; ++d) out.rows(i, d) = g[d];
  });
  return out;
}

namespace {
// +1 when the camera looks along the route's forward direction, -1 against it, 0 sideways
// or unknown.
int RouteLookingSign(const Dataset& d, const std::string& traverse, const std::string& camera) {
  const TraverseInfo t = d.ReadTraverse(traverse);
  if (t.direction != "forward" && t.direction != "backward") return 0;
  const MountedCamera mc = d.ReadCalib(traverse, camera);
  // The optical axis in the vehicle frame (x forward).
  const Eigen::Vector3d axis = mc.camera_from_vehicle.Inverse().rotation * Eigen::Vector3d::UnitZ();
  if (std::abs(axis.x()) < 0.5) return 0;
  const int along = axis.x() > 0 ? 1 : -1;
  return t.direction == "forward" ? along : -along;
}
}  // namespace

bool CamerasLookOpposite(const Dataset& a, const std::string& traverse_a, const std::string& camera_a,
                         const Dataset& b, const std::string& traverse_b, const std::string& camera_b) {
  const int sa = RouteLookingSign(a, traverse_a, camera_a), sb = RouteLookingSign(b, traverse_b, camera_b);
  return sa != 0 && sb != 0 && sa != sb;
}

}  // namespace janus

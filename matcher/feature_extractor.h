// Dense feature extraction: image -> DenseTensor (rows x cols x C with its stride).
//
// One interface for every backend, selected by name (`type:`) through the registry below.
// Each backend owns its options (a FeatureBackendOptions subclass: its YAML sub-map, checks
// and canonical string) and registers itself; matcher/feature_backends.h registers the
// built-in ones:
//   "builtin"  weight-free, deterministic multi-scale oriented + colour-opponent filter bank,
//              max-pooled to a stride-16 grid and randomly projected to C channels
//              (matcher/builtin_features.h; docs/method.md; ../shared/guides/FEATURES.md).
//   "dnn"      any OpenCV DNN model (ONNX, Caffe, TensorFlow, Darknet) and an output layer
//              (matcher/dnn_features.h).
//   "npz"      precomputed tensors in seq2single's layout (kpDesc_C5Tensor/<name>/NNNNNNN.npz;
//              matcher/npz_features.h).
//   "learned"  a network trained in simulation by `janus train features`
//              (matcher/learned_features.h, matcher/learned_model.h).
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "matcher/dense_tensor.h"

namespace YAML {
class Emitter;
}

namespace janus {

class FeatureExtractor;
class LearnedModel;
class YamlMap;

// The options one backend owns: the keys of its YAML sub-map (`<type>: {...}` beside
// `type:`), their checks and the canonical string. A backend's options are a plain struct
// with a commented default per field and `static constexpr const char* kBackend` = the
// name it registers under, derived from FeatureBackendOptionsFor (below).
class FeatureBackendOptions {
 public:
  virtual ~FeatureBackendOptions() = default;
  virtual std::unique_ptr<FeatureBackendOptions> Clone() const = 0;
  // Reads the keys of the backend's sub-map (the caller Finish()es the map and runs Check
  // at it). Relative file paths given in the map resolve against `base` ("": they stay
  // relative to the current directory); see ReadFeaturePath.
  virtual void Read(YamlMap& map, const std::filesystem::path& base) = 0;
  // Writes every field as the key Read reads, inside the sub-map.
  virtual void Emit(YAML::Emitter& e) const = 0;
  // OptionViolation naming the field, its value and the constraint.
  virtual void Check() const = 0;
  // Canonical "key=value;..." hashed into sweep-unit and stage-cache keys: the same options
  // must always give the same string, or cached results are lost or mixed.
  virtual std::string ConfigString() const = 0;
  // The extractor these options describe (it checks them and loads the backend's files).
  virtual std::unique_ptr<FeatureExtractor> Create() const = 0;
};

// For FeatureBackendOptions::Read: reads file path `key` into *path and, when the map gives
// a non-empty relative path and `base` is not empty, joins it to `base`. A default that is
// not given stays as it is (the learned model's default resolves against the source tree).
void ReadFeaturePath(YamlMap& map, const std::string& key, const std::filesystem::path& base,
                     std::string* path);

struct FeatureExtractorOptions {
  std::string type = "builtin";   // A registered backend: FeatureExtractorBackends().

  FeatureExtractorOptions() = default;
  FeatureExtractorOptions(const FeatureExtractorOptions& other);
  FeatureExtractorOptions& operator=(const FeatureExtractorOptions& other);
  FeatureExtractorOptions(FeatureExtractorOptions&&) = default;
  FeatureExtractorOptions& operator=(FeatureExtractorOptions&&) = default;

  // The options of backend T (T::kBackend, whatever `type` selects): T's defaults until
  // set or read. Every backend keeps its own, as the YAML map keeps every sub-map.
  template <typename T>
  T& Backend();
  template <typename T>
  const T& Backend() const;
  // The same by name: the registered backend's defaults on first use; InputError naming
  // the known backends for an unknown name.
  FeatureBackendOptions& Backend(const std::string& name);
  // The options of backend `name` if they were set or read, else null (defaults apply).
  const FeatureBackendOptions* Find(const std::string& name) const;

  // OptionViolation for an unregistered type; then the selected backend's Check.
  void Check() const;
  // Canonical description of the selected backend: hashed into the feature-store key.
  std::string ConfigString() const;

 private:
  // Backends whose options were set or read.
  std::map<std::string, std::unique_ptr<FeatureBackendOptions>> backends_;
};

// Reads FeatureExtractorOptions from a YAML map:
//   type: dnn
//   dnn: {model: x.onnx, output_layer: ..., input_width: 640, ...}
// Every registered backend's sub-map is read (and its keys checked); only the selected one
// is checked for its constraints. Relative model paths resolve against the folder of the
// YAML file when `paths_relative_to_file` (a features file given with --features-config),
// else against the current directory (the features block of a sweep YAML, whose dataset
// and output paths are relative to the current directory too).
void ReadFeatureExtractorOptions(YamlMap& map, FeatureExtractorOptions* options,
                                 bool paths_relative_to_file = true);
// Writes `options` as the map ReadFeatureExtractorOptions reads (type and the type's own
// sub-map, every field), so that reading it back gives the same ConfigString.
void EmitFeatureExtractorOptions(YAML::Emitter& e, const FeatureExtractorOptions& options);

// Frames a backend reads from its own files instead of computing them from images.
class PrecomputedTensors {
 public:
  virtual ~PrecomputedTensors() = default;
  // Number of frames available.
  virtual int NumFrames() const = 0;
  // The tensor of frame `frame` (0-based); InputError if missing.
  virtual DenseTensor Load(int frame) const = 0;
};

// Where a backend's tensors come from, so that callers (the feature store) need not know
// the backend.
struct FeatureExtractorCapabilities {
  // Non-null when the tensors are read rather than computed (npz): frames come from here
  // (owned by the extractor) and Extract is unavailable. Null: Extract(image) computes them.
  const PrecomputedTensors* precomputed = nullptr;
  // Non-null when the backend's model has a global descriptor head of its own (learned):
  // the model (owned by the extractor), for top-N retrieval without a VLAD codebook, and the
  // key of the descriptors it gives (for the stage cache).
  const LearnedModel* global_head = nullptr;
  std::string global_head_key;
};

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  // Checks `options` and creates the backend `options.type` selects.
  static std::unique_ptr<FeatureExtractor> Create(const FeatureExtractorOptions& options);

  virtual std::string Name() const = 0;
  virtual FeatureExtractorCapabilities Capabilities() const { return {}; }
  // Canonical configuration of the extractor (for the feature-store key; it may say more
  // than the options' ConfigString, e.g. the learned model's shape).
  virtual std::string ConfigString() const = 0;
  // Dense tensor of an image (CV_8UC3 BGR or CV_8UC1 grey). Deterministic.
  virtual DenseTensor Extract(const cv::Mat& image) const = 0;
};

// Clone and Create of a backend's options `Options`, whose extractor `Extractor` is
// constructed from `const Options&`: `struct FooOptions : FeatureBackendOptionsFor<FooOptions,
// FooExtractor>`.
template <typename Options, typename Extractor>
class FeatureBackendOptionsFor : public FeatureBackendOptions {
 public:
  std::unique_ptr<FeatureBackendOptions> Clone() const override {
    return std::make_unique<Options>(static_cast<const Options&>(*this));
  }
  std::unique_ptr<FeatureExtractor> Create() const override {
    return std::make_unique<Extractor>(static_cast<const Options&>(*this));
  }
};

// A feature backend known by name. The registry knows only the backends registered
// (matcher/feature_backends.h RegisterBuiltinFeatureExtractors() registers the built-in
// ones, and every function below calls it first).
struct FeatureExtractorBackend {
  // Name `type:` and --features select it by ("builtin", ...), non-empty and unique.
  std::string name;
  // The backend's default options (its FeatureBackendOptions subclass).
  std::function<std::unique_ptr<FeatureBackendOptions>()> default_options;
};

// Adds `backend` to the registry (thread-safe). Registering a name twice, an empty name
// or no default_options function is a bug: an internal check aborts.
void RegisterFeatureExtractor(FeatureExtractorBackend backend);

// Registers the backend whose options are `Options`, under Options::kBackend.
template <typename Options>
void RegisterFeatureExtractor() {
  RegisterFeatureExtractor({Options::kBackend, [] { return std::make_unique<Options>(); }});
}

// Names of the registered backends, in registration order.
std::vector<std::string> FeatureExtractorBackends();

// Default options of backend `name`; InputError naming the known backends otherwise.
std::unique_ptr<FeatureBackendOptions> DefaultFeatureBackendOptions(const std::string& name);

template <typename T>
T& FeatureExtractorOptions::Backend() {
  std::unique_ptr<FeatureBackendOptions>& slot = backends_[T::kBackend];
  if (!slot) slot = std::make_unique<T>();
  return dynamic_cast<T&>(*slot);  // std::bad_cast if T does not own its name: a bug.
}

template <typename T>
const T& FeatureExtractorOptions::Backend() const {
  static const T defaults{};
  const FeatureBackendOptions* set = Find(T::kBackend);
  return set ? dynamic_cast<const T&>(*set) : defaults;
}

}  // namespace janus

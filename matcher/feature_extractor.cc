#include "matcher/feature_extractor.h"

#include <algorithm>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/named_registry.h"
#include "core/options.h"
#include "matcher/feature_backends.h"

namespace janus {
namespace {

NamedRegistry<FeatureExtractorBackend>& TheRegistry() {
  static NamedRegistry<FeatureExtractorBackend> registry("feature extractor");
  return registry;
}

// The options of the selected backend: the ones set or read, else its defaults (kept in
// *defaults for the caller's scope).
const FeatureBackendOptions& Selected(const FeatureExtractorOptions& o,
                                      std::unique_ptr<FeatureBackendOptions>* defaults) {
  if (const FeatureBackendOptions* set = o.Find(o.type)) return *set;
  *defaults = DefaultFeatureBackendOptions(o.type);
  return **defaults;
}

}  // namespace

void ReadFeaturePath(YamlMap& map, const std::string& key, const std::filesystem::path& base,
                     std::string* path) {
  const bool given = map.Has(key);
  map.Get(key, path);
  if (given && !path->empty() && std::filesystem::path(*path).is_relative() && !base.empty())
    *path = (base / *path).lexically_normal().string();
}

FeatureExtractorOptions::FeatureExtractorOptions(const FeatureExtractorOptions& other) : type(other.type) {
  for (const auto& [name, options] : other.backends_) backends_[name] = options->Clone();
}

FeatureExtractorOptions& FeatureExtractorOptions::operator=(const FeatureExtractorOptions& other) {
  if (this != &other) *this = FeatureExtractorOptions(other);
  return *this;
}

FeatureBackendOptions& FeatureExtractorOptions::Backend(const std::string& name) {
  std::unique_ptr<FeatureBackendOptions>& slot = backends_[name];
  if (!slot) {
    try {
      slot = DefaultFeatureBackendOptions(name);
    } catch (...) {
      backends_.erase(name);
      throw;
    }
  }
  return *slot;
}

const FeatureBackendOptions* FeatureExtractorOptions::Find(const std::string& name) const {
  const auto it = backends_.find(name);
  return it == backends_.end() ? nullptr : it->second.get();
}

void FeatureExtractorOptions::Check() const {
  const std::vector<std::string> names = FeatureExtractorBackends();
  if (std::find(names.begin(), names.end(), type) == names.end()) {
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    throw OptionViolation("FeatureExtractorOptions", "type", type, "type is a registered backend (" + known + ")");
  }
  std::unique_ptr<FeatureBackendOptions> defaults;
  Selected(*this, &defaults).Check();
}

std::string FeatureExtractorOptions::ConfigString() const {
  std::unique_ptr<FeatureBackendOptions> defaults;
  return Selected(*this, &defaults).ConfigString();
}

void ReadFeatureExtractorOptions(YamlMap& map, FeatureExtractorOptions* o, bool paths_relative_to_file) {
  map.Get("type", &o->type);
  const std::filesystem::path base =
      paths_relative_to_file ? std::filesystem::path(map.file()).parent_path() : std::filesystem::path();
  // Every backend's sub-map, in registration order, so that a typo in one that is not
  // selected is still reported.
  for (const std::string& name : FeatureExtractorBackends()) {
    YamlMap sub = map.Child(name);
    FeatureBackendOptions& b = o->Backend(name);
    b.Read(sub, base);
    sub.Finish();
    CheckAt(sub, [&] {
      if (o->type == name) b.Check();
    });
  }
  map.Finish();
  CheckAt(map, [&] { o->Check(); });
}

void EmitFeatureExtractorOptions(YAML::Emitter& e, const FeatureExtractorOptions& o) {
  std::unique_ptr<FeatureBackendOptions> defaults;
  const FeatureBackendOptions& selected = Selected(o, &defaults);
  e << YAML::BeginMap << YAML::Key << "type" << YAML::Value << o.type;
  e << YAML::Key << o.type << YAML::Value << YAML::BeginMap;
  selected.Emit(e);
  e << YAML::EndMap << YAML::EndMap;
}

std::unique_ptr<FeatureExtractor> FeatureExtractor::Create(const FeatureExtractorOptions& o) {
  o.Check();
  std::unique_ptr<FeatureBackendOptions> defaults;
  return Selected(o, &defaults).Create();
}

void RegisterFeatureExtractor(FeatureExtractorBackend backend) {
  JANUS_CHECK_MSG(backend.default_options,
                  "feature extractor backend '" << backend.name << "' without a default_options function");
  TheRegistry().Add(std::move(backend));
}

std::vector<std::string> FeatureExtractorBackends() {
  RegisterBuiltinFeatureExtractors();
  return TheRegistry().Names();
}

std::unique_ptr<FeatureBackendOptions> DefaultFeatureBackendOptions(const std::string& name) {
  RegisterBuiltinFeatureExtractors();
  return TheRegistry().Find(name).default_options();
}

}  // namespace janus

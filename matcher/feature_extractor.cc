#include "matcher/feature_extractor.h"

#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/options.h"
#include "matcher/builtin_features.h"
#include "matcher/dnn_features.h"
#include "matcher/learned_features.h"
#include "matcher/npz_features.h"

namespace janus {

void BuiltinFeatureOptions::Check() const {
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, channels, channels >= 1);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, stride, stride >= 2);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, working_width, working_width == 0 || working_width >= 16);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, pyramid_levels, pyramid_levels >= 1 && pyramid_levels <= 6);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, orientations, orientations >= 1 && orientations <= 32);
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, filter, filter == "gabor" || filter == "dog");
  JANUS_CHECK_OPTION(BuiltinFeatureOptions, colour_weight, colour_weight >= 0);
}

std::string BuiltinFeatureOptions::ConfigString() const {
  std::ostringstream s;
  s << "builtin;v1;C=" << channels << ";stride=" << stride << ";width=" << working_width
    << ";levels=" << pyramid_levels << ";orient=" << orientations << ";filter=" << filter
    << ";colour=" << colour << ";cw=" << colour_weight << ";seed=" << seed;
  return s.str();
}

void DnnFeatureOptions::Check() const {
  JANUS_CHECK_OPTION(DnnFeatureOptions, model, !model.empty());
  JANUS_CHECK_OPTION(DnnFeatureOptions, input_width, input_width >= 1);
  JANUS_CHECK_OPTION(DnnFeatureOptions, input_height, input_height >= 1);
  JANUS_CHECK_OPTION(DnnFeatureOptions, scale, scale > 0);
  JANUS_CHECK_OPTION(DnnFeatureOptions, stride, stride >= 0);
}

std::string DnnFeatureOptions::ConfigString() const {
  std::ostringstream s;
  // v2: tensors extracted before the fix of the shared-output-buffer race in
  // DnnFeatureExtractor::Extract (multi-threaded extraction could mix frames) must not be
  // reused from feature stores and stage caches.
  s << "dnn;v2;model=" << model << ";config=" << config << ";layer=" << output_layer
    << ";in=" << input_width << "x" << input_height << ";scale=" << scale << ";mean=" << mean_r
    << "," << mean_g << "," << mean_b << ";swap_rb=" << swap_rb << ";stride=" << stride;
  return s.str();
}

void NpzFeatureOptions::Check() const {
  JANUS_CHECK_OPTION(NpzFeatureOptions, folder, !folder.empty());
  JANUS_CHECK_OPTION(NpzFeatureOptions, stride, stride >= 1);
}

std::string NpzFeatureOptions::ConfigString() const {
  std::ostringstream s;
  s << "npz;folder=" << folder << ";stride=" << stride;
  return s.str();
}

void LearnedFeatureOptions::Check() const {
  JANUS_CHECK_OPTION(LearnedFeatureOptions, model, !model.empty());
}

std::string LearnedFeatureOptions::ResolvedModel() const {
  const std::filesystem::path p(model);
  if (p.is_absolute() || std::filesystem::exists(p)) return model;
  const std::filesystem::path shipped = std::filesystem::path(JANUS_SOURCE_DIR) / p;
  return std::filesystem::exists(shipped) ? shipped.string() : model;
}

void FeatureExtractorOptions::Check() const {
  JANUS_CHECK_OPTION(FeatureExtractorOptions, type,
                     type == "builtin" || type == "dnn" || type == "npz" || type == "learned");
  if (type == "builtin") builtin.Check();
  if (type == "dnn") dnn.Check();
  if (type == "npz") npz.Check();
  if (type == "learned") learned.Check();
}

std::string FeatureExtractorOptions::ConfigString() const {
  if (type == "dnn") return dnn.ConfigString();
  if (type == "npz") return npz.ConfigString();
  if (type == "learned") {
    // The weights' size:hash from the model YAML, so that sweep units and caches computed
    // with other weights under the same path are never reused.
    std::string id = "unreadable";
    try {
      const YAML::Node n = YAML::LoadFile(learned.ResolvedModel());
      if (n.IsMap() && n["weights_id"]) id = n["weights_id"].as<std::string>();
    } catch (const std::exception&) {
    }
    return "learned;model=" + learned.model + ";weights=" + id;
  }
  return builtin.ConfigString();
}

void ReadFeatureExtractorOptions(YamlMap& map, FeatureExtractorOptions* o, bool paths_relative_to_file) {
  map.Get("type", &o->type);
  {
    YamlMap b = map.Child("builtin");
    b.Get("channels", &o->builtin.channels);
    b.Get("stride", &o->builtin.stride);
    b.Get("working_width", &o->builtin.working_width);
    b.Get("pyramid_levels", &o->builtin.pyramid_levels);
    b.Get("orientations", &o->builtin.orientations);
    b.Get("filter", &o->builtin.filter);
    b.Get("colour", &o->builtin.colour);
    b.Get("colour_weight", &o->builtin.colour_weight);
    b.Get("seed", &o->builtin.seed);
    b.Finish();
    CheckAt(b, [&] { if (o->type == "builtin") o->builtin.Check(); });
  }
  {
    YamlMap d = map.Child("dnn");
    d.Get("model", &o->dnn.model);
    d.Get("config", &o->dnn.config);
    d.Get("output_layer", &o->dnn.output_layer);
    d.Get("input_width", &o->dnn.input_width);
    d.Get("input_height", &o->dnn.input_height);
    d.Get("scale", &o->dnn.scale);
    d.Get("mean_r", &o->dnn.mean_r);
    d.Get("mean_g", &o->dnn.mean_g);
    d.Get("mean_b", &o->dnn.mean_b);
    d.Get("swap_rb", &o->dnn.swap_rb);
    d.Get("stride", &o->dnn.stride);
    d.Finish();
    // Relative model paths are relative to the YAML file (or stay relative to the current
    // directory).
    const std::filesystem::path base =
        paths_relative_to_file ? std::filesystem::path(map.file()).parent_path() : std::filesystem::path();
    for (std::string* p : {&o->dnn.model, &o->dnn.config})
      if (!p->empty() && std::filesystem::path(*p).is_relative() && !base.empty())
        *p = (base / *p).lexically_normal().string();
    CheckAt(d, [&] { if (o->type == "dnn") o->dnn.Check(); });
  }
  {
    YamlMap n = map.Child("npz");
    n.Get("folder", &o->npz.folder);
    n.Get("stride", &o->npz.stride);
    n.Finish();
    CheckAt(n, [&] { if (o->type == "npz") o->npz.Check(); });
  }
  {
    YamlMap l = map.Child("learned");
    l.Get("model", &o->learned.model);
    l.Finish();
    const std::filesystem::path base =
        paths_relative_to_file ? std::filesystem::path(map.file()).parent_path() : std::filesystem::path();
    if (std::filesystem::path(o->learned.model).is_relative() && !base.empty() && l.Has("model"))
      o->learned.model = (base / o->learned.model).lexically_normal().string();
    CheckAt(l, [&] { if (o->type == "learned") o->learned.Check(); });
  }
  map.Finish();
  CheckAt(map, [&] { o->Check(); });
}

void EmitFeatureExtractorOptions(YAML::Emitter& e, const FeatureExtractorOptions& o) {
  e << YAML::BeginMap << YAML::Key << "type" << YAML::Value << o.type;
  e << YAML::Key << o.type << YAML::Value << YAML::BeginMap;
  auto kv = [&](const char* key, const auto& value) { e << YAML::Key << key << YAML::Value << value; };
  if (o.type == "builtin") {
    const BuiltinFeatureOptions& b = o.builtin;
    kv("channels", b.channels);
    kv("stride", b.stride);
    kv("working_width", b.working_width);
    kv("pyramid_levels", b.pyramid_levels);
    kv("orientations", b.orientations);
    kv("filter", b.filter);
    kv("colour", b.colour);
    kv("colour_weight", b.colour_weight);
    kv("seed", b.seed);
  } else if (o.type == "dnn") {
    const DnnFeatureOptions& d = o.dnn;
    kv("model", d.model);
    kv("config", d.config);
    kv("output_layer", d.output_layer);
    kv("input_width", d.input_width);
    kv("input_height", d.input_height);
    kv("scale", d.scale);
    kv("mean_r", d.mean_r);
    kv("mean_g", d.mean_g);
    kv("mean_b", d.mean_b);
    kv("swap_rb", d.swap_rb);
    kv("stride", d.stride);
  } else if (o.type == "npz") {
    kv("folder", o.npz.folder);
    kv("stride", o.npz.stride);
  } else if (o.type == "learned") {
    kv("model", o.learned.model);
  }
  e << YAML::EndMap << YAML::EndMap;
}

DenseTensor FeatureExtractor::Load(int frame) const {
  JANUS_FAILURE(Name() << " features are computed from images, not loaded");
}

std::unique_ptr<FeatureExtractor> FeatureExtractor::Create(const FeatureExtractorOptions& o) {
  o.Check();
  if (o.type == "dnn") return std::make_unique<DnnFeatureExtractor>(o.dnn);
  if (o.type == "npz") return std::make_unique<NpzFeatureExtractor>(o.npz);
  if (o.type == "learned") return std::make_unique<LearnedFeatureExtractor>(o.learned);
  return std::make_unique<BuiltinFeatureExtractor>(o.builtin);
}

}  // namespace janus

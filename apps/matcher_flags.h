// CLI flags shared by extract / match / export / evaluate: feature backend and traverse sources.
#pragma once

#include <string>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include "core/options.h"
#include "core/safe_path.h"
#include "matcher/builtin_features.h"
#include "matcher/feature_extractor.h"
#include "matcher/learned_features.h"
#include "matcher/pipeline.h"

namespace janus::apps {

// --sequence-anchor centre|start|end (matcher/place_matcher.h SequenceAnchor).
inline CLI::Option* AddSequenceAnchorOption(CLI::App* cmd, SequenceAnchor* anchor) {
  return cmd
      ->add_option_function<std::string>(
          "--sequence-anchor", [anchor](const std::string& name) { ParseSequenceAnchor(name, anchor); },
          "Where each candidate sits in its reference sequence: centre (default), start (the "
          "candidate and the l - 1 frames after it) or end (the l - 1 frames before it)")
      ->check(CLI::IsMember({"centre", "start", "end"}));
}

// A dataset's reference and query traverses and cameras: --ref-traverse, --ref-camera,
// --query-traverse, --query-camera, and the same names with underscores in the .yaml that
// janus match writes beside its matches and janus evaluate reads.
struct TraversePairFlags {
  std::string ref_traverse, ref_camera = "front", query_traverse, query_camera = "front";

  // `traverse_note` and `camera_note` end each help text, e.g. "dataset mode", "default front".
  void Add(CLI::App* cmd, const std::string& traverse_note, const std::string& camera_note) {
    cmd->add_option("--ref-traverse", ref_traverse, "Reference traverse (" + traverse_note + ")");
    cmd->add_option("--ref-camera", ref_camera, "Reference camera (" + camera_note + ")");
    cmd->add_option("--query-traverse", query_traverse, "Query traverse (" + traverse_note + ")");
    cmd->add_option("--query-camera", query_camera, "Query camera (" + camera_note + ")");
  }
  void Emit(YAML::Emitter& e) const {
    e << YAML::Key << "ref_traverse" << YAML::Value << ref_traverse;
    e << YAML::Key << "query_traverse" << YAML::Value << query_traverse;
    e << YAML::Key << "ref_camera" << YAML::Value << ref_camera;
    e << YAML::Key << "query_camera" << YAML::Value << query_camera;
  }
  // Each key present replaces its flag's value.
  void Read(YamlMap& map) {
    map.Get("ref_traverse", &ref_traverse);
    map.Get("query_traverse", &query_traverse);
    map.Get("ref_camera", &ref_camera);
    map.Get("query_camera", &query_camera);
  }
};

struct FeatureFlags {
  std::string type = "builtin";   // --features
  std::string config;             // --features-config (YAML with FeatureExtractorOptions)
  int channels = 0;               // --channels (builtin; 0 = default)
  std::string store;              // --store
  std::string model;              // --model (learned; default the committed model)

  void Add(CLI::App* cmd) {
    std::string backends;
    for (const std::string& b : FeatureExtractorBackends()) backends += (backends.empty() ? "" : ", ") + b;
    cmd->add_option("--features", type, "Feature backend: " + backends + " (default builtin)");
    cmd->add_option("--model", model, "Learned features: model YAML (default models/janus-features-v14.yaml)");
    cmd->add_option("--features-config", config,
                    "YAML file of feature options (type, and a sub-map per backend: builtin:, dnn:, ...)");
    cmd->add_option("--channels", channels, "Builtin features: channels C (default 256)");
    cmd->add_option("--store", store, "Feature store root (default <dataset>/cache/features)");
  }
  FeatureExtractorOptions Resolve() const {
    FeatureExtractorOptions o;
    if (!config.empty()) {
      YamlMap map(LoadYamlFile(config), config);
      ReadFeatureExtractorOptions(map, &o);
    }
    if (!config.empty() && type != "builtin" && type != o.type)
      JANUS_INPUT_ERROR("--features " << type << " contradicts type '" << o.type << "' in " << config);
    if (config.empty()) o.type = type;
    if (channels > 0) o.Backend<BuiltinFeatureOptions>().channels = channels;
    if (!model.empty()) o.Backend<LearnedFeatureOptions>().model = model;
    if (!store.empty()) CheckOutputFolder(store, "--store", "feature store root", /*from_file=*/false);
    o.Check();
    return o;
  }
};

}  // namespace janus::apps

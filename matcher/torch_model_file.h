// The parts of a janus model file (<name>.yaml description + <name>.pt libtorch weights)
// that do not depend on what the network is: shared by the learned features
// (matcher/learned_model.h) and the learned depth (matcher/depth/depth_model.h).
//
// The weights are identified by "<bytes>:<FNV-1a 64 hex>" of the .pt file (weights_id, kept in
// the YAML); loading checks that id and every parameter's and buffer's shape against the
// module the description builds (libtorch's own Module::load does not), so a truncated, stale
// or mismatched file is an InputError naming the file, never a silent misuse.
//
// Included only by files that build or train torch modules.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "core/options.h"

namespace janus {

// "<bytes>:<fnv1a64 hex>" of a weights file's contents.
std::string WeightsId(const std::string& bytes);
// The current UTC time as 2026-12-15T16:20:00Z (the `created` key of model YAMLs).
std::string UtcNow();
// The first parameter or buffer of `module` (recursively) that `archive` lacks or holds with
// another shape: "name: what", or "" when every one fits.
std::string FirstMismatch(const torch::nn::Module& module, torch::serialize::InputArchive& archive,
                          const std::string& prefix = "");
// Copies every parameter and buffer of `source` (a loaded model's network: every check of
// LoadModuleWeights made) whose name and shape match into `module`; returns how many tensors
// were copied (training's --init-from).
int CopyMatching(torch::nn::Module& module, const torch::nn::Module& source);
// Sets every parameter and buffer of `module` to the mean of the tensors of the same name and
// shape among `sources` (each of them a loaded model's network), over those that have it: a
// uniform model soup (Wortsman et al., ICML 2022) of runs from one starting point. Integer
// buffers (BatchNorm's batch count) take the last source's. Returns how many tensors were set
// (training's --init-from with --init-average).
int AverageMatching(torch::nn::Module& module, const std::vector<const torch::nn::Module*>& sources);

// Serialises `module` into `weights` atomically; returns its weights_id.
std::string SaveModuleWeights(const torch::nn::Module& module, const std::filesystem::path& weights);

// The weights file a model YAML names: `weights_name` must be a bare file name beside the
// YAML (InputError via `fail_key` otherwise is the caller's job: returns "" when it is not).
std::filesystem::path WeightsBeside(const std::filesystem::path& yaml_path, const std::string& weights_name);

// Loads `weights` into `module` after checking that the file exists, that its size:hash is
// `weights_id`, that its zip container and every pickle in it are sound (walked before
// libtorch reads them), that it carries no TorchScript code but what this libtorch writes
// for `module` (a freshly built network of the described architecture), and that every
// parameter and buffer has the module's shape and type, contiguous inside its storage.
// InputError naming the file (and the YAML that describes it) on any problem.
void LoadModuleWeights(torch::nn::Module& module, const std::filesystem::path& weights,
                       const std::filesystem::path& yaml_path, const std::string& weights_id);

// ---------------------------------------------------------------------------- the YAML
// The keys every model YAML shares, written and read in one place. `Info` is
// LearnedModelInfo or DepthModelInfo: both carry the input and training fields by the same
// names.

// format, format_version, architecture, weights (the file name of `weights`), weights_id:
// the first keys of a model YAML, in this order.
void EmitModelFileHead(YAML::Emitter& e, const char* format, int format_version,
                       const std::string& architecture, const std::filesystem::path& weights,
                       const std::string& weights_id);
// Reads those keys (all required): InputError at the key when format or format_version is
// not the one this janus reads.
void ReadModelFileHead(YamlMap& map, const char* format, int format_version, std::string* architecture,
                       std::string* weights_name, std::string* weights_id);
// The weights file `weights_name` beside the YAML of `map` (at yaml_path); InputError at the
// key 'weights' when it is not a bare file name.
std::filesystem::path RequireWeightsBeside(YamlMap& map, const std::filesystem::path& yaml_path,
                                           const std::string& weights_name);

// input_width, input_height, mean, std, widths (the encoder's stage widths).
template <class Info>
void EmitModelInput(YAML::Emitter& e, const Info& info) {
  e << YAML::Key << "input_width" << YAML::Value << info.input_width;
  e << YAML::Key << "input_height" << YAML::Value << info.input_height;
  e << YAML::Key << "mean" << YAML::Value << YAML::Flow << info.mean;
  e << YAML::Key << "std" << YAML::Value << YAML::Flow << info.std;
  e << YAML::Key << "widths" << YAML::Value << YAML::Flow << info.widths;
}
template <class Info>
void ReadModelInput(YamlMap& map, Info* info) {
  map.Require("input_width", &info->input_width);
  map.Require("input_height", &info->input_height);
  map.Require("mean", &info->mean);
  map.Require("std", &info->std);
  map.Require("widths", &info->widths);
}

// The `training:` map (or another `key`, for a part fitted later: whitening_training):
// janus_version, command, worlds, steps, seconds, seed and created (now, when info.created is
// empty). `Info` is a ModelProvenance or derives from one.
template <class Info>
void EmitTrainingRecord(YAML::Emitter& e, const Info& info, const char* key = "training") {
  e << YAML::Key << key << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "janus_version" << YAML::Value << info.janus_version;
  e << YAML::Key << "command" << YAML::Value << info.command;
  e << YAML::Key << "worlds" << YAML::Value << YAML::Flow << info.training_worlds;
  e << YAML::Key << "steps" << YAML::Value << info.steps;
  e << YAML::Key << "seconds" << YAML::Value << info.training_seconds;
  e << YAML::Key << "seed" << YAML::Value << info.seed;
  e << YAML::Key << "created" << YAML::Value << (info.created.empty() ? UtcNow() : info.created);
  e << YAML::EndMap;
}
// Reads the `training:` map (or `key`; every key optional, no other key allowed).
template <class Info>
void ReadTrainingRecord(YamlMap& map, Info* info, const char* key = "training") {
  YamlMap t = map.Child(key);
  t.Get("janus_version", &info->janus_version);
  t.Get("command", &info->command);
  t.Get("worlds", &info->training_worlds);
  t.Get("steps", &info->steps);
  t.Get("seconds", &info->training_seconds);
  t.Get("seed", &info->seed);
  t.Get("created", &info->created);
  t.Finish();
}

// Images (CV_8UC3 BGR or CV_8UC1, any size) -> [B, 3, height, width] float, resized
// (INTER_AREA), RGB planes, (x / 255 - mean) / std. `who` prefixes the InputError of an
// empty or non-8-bit image.
torch::Tensor ImagesToNormalisedRgb(const std::vector<cv::Mat>& images, int width, int height,
                                    const std::vector<double>& mean, const std::vector<double>& std,
                                    const std::string& who);

}  // namespace janus

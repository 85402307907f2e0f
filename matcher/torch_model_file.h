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

namespace janus {

// "<bytes>:<fnv1a64 hex>" of a weights file's contents.
std::string WeightsId(const std::string& bytes);
// The current UTC time as 2026-12-15T16:20:00Z (the `created` key of model YAMLs).
std::string UtcNow();
// The first parameter or buffer of `module` (recursively) that `archive` lacks or holds with
// another shape: "name: what", or "" when every one fits.
std::string FirstMismatch(const torch::nn::Module& module, torch::serialize::InputArchive& archive,
                          const std::string& prefix = "");
// Copies every parameter and buffer of `archive` whose name and shape match into `module`;
// returns how many tensors were copied (training's --init-from).
int CopyMatching(torch::nn::Module& module, torch::serialize::InputArchive& archive);

// Serialises `module` into `weights` atomically; returns its weights_id.
std::string SaveModuleWeights(const torch::nn::Module& module, const std::filesystem::path& weights);

// The weights file a model YAML names: `weights_name` must be a bare file name beside the
// YAML (InputError via `fail_key` otherwise is the caller's job: returns "" when it is not).
std::filesystem::path WeightsBeside(const std::filesystem::path& yaml_path, const std::string& weights_name);

// Loads `weights` into `module` after checking that the file exists, that its size:hash is
// `weights_id` and that every parameter and buffer has the shape the module expects.
// InputError naming the file (and the YAML that describes it) on any problem.
void LoadModuleWeights(torch::nn::Module& module, const std::filesystem::path& weights,
                       const std::filesystem::path& yaml_path, const std::string& weights_id);

// Images (CV_8UC3 BGR or CV_8UC1, any size) -> [B, 3, height, width] float, resized
// (INTER_AREA), RGB planes, (x / 255 - mean) / std. `who` prefixes the InputError of an
// empty or non-8-bit image.
torch::Tensor ImagesToNormalisedRgb(const std::vector<cv::Mat>& images, int width, int height,
                                    const std::vector<double>& mean, const std::vector<double>& std,
                                    const std::string& who);

}  // namespace janus

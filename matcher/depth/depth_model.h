// A monocular depth network trained in simulation (`janus train depth`, docs/depth_and_baselines.md):
// a small U-Net-like encoder-decoder that predicts log depth from one RGB image, the kind of
// estimate the paper filters keypoints with (UnDEMoN on the rear camera, Garg et al. 2019).
//
// A model is two files side by side, in the same scheme as the learned features
// (matcher/torch_model_file.h): <name>.yaml (architecture, input size and normalisation,
// widths, depth range, how it was trained, the weights' size:hash) and <name>.pt (libtorch
// weights). Loading checks the description, the weights' size:hash and every parameter's
// shape: a missing, truncated or mismatched file is an InputError naming the file.
//
// This header is free of libtorch; matcher/depth/depth_net.h has the torch module.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "matcher/torch_model.h"

namespace janus {

struct DepthModelInfo : ModelProvenance {
  std::string architecture = "janus-depth-unet-v1";  // The only architecture so far.
  int input_width = 160;    // Images are resized to this before the net (any multiple of 8).
  int input_height = 120;
  std::vector<double> mean = {0.485, 0.456, 0.406};  // RGB mean of [0, 1] pixels.
  std::vector<double> std = {0.229, 0.224, 0.225};   // RGB standard deviation.
  std::vector<int> widths = {16, 32, 64, 128};       // Channels of the four stride-2 encoder stages.
  int head_width = 8;        // Channels of the full-resolution decoder stage.
  double min_depth_m = 0.5;  // Output range: log depth = log min + sigmoid(z) (log max - log min).
  double max_depth_m = 80;
  void Check() const;
};

class DepthNetHolder;  // Owns the torch module (depth_net.h).

class DepthModel : public TorchModelFile<DepthModelInfo, DepthNetHolder> {
 public:
  ~DepthModel();
  // Create (freshly initialised, seeded), Load, Save: as matcher/torch_model.h says.
  static std::unique_ptr<DepthModel> Create(const DepthModelInfo& info, uint64_t seed);
  static std::unique_ptr<DepthModel> Load(const std::filesystem::path& yaml_path);
  void Save(const std::filesystem::path& yaml_path) const;

  // Depth in metres (CV_32FC1, planar z, every pixel in [min_depth_m, max_depth_m]) of an
  // image (CV_8UC3 BGR or CV_8UC1) at the image's size: the net runs at the input size and
  // its log depth is resized bilinearly. Thread-safe (inference only) and deterministic:
  // the caller fixes libtorch's intra-op threads (the learned depth source sets one and
  // parallelises over frames).
  cv::Mat Predict(const cv::Mat& image) const;

 private:
  DepthModel() = default;
};

// Sets libtorch's intra-op threads to one (process-wide), so that each Predict runs on the
// calling thread only and frames can run in parallel with results independent of their count.
void UseOneTorchThreadPerCall();

// The weights_id a model YAML records, or "" when it cannot be read (for cache keys: equal
// ids give equal depth).
std::string DepthModelWeightsId(const std::filesystem::path& yaml_path);

}  // namespace janus

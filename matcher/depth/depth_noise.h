// Seeded, composable noise models that turn ground-truth depth into the depth an
// imperfect estimator would give (docs/method.md, "Depth sources and baselines").
//
// Every model has exactly one severity knob. Models compose in list order; each frame's
// noise is seeded by (seed, traverse, camera, frame) only, so the output does not depend
// on the order in which frames are processed or on the thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace YAML {
class Emitter;
}

namespace janus {

class YamlMap;

// What a noise model may need to know about the frame it perturbs.
struct DepthNoiseFrame {
  double focal_px = 0;    // Horizontal focal length of the camera, pixels (fx).
  double baseline_m = 0;  // Stereo baseline used by disparity-space noise, metres.
};

// One noise model: a type name and its severity.
struct DepthNoiseModelOptions {
  // One of DepthNoiseModelTypes():
  //  multiplicative_gaussian  z' = z (1 + s n), n ~ N(0, 1); s = relative sigma.
  //  disparity_gaussian       disparity f b / z plus s n pixels; depth error grows with z^2
  //                           (f: the camera's fx, b: DepthNoiseOptions::baseline_m).
  //  inverse_depth_gaussian   1 / z plus s n (s in 1/m): the same z^2 growth independent of
  //                           the image resolution (disparity noise of s f b pixels).
  //  scale                    z' = z exp(s n), one n per frame (monocular scale ambiguity);
  //                           s = sigma of the log scale factor.
  //  edge_bleeding            depth within s pixels of a discontinuity becomes the mean of
  //                           the valid depths in a (2s+1)^2 window (smeared edges);
  //                           s = radius in pixels (an integer).
  //  holes                    each valid pixel loses its depth (0) with probability s.
  //  quantisation             z' = q round(z / q) with q = s metres (0 results become q).
  //  range_limit              z' = min(z, s): the bounded output range of an estimator.
  // A non-positive result of the Gaussian models is no depth (0). edge_bleeding finds the
  // discontinuities of its input, so put it before the random models in a chain.
  std::string type = "multiplicative_gaussian";
  double severity = 0;  // See above; >= 0 (holes: <= 1; edge_bleeding: an integer;
                        // range_limit: > 0).

  void Check() const;
};

// The names accepted as DepthNoiseModelOptions::type.
const std::vector<std::string>& DepthNoiseModelTypes();

// A chain of noise models applied to gt depth.
struct DepthNoiseOptions {
  // Named preset whose models are applied before `models` ("" = none). Presets:
  // "monocular-like" (DepthNoisePreset documents its numbers).
  std::string preset;
  std::vector<DepthNoiseModelOptions> models;  // Applied in order after the preset's.
  uint64_t seed = 0;        // Noise seed, mixed with traverse, camera and frame.
  double baseline_m = 0.54;  // Baseline for disparity_gaussian, metres (KITTI's 0.54 m).

  void Check() const;
  // The preset's models followed by `models`.
  std::vector<DepthNoiseModelOptions> ResolvedModels() const;
};

// The names accepted as DepthNoiseOptions::preset (besides "").
const std::vector<std::string>& DepthNoisePresets();
// The models of a named preset; InputError naming the preset and listing the valid ones.
std::vector<DepthNoiseModelOptions> DepthNoisePreset(const std::string& name);

// Applies one model in place. `depth` is CV_32FC1 metres, 0 = no depth; zeros stay zero
// (except where edge_bleeding fills nothing: it never creates depth where there was none).
void ApplyDepthNoiseModel(const DepthNoiseModelOptions& model, const DepthNoiseFrame& frame,
                          uint64_t seed, cv::Mat* depth);

// The seed of one frame's noise: independent of processing order.
uint64_t DepthNoiseFrameSeed(uint64_t seed, const std::string& traverse,
                             const std::string& camera, int frame);

// Applies the resolved chain of `options` to a copy of `gt` for one frame.
cv::Mat ApplyDepthNoise(const DepthNoiseOptions& options, const DepthNoiseFrame& frame,
                        const std::string& traverse, const std::string& camera, int frame_index,
                        const cv::Mat& gt);

// Reads DepthNoiseOptions from YAML: keys preset, seed, baseline_m and models (a list of
// {type, severity} maps). Errors name file:line and key.
void ReadDepthNoiseOptions(YamlMap* map, DepthNoiseOptions* options);
// Writes `options` as the map ReadDepthNoiseOptions reads.
void EmitDepthNoiseOptions(YAML::Emitter& e, const DepthNoiseOptions& options);

}  // namespace janus

#include "matcher/depth/depth_noise.h"

#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "core/error.h"
#include "core/options.h"
#include "core/rng.h"

namespace janus {
namespace {

// A pixel is on a depth discontinuity when the largest and smallest valid depth of its
// 3x3 neighbourhood differ by more than this factor.
constexpr double kEdgeDepthRatio = 1.1;

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

void MultiplicativeGaussian(double sigma, Rng* rng, cv::Mat* depth) {
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c) {
      if (row[c] <= 0) continue;
      const double z = row[c] * (1.0 + sigma * rng->Normal());
      row[c] = z > 0 ? static_cast<float>(z) : 0.0f;  // A negative depth is no return.
    }
  }
}

void DisparityGaussian(double sigma_px, const DepthNoiseFrame& frame, Rng* rng, cv::Mat* depth) {
  const double fb = frame.focal_px * frame.baseline_m;
  JANUS_CHECK_MSG(fb > 0, "disparity_gaussian needs focal_px > 0 and baseline_m > 0");
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c) {
      if (row[c] <= 0) continue;
      const double d = fb / row[c] + sigma_px * rng->Normal();
      row[c] = d > 0 ? static_cast<float>(fb / d) : 0.0f;  // No positive disparity: no depth.
    }
  }
}

void InverseDepthGaussian(double sigma_inv_m, Rng* rng, cv::Mat* depth) {
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c) {
      if (row[c] <= 0) continue;
      const double inv = 1.0 / row[c] + sigma_inv_m * rng->Normal();
      row[c] = inv > 0 ? static_cast<float>(1.0 / inv) : 0.0f;
    }
  }
}

void RangeLimit(double max_m, cv::Mat* depth) {
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c)
      if (row[c] > max_m) row[c] = static_cast<float>(max_m);
  }
}

void GlobalScale(double sigma_log, Rng* rng, cv::Mat* depth) {
  const double factor = std::exp(sigma_log * rng->Normal());
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c)
      if (row[c] > 0) row[c] = static_cast<float>(row[c] * factor);
  }
}

void EdgeBleeding(int radius, cv::Mat* depth) {
  if (radius <= 0) return;
  const cv::Mat valid = *depth > 0;  // CV_8U 0/255
  // Neighbourhood max and min over valid pixels only.
  cv::Mat for_max, for_min;
  depth->copyTo(for_max);
  for_min = depth->clone();
  for_min.setTo(std::numeric_limits<float>::max(), ~valid);
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::Mat nmax, nmin;
  cv::dilate(for_max, nmax, k3, {-1, -1}, 1, cv::BORDER_REPLICATE);
  cv::erode(for_min, nmin, k3, {-1, -1}, 1, cv::BORDER_REPLICATE);
  cv::Mat edge(depth->size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < depth->rows; ++r)
    for (int c = 0; c < depth->cols; ++c) {
      const float hi = nmax.at<float>(r, c), lo = nmin.at<float>(r, c);
      if (valid.at<uchar>(r, c) && lo > 0 && hi > kEdgeDepthRatio * lo) edge.at<uchar>(r, c) = 255;
    }
  const int w = 2 * radius + 1;
  const cv::Mat kw = cv::getStructuringElement(cv::MORPH_RECT, {w, w});
  cv::Mat affected;
  cv::dilate(edge, affected, kw);
  // Mean of valid depths in the window (zeros do not pull the mean towards 0).
  cv::Mat valid_f, sum, count;
  valid.convertTo(valid_f, CV_32F, 1.0 / 255.0);
  cv::boxFilter(*depth, sum, CV_32F, {w, w}, {-1, -1}, false, cv::BORDER_REPLICATE);
  cv::boxFilter(valid_f, count, CV_32F, {w, w}, {-1, -1}, false, cv::BORDER_REPLICATE);
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c) {
      if (!affected.at<uchar>(r, c) || row[c] <= 0) continue;
      const float n = count.at<float>(r, c);
      if (n > 0.5f) row[c] = sum.at<float>(r, c) / n;
    }
  }
}

void Holes(double p, Rng* rng, cv::Mat* depth) {
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c)
      if (row[c] > 0 && rng->Bernoulli(p)) row[c] = 0.0f;
  }
}

void Quantisation(double step_m, cv::Mat* depth) {
  if (step_m <= 0) return;
  for (int r = 0; r < depth->rows; ++r) {
    float* row = depth->ptr<float>(r);
    for (int c = 0; c < depth->cols; ++c) {
      if (row[c] <= 0) continue;
      const double q = step_m * std::round(row[c] / step_m);
      row[c] = static_cast<float>(q > 0 ? q : step_m);
    }
  }
}

}  // namespace

const std::vector<std::string>& DepthNoiseModelTypes() {
  static const std::vector<std::string> kTypes = {
      "multiplicative_gaussian", "disparity_gaussian", "inverse_depth_gaussian",
      "scale",                   "edge_bleeding",      "holes",
      "quantisation",            "range_limit"};
  return kTypes;
}

const std::vector<std::string>& DepthNoisePresets() {
  static const std::vector<std::string> kPresets = {"monocular-like"};
  return kPresets;
}

void DepthNoiseModelOptions::Check() const {
  bool known = false;
  for (const auto& t : DepthNoiseModelTypes()) known |= (t == type);
  if (!known) {
    const std::string hint = DidYouMean(type, DepthNoiseModelTypes());
    JANUS_INPUT_ERROR("DepthNoiseModelOptions::type = '"
                      << type << "': unknown noise model"
                      << (hint.empty() ? "" : " (did you mean '" + hint + "'?)")
                      << "; valid: " << JoinNames(DepthNoiseModelTypes()));
  }
  JANUS_CHECK_OPTION(DepthNoiseModelOptions, severity, std::isfinite(severity));
  JANUS_CHECK_OPTION(DepthNoiseModelOptions, severity, severity >= 0);
  if (type == "holes") JANUS_CHECK_OPTION(DepthNoiseModelOptions, severity, severity <= 1);
  if (type == "edge_bleeding")
    JANUS_CHECK_OPTION(DepthNoiseModelOptions, severity, severity == std::floor(severity));
  if (type == "range_limit") JANUS_CHECK_OPTION(DepthNoiseModelOptions, severity, severity > 0);
}

std::vector<DepthNoiseModelOptions> DepthNoisePreset(const std::string& name) {
  if (name == "monocular-like") {
    // A single-view network trained on KITTI (docs/depth_and_baselines.md gives the
    // reasoning): smooth depth edges, a bounded output range (80 m), a per-frame scale
    // error of ~10 %, a dense error of 8 % relative and an error growing with depth^2 as
    // the network regresses inverse depth (4 % at 20 m, 8 % at 40 m). No holes and no
    // quantisation: such networks predict dense, continuous depth.
    return {{"edge_bleeding", 2},
            {"range_limit", 80},
            {"scale", 0.10},
            {"multiplicative_gaussian", 0.08},
            {"inverse_depth_gaussian", 0.002}};
  }
  const std::string hint = DidYouMean(name, DepthNoisePresets());
  JANUS_INPUT_ERROR("DepthNoiseOptions::preset = '"
                    << name << "': unknown preset"
                    << (hint.empty() ? "" : " (did you mean '" + hint + "'?)")
                    << "; valid: " << JoinNames(DepthNoisePresets()));
}

void DepthNoiseOptions::Check() const {
  if (!preset.empty()) DepthNoisePreset(preset);
  for (const auto& m : models) m.Check();
  JANUS_CHECK_OPTION(DepthNoiseOptions, baseline_m, baseline_m > 0);
}

std::vector<DepthNoiseModelOptions> DepthNoiseOptions::ResolvedModels() const {
  std::vector<DepthNoiseModelOptions> all;
  if (!preset.empty()) all = DepthNoisePreset(preset);
  all.insert(all.end(), models.begin(), models.end());
  return all;
}

void ApplyDepthNoiseModel(const DepthNoiseModelOptions& model, const DepthNoiseFrame& frame,
                          uint64_t seed, cv::Mat* depth) {
  JANUS_CHECK(depth->type() == CV_32FC1);
  Rng rng(seed);
  const double s = model.severity;
  if (model.type == "multiplicative_gaussian") MultiplicativeGaussian(s, &rng, depth);
  else if (model.type == "disparity_gaussian") DisparityGaussian(s, frame, &rng, depth);
  else if (model.type == "inverse_depth_gaussian") InverseDepthGaussian(s, &rng, depth);
  else if (model.type == "range_limit") RangeLimit(s, depth);
  else if (model.type == "scale") GlobalScale(s, &rng, depth);
  else if (model.type == "edge_bleeding") EdgeBleeding(static_cast<int>(s), depth);
  else if (model.type == "holes") Holes(s, &rng, depth);
  else if (model.type == "quantisation") Quantisation(s, depth);
  else model.Check();  // Throws for an unknown type.
}

uint64_t DepthNoiseFrameSeed(uint64_t seed, const std::string& traverse,
                             const std::string& camera, int frame) {
  return DeriveSeed(seed, "depth_noise/" + traverse + "/" + camera + "/" + std::to_string(frame));
}

cv::Mat ApplyDepthNoise(const DepthNoiseOptions& options, const DepthNoiseFrame& frame,
                        const std::string& traverse, const std::string& camera, int frame_index,
                        const cv::Mat& gt) {
  cv::Mat depth = gt.clone();
  const uint64_t frame_seed = DepthNoiseFrameSeed(options.seed, traverse, camera, frame_index);
  const auto models = options.ResolvedModels();
  for (size_t i = 0; i < models.size(); ++i)
    ApplyDepthNoiseModel(models[i], frame,
                         DeriveSeed(frame_seed, std::to_string(i) + "/" + models[i].type), &depth);
  return depth;
}

void ReadDepthNoiseOptions(YamlMap* map, DepthNoiseOptions* options) {
  map->Get("preset", &options->preset);
  map->Get("seed", &options->seed);
  map->Get("baseline_m", &options->baseline_m);
  if (map->Has("models")) {
    const YAML::Node list = map->Raw("models");
    if (!list.IsSequence()) map->Fail("models", "expected a list of {type, severity} maps");
    options->models.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      YamlMap item(list[i], map->file(), map->Path("models") + "[" + std::to_string(i) + "]");
      DepthNoiseModelOptions m;
      item.Require("type", &m.type);
      item.Require("severity", &m.severity);
      item.Finish();
      try {
        m.Check();
      } catch (const OptionViolation& v) {
        throw InputError(item.Where(v.field()) + ": key '" + item.Path(v.field()) + "': " + v.what());
      } catch (const InputError& e) {
        throw InputError(item.Where("type") + ": key '" + item.Path("type") + "': " + e.what());
      }
      options->models.push_back(m);
    }
  }
  try {
    options->Check();
  } catch (const OptionViolation& v) {
    throw InputError(map->Where(v.field()) + ": key '" + map->Path(v.field()) + "': " + v.what());
  } catch (const InputError& e) {
    if (!options->preset.empty() && std::string(e.what()).find("preset") != std::string::npos)
      throw InputError(map->Where("preset") + ": key '" + map->Path("preset") + "': " + e.what());
    throw;
  }
}

void EmitDepthNoiseOptions(YAML::Emitter& e, const DepthNoiseOptions& o) {
  e << YAML::BeginMap;
  if (!o.preset.empty()) e << YAML::Key << "preset" << YAML::Value << o.preset;
  e << YAML::Key << "models" << YAML::Value << YAML::BeginSeq;
  for (const DepthNoiseModelOptions& m : o.models)
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "type" << YAML::Value << m.type << YAML::Key << "severity"
      << YAML::Value << m.severity << YAML::EndMap;
  e << YAML::EndSeq;
  e << YAML::Key << "seed" << YAML::Value << o.seed;
  e << YAML::Key << "baseline_m" << YAML::Value << o.baseline_m;
  e << YAML::EndMap;
}

}  // namespace janus

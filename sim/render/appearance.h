// Appearance: the render-side view of a condition's named parameters.
//
// A condition (sim/condition.h, traverse.yaml condition_params) is a map of named
// continuous parameters. Renderers read it through Appearance::FromParams so that a
// dataset on disk can be re-rendered from traverse.yaml alone. Missing names take the
// overcast-summer defaults of Condition; values outside their range are an InputError.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sim/condition.h"

namespace janus::sim {

using ConditionParams = std::map<std::string, double>;

// The render-side form of a Condition: the Condition itself (its fields, defaults and
// ranges; nothing is copied), with its colours as vectors and the quantities that the
// renderers derive from it.
struct Appearance : Condition {
  Appearance() = default;  // Condition's defaults (overcast summer's fields).
  explicit Appearance(const Condition& condition) : Condition(condition) {}

  // The colour parameters (<name>_r, _g, _b), linear RGB.
  Eigen::Vector3d sun_rgb() const { return {sun_color_r, sun_color_g, sun_color_b}; }
  Eigen::Vector3d sky_rgb() const { return {sky_color_r, sky_color_g, sky_color_b}; }  // Zenith.
  Eigen::Vector3d horizon_rgb() const { return {horizon_color_r, horizon_color_g, horizon_color_b}; }
  Eigen::Vector3d fog_rgb() const { return {fog_color_r, fog_color_g, fog_color_b}; }  // Airlight.
  Eigen::Vector3d foliage_rgb() const { return {foliage_color_r, foliage_color_g, foliage_color_b}; }
  Eigen::Vector3d grass_rgb() const { return {grass_color_r, grass_color_g, grass_color_b}; }

  // Reads every parameter of sim/condition.h ConditionParameters() from `params` (missing
  // names keep Condition's defaults, unknown names are ignored; a value outside the
  // parameter's range is an InputError "<source>: condition parameter 'k' = v is outside
  // [min, max]").
  static Appearance FromParams(const ConditionParams& params, const std::string& source = "condition");

  // Direction towards the sun, world frame (x east, y north, z up), unit length.
  Eigen::Vector3d SunDirection() const;
  // Sky colours at the horizon and at the zenith as seen by the camera (display, [0, 1]).
  Eigen::Vector3d HorizonColor() const;
  Eigen::Vector3d ZenithColor() const;
  // Overall brightness of ambient daylight/night light in [0, 1].
  double LightLevel() const;
};

// Post-processing applied to the rasterised image with its exact depth:
// fog (exponential attenuation with ray distance towards the airlight colour; sky pixels
// become airlight in proportion to the density), exposure, rain haze and seeded sensor
// noise. `rgb` is CV_8UC3 (BGR), `depth` CV_32FC1 planar z (0 = sky).
void PostProcess(const Appearance& appearance, const Eigen::Matrix3d& K, const cv::Mat& depth,
                 uint64_t noise_seed, cv::Mat* rgb);

}  // namespace janus::sim

// Appearance: the render-side view of a condition's named parameters.
//
// A condition (sim/condition.h, traverse.yaml condition_params) is a map of named
// continuous parameters. Renderers read it through Appearance::FromParams so that a
// dataset on disk can be re-rendered from traverse.yaml alone. Missing names take the
// overcast-summer default below; values outside their range are an InputError.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sim/condition.h"

namespace janus::sim {

using ConditionParams = std::map<std::string, double>;

// The render-side form of a Condition (colours as vectors); every field comes from
// Condition's parameters, whose ranges and defaults are Condition's.
struct Appearance {
  Appearance() : Appearance(Condition()) {}  // Condition's defaults (overcast summer's fields).
  // Every parameter of `condition`, field by field (tests/sim/appearance_test.cc checks that
  // each one reaches the Appearance).
  explicit Appearance(const Condition& condition);

  // Every field is set by the constructor from a Condition (the zeros only make a field
  // that the constructor forgot visible to tests/sim/appearance_test.cc).
  double sun_elevation_deg = 0;       // Degrees above the horizon (< 0: no direct sun).
  double sun_azimuth_deg = 0;         // Degrees clockwise from north (world +y), 90 = east.
  double sun_intensity = 0;           // Direct light strength, >= 0.
  Eigen::Vector3d sun_color = Eigen::Vector3d::Zero(); // sun_color_r/g/b.
  double sky_intensity = 0;           // Diffuse sky light / sky brightness, >= 0.
  Eigen::Vector3d sky_color = Eigen::Vector3d::Zero(); // sky_color_r/g/b: zenith.
  Eigen::Vector3d horizon_color = Eigen::Vector3d::Zero(); // horizon_color_r/g/b.
  double overcast = 0;                // [0, 1]: 1 = diffuse light only.
  double fog_density = 0;             // >= 0, 1/m: attenuation exp(-k d).
  Eigen::Vector3d fog_color = Eigen::Vector3d::Zero(); // fog_color_r/g/b: airlight.
  double rain = 0;                    // [0, 1]: falling rain (streaks, haze).
  double wetness = 0;                 // [0, 1]: darker, more specular surfaces.
  Eigen::Vector3d foliage_color = Eigen::Vector3d::Zero(); // foliage_color_r/g/b: leaves.
  double foliage_density = 0;         // [0, 1]: fraction of leaves on deciduous trees.
  double bare_trees = 0;              // [0, 1]: fraction of deciduous trees without leaves.
  Eigen::Vector3d grass_color = Eigen::Vector3d::Zero(); // grass_color_r/g/b.
  double snow_cover = 0;              // [0, 1]: snow on upward surfaces.
  double night = 0;                   // [0, 1]: 1 = full night.
  double street_lamps = 0;            // [0, 1]: street lamp intensity.
  double lit_windows_fraction = 0;    // [0, 1]: fraction of windows lit.
  double headlights = 0;              // [0, 1]: the vehicle's headlight cone.
  double exposure = 0;                // > 0: exposure multiplier.
  double sensor_noise_sigma = 0;      // >= 0: sensor noise, fraction of full scale.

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

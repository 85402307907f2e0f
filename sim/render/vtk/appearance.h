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

namespace janus::sim {

using ConditionParams = std::map<std::string, double>;

struct Appearance {
  double sun_elevation_deg = 45;      // "sun_elevation_deg": degrees above the horizon.
  double sun_azimuth_deg = 135;       // "sun_azimuth_deg": degrees, 0 = north, 90 = east.
  double sun_intensity = 1.0;         // "sun_intensity" >= 0: direct light strength.
  Eigen::Vector3d sun_color{1.0, 0.97, 0.9};   // "sun_color_r/g/b" in [0, 1].
  double sky_intensity = 1.0;         // "sky_intensity" >= 0: diffuse sky light strength.
  Eigen::Vector3d sky_color{0.55, 0.7, 0.95};  // "sky_color_r/g/b": zenith colour.
  double overcast = 1.0;              // "overcast" in [0, 1]: 1 = no direct sun, grey sky.
  double fog_density = 0;             // "fog_density" >= 0, 1/m: attenuation exp(-k d).
  Eigen::Vector3d fog_color{0.75, 0.77, 0.8};  // "fog_color_r/g/b": airlight colour.
  double rain = 0;                    // "rain" in [0, 1]: darker, glossier wet surfaces.
  double snow = 0;                    // "snow" in [0, 1]: cover on upward surfaces.
  double foliage_density = 1.0;       // "foliage_density" in [0, 1]: 0 = bare trees.
  double autumn = 0;                  // "autumn" in [0, 1]: foliage green -> orange/brown.
  double night = 0;                   // "night" in [0, 1]: 1 = full night (lamps, windows).
  double lit_windows = 0.35;          // "lit_windows" in [0, 1]: fraction lit at night.
  double headlights = 1.0;            // "headlights" in [0, 1]: vehicle headlight strength.
  double exposure_ev = 0;             // "exposure_ev": exposure compensation, stops.
  double noise_sigma = 0.01;          // "noise_sigma" >= 0: sensor noise, fraction of full scale.

  // Reads every known name from `params` (unknown names are ignored; `source` names
  // the file in messages).
  static Appearance FromParams(const ConditionParams& params, const std::string& source = "condition");

  // Direction towards the sun, world frame (x east, y north, z up), unit length.
  Eigen::Vector3d SunDirection() const;
  // Sky colours at the horizon and at the zenith as seen by the camera (sRGB-like, [0, 1]).
  Eigen::Vector3d HorizonColor() const;
  Eigen::Vector3d ZenithColor() const;
  // Foliage albedo after season.
  Eigen::Vector3d FoliageColor(const Eigen::Vector3d& summer) const;
};

// Post-processing applied to the rasterised image with its exact depth:
// fog (exponential attenuation with ray distance towards the airlight colour; sky pixels
// become airlight in proportion to the density), exposure, rain haze and seeded sensor
// noise. `rgb` is CV_8UC3 (BGR), `depth` CV_32FC1 planar z (0 = sky).
void PostProcess(const Appearance& appearance, const Eigen::Matrix3d& K, const cv::Mat& depth,
                 uint64_t noise_seed, cv::Mat* rgb);

}  // namespace janus::sim

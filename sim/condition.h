// Appearance conditions: a set of named continuous parameters a renderer applies
// (lighting, weather, season, night, camera). Presets reproduce the paper's Oxford
// conditions (overcast_summer, overcast_autumn, dawn_winter, night_autumn) and more;
// Interpolate() makes appearance change a continuous axis.
//
//   Condition c = ConditionPreset("night_autumn");
//   Condition half = Interpolate(ConditionPreset("overcast_autumn"), c, 0.5);
//   std::map<std::string, double> params = half.ToMap();   // -> TraverseInfo::condition_params
//   Condition back = Condition::FromMap(params, "traverse.yaml");
#pragma once

#include <map>
#include <string>
#include <vector>

namespace janus::sim {

// Colours are linear RGB in [0, 1]; intensities are relative (1 = a clear noon sun / sky).
// Angles in degrees: sun_azimuth_deg clockwise from north (world +y), 90 = east (+x).
struct Condition {
  std::string name = "overcast_summer";  // Preset name or "<from>_to_<to>_<alpha>".

  double sun_elevation_deg = 45;  // Sun above the horizon; < 0 = below (no direct sun).
  double sun_azimuth_deg = 180;   // Compass azimuth of the sun.
  double sun_intensity = 1.0;     // Direct sunlight strength, >= 0.
  double sun_color_r = 1.0, sun_color_g = 0.97, sun_color_b = 0.92;  // Sunlight colour.
  double sky_intensity = 1.0;  // Diffuse skylight / sky brightness, >= 0.
  double sky_color_r = 0.55, sky_color_g = 0.7, sky_color_b = 0.95;  // Sky (zenith) colour.
  double horizon_color_r = 0.8, horizon_color_g = 0.85,
         horizon_color_b = 0.92;  // Sky at the horizon.
  double overcast = 0;            // 0 clear .. 1 fully overcast (diffuse light only, no shadows).
  double fog_density = 0;  // Exponential attenuation with depth, 1/m (0.03: ~100 m visibility).
  double fog_color_r = 0.75, fog_color_g = 0.77, fog_color_b = 0.8;  // Airlight colour.
  double rain = 0;     // Falling rain 0..1 (streaks, haze).
  double wetness = 0;  // Wet surfaces 0..1: darker, more specular ground.
  double foliage_color_r = 0.2, foliage_color_g = 0.42, foliage_color_b = 0.12;  // Leaves.
  double foliage_density = 1;  // Fraction of leaves on deciduous trees 0..1.
  double bare_trees = 0;       // Fraction of deciduous trees without leaves 0..1.
  double grass_color_r = 0.25, grass_color_g = 0.45, grass_color_b = 0.15;  // Grass albedo.
  double snow_cover = 0;              // Snow on ground, roofs, sidewalks and canopies 0..1.
  double night = 0;                   // 0 day .. 1 night (sky dark, artificial lights on).
  double street_lamps = 0;            // Street lamp intensity 0..1.
  double lit_windows_fraction = 0;    // Fraction of windows lit 0..1.
  double headlights = 0;              // The vehicle's headlight cone 0..1.
  double exposure = 1;                // Camera exposure multiplier, > 0.
  double sensor_noise_sigma = 0.005;  // Additive Gaussian sensor noise, fraction of full scale.

  // Every numeric parameter by name (sorted), for traverse.yaml.
  std::map<std::string, double> ToMap() const;
  // Inverse of ToMap(). Unknown or missing names -> InputError naming `source` and the key.
  static Condition FromMap(const std::map<std::string, double>& params, const std::string& source,
                           const std::string& name = "custom");
  // Range constraints (OptionViolation naming the field).
  void Check() const;
};

// One appearance parameter: its name in traverse.yaml's condition_params, its field and
// its valid range [min, max]. The one definition of the appearance model: Condition::Check,
// ToMap / FromMap, Interpolate and the renderers (sim/render/appearance.h
// Appearance::FromParams and its Condition constructor) all go through this table.
struct ConditionParameter {
  const char* name;
  double Condition::*member;
  double min, max;
};
// Every parameter, sorted by name (ToMap() order).
const std::vector<ConditionParameter>& ConditionParameters();

// Names of every numeric parameter, in ToMap() order.
const std::vector<std::string>& ConditionParameterNames();
// Names of the presets.
const std::vector<std::string>& ConditionPresetNames();
// A preset by name; InputError "unknown condition preset 'x' (did you mean 'y'?); known
// presets: ..." otherwise.
Condition ConditionPreset(const std::string& name);
// Linear interpolation of every parameter: alpha = 0 gives a, 1 gives b. alpha outside
// [0, 1] -> InputError. The name is "<a>_to_<b>_<alpha with 2 decimals>".
Condition Interpolate(const Condition& a, const Condition& b, double alpha);

// How a traverse names its condition: a preset, or the interpolation of two presets.
struct ConditionSpec {
  std::string preset = "overcast_summer";   // Used when `from` is empty.
  std::string from;                         // Interpolation start preset ("" = use preset).
  std::string to;                           // Interpolation end preset.
  double alpha = 0;                         // Degree in [0, 1].
  std::map<std::string, double> overrides;  // Parameter overrides applied last.

  // Resolves to a Condition (InputError on an unknown preset or alpha outside [0, 1]).
  Condition Resolve() const;
};

}  // namespace janus::sim

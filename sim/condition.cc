#include "sim/condition.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/error.h"
#include "core/format.h"
#include "core/options.h"

namespace janus::sim {

// Sorted by name (ToMap order = std::map order). The ranges are the renderers' too
// (sim/render/appearance.cc reads through this table), so a condition the world accepts
// is one every renderer draws.
const std::vector<ConditionParameter>& ConditionParameters() {
  static const std::vector<ConditionParameter> parameters = {
    {"bare_trees", &Condition::bare_trees, 0, 1},
    {"exposure", &Condition::exposure, 1e-6, 1e6},
    {"fog_color_b", &Condition::fog_color_b, 0, 1},
    {"fog_color_g", &Condition::fog_color_g, 0, 1},
    {"fog_color_r", &Condition::fog_color_r, 0, 1},
    {"fog_density", &Condition::fog_density, 0, 10},
    {"foliage_color_b", &Condition::foliage_color_b, 0, 1},
    {"foliage_color_g", &Condition::foliage_color_g, 0, 1},
    {"foliage_color_r", &Condition::foliage_color_r, 0, 1},
    {"foliage_density", &Condition::foliage_density, 0, 1},
    {"grass_color_b", &Condition::grass_color_b, 0, 1},
    {"grass_color_g", &Condition::grass_color_g, 0, 1},
    {"grass_color_r", &Condition::grass_color_r, 0, 1},
    {"headlights", &Condition::headlights, 0, 1},
    {"horizon_color_b", &Condition::horizon_color_b, 0, 1},
    {"horizon_color_g", &Condition::horizon_color_g, 0, 1},
    {"horizon_color_r", &Condition::horizon_color_r, 0, 1},
    {"lit_windows_fraction", &Condition::lit_windows_fraction, 0, 1},
    {"night", &Condition::night, 0, 1},
    {"overcast", &Condition::overcast, 0, 1},
    {"rain", &Condition::rain, 0, 1},
    {"sensor_noise_sigma", &Condition::sensor_noise_sigma, 0, 1},
    {"sky_color_b", &Condition::sky_color_b, 0, 1},
    {"sky_color_g", &Condition::sky_color_g, 0, 1},
    {"sky_color_r", &Condition::sky_color_r, 0, 1},
    {"sky_intensity", &Condition::sky_intensity, 0, 100},
    {"snow_cover", &Condition::snow_cover, 0, 1},
    {"street_lamps", &Condition::street_lamps, 0, 1},
    {"sun_azimuth_deg", &Condition::sun_azimuth_deg, -360, 720},
    {"sun_color_b", &Condition::sun_color_b, 0, 1},
    {"sun_color_g", &Condition::sun_color_g, 0, 1},
    {"sun_color_r", &Condition::sun_color_r, 0, 1},
    {"sun_elevation_deg", &Condition::sun_elevation_deg, -90, 90},
    {"sun_intensity", &Condition::sun_intensity, 0, 100},
    {"wetness", &Condition::wetness, 0, 1},
  };
  return parameters;
}

namespace {

const std::vector<ConditionParameter>& Fields() { return ConditionParameters(); }

void SetRgb(double* r, double* g, double* b, double vr, double vg, double vb) {
  *r = vr;
  *g = vg;
  *b = vb;
}

// Shared pieces of the presets.
Condition Overcast(double sky) {
  Condition c;
  c.overcast = 0.9;
  c.sun_intensity = 0.15;
  c.sky_intensity = sky;
  SetRgb(&c.sky_color_r, &c.sky_color_g, &c.sky_color_b, 0.74, 0.76, 0.80);
  SetRgb(&c.horizon_color_r, &c.horizon_color_g, &c.horizon_color_b, 0.82, 0.83, 0.85);
  return c;
}
// The sun's position: its elevation above the horizon and its azimuth, degrees.
void SunAt(Condition* c, double elevation_deg, double azimuth_deg) {
  c->sun_elevation_deg = elevation_deg;
  c->sun_azimuth_deg = azimuth_deg;
}
// A sun low over the horizon (dawn, sunset): its elevation, azimuth, intensity and colour,
// the sky's intensity and colour, the horizon's colour (RGB in [0, 1]).
Condition LowSun(double elevation_deg, double azimuth_deg, double sun_intensity, const std::array<double, 3>& sun,
                 double sky_intensity, const std::array<double, 3>& sky, const std::array<double, 3>& horizon) {
  Condition c;
  SunAt(&c, elevation_deg, azimuth_deg);
  c.sun_intensity = sun_intensity;
  SetRgb(&c.sun_color_r, &c.sun_color_g, &c.sun_color_b, sun[0], sun[1], sun[2]);
  c.sky_intensity = sky_intensity;
  SetRgb(&c.sky_color_r, &c.sky_color_g, &c.sky_color_b, sky[0], sky[1], sky[2]);
  SetRgb(&c.horizon_color_r, &c.horizon_color_g, &c.horizon_color_b, horizon[0], horizon[1], horizon[2]);
  return c;
}
void Autumn(Condition* c) {
  SetRgb(&c->foliage_color_r, &c->foliage_color_g, &c->foliage_color_b, 0.62, 0.36, 0.10);
  SetRgb(&c->grass_color_r, &c->grass_color_g, &c->grass_color_b, 0.32, 0.38, 0.16);
  c->foliage_density = 0.7;
  c->bare_trees = 0.15;
}
void Winter(Condition* c) {
  SetRgb(&c->foliage_color_r, &c->foliage_color_g, &c->foliage_color_b, 0.36, 0.30, 0.20);
  SetRgb(&c->grass_color_r, &c->grass_color_g, &c->grass_color_b, 0.45, 0.45, 0.35);
  c->foliage_density = 0.05;
  c->bare_trees = 1.0;
}
// Fog of `density` (1/m) and `colour` (RGB in [0, 1]).
void Fog(Condition* c, double density, const std::array<double, 3>& colour) {
  c->fog_density = density;
  SetRgb(&c->fog_color_r, &c->fog_color_g, &c->fog_color_b, colour[0], colour[1], colour[2]);
}
// Artificial light and how the camera meets little light: street lamps, the share of lit
// windows and the headlights (0..1 each), the exposure and the sensor noise.
void LowLight(Condition* c, double street_lamps, double lit_windows_fraction, double headlights, double exposure,
              double sensor_noise_sigma) {
  c->street_lamps = street_lamps;
  c->lit_windows_fraction = lit_windows_fraction;
  c->headlights = headlights;
  c->exposure = exposure;
  c->sensor_noise_sigma = sensor_noise_sigma;
}
void Night(Condition* c) {
  c->night = 1;
  c->sun_elevation_deg = -25;
  c->sun_intensity = 0;
  c->sky_intensity = 0.03;
  c->overcast = 0.5;
  SetRgb(&c->sky_color_r, &c->sky_color_g, &c->sky_color_b, 0.03, 0.04, 0.09);
  SetRgb(&c->horizon_color_r, &c->horizon_color_g, &c->horizon_color_b, 0.10, 0.09, 0.10);
  LowLight(c, 1, 0.45, 1, 1.2, 0.025);
}
void Rain(Condition* c) {
  c->overcast = 1;
  c->rain = 0.8;
  c->wetness = 1;
  Fog(c, 0.006, {0.55, 0.57, 0.60});
}

const std::map<std::string, std::function<Condition()>>& Presets() {
  static const std::map<std::string, std::function<Condition()>> presets = {
      {"overcast_summer",
       [] {
         Condition c = Overcast(1.0);
         c.sun_elevation_deg = 50;
         return c;
       }},
      {"overcast_autumn",
       [] {
         Condition c = Overcast(0.85);
         SunAt(&c, 28, 200);
         c.wetness = 0.3;
         Autumn(&c);
         return c;
       }},
      {"dawn_winter",
       [] {
         Condition c = LowSun(4, 125, 0.55, {1.0, 0.62, 0.38}, 0.45, {0.45, 0.52, 0.72}, {0.95, 0.72, 0.55});
         c.overcast = 0.2;
         Fog(&c, 0.004, {0.85, 0.75, 0.7});
         Winter(&c);
         c.snow_cover = 0.25;
         LowLight(&c, 0.6, 0.3, 0.6, 1.4, 0.01);
         return c;
       }},
      {"night_autumn",
       [] {
         Condition c = Overcast(0.85);
         Autumn(&c);
         Night(&c);
         return c;
       }},
      {"sunny_noon",
       [] {
         Condition c;
         SunAt(&c, 62, 180);
         c.sun_intensity = 1.0;
         c.sky_intensity = 0.9;
         return c;
       }},
      {"sunset",
       [] {
         Condition c = LowSun(3, 265, 0.7, {1.0, 0.5, 0.22}, 0.55, {0.40, 0.42, 0.65}, {1.0, 0.58, 0.35});
         c.street_lamps = 0.4;
         c.lit_windows_fraction = 0.15;
         c.exposure = 1.3;
         return c;
       }},
      {"fog",
       [] {
         Condition c = Overcast(0.9);
         c.overcast = 1;
         c.wetness = 0.3;
         Fog(&c, 0.05, {0.76, 0.77, 0.79});
         return c;
       }},
      {"rain",
       [] {
         Condition c = Overcast(0.6);
         Rain(&c);
         c.exposure = 1.2;
         c.sensor_noise_sigma = 0.01;
         return c;
       }},
      {"snow",
       [] {
         Condition c = Overcast(1.0);
         Winter(&c);
         c.snow_cover = 0.9;
         Fog(&c, 0.008, {0.85, 0.86, 0.9});
         SetRgb(&c.sky_color_r, &c.sky_color_g, &c.sky_color_b, 0.84, 0.85, 0.88);
         c.exposure = 0.9;
         return c;
       }},
      {"night_rain",
       [] {
         Condition c = Overcast(0.6);
         Rain(&c);
         Night(&c);
         c.overcast = 1;
         c.sensor_noise_sigma = 0.03;
         return c;
       }},
  };
  return presets;
}

std::string AlphaString(double alpha) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", alpha);
  return buf;
}

}  // namespace

std::map<std::string, double> Condition::ToMap() const {
  std::map<std::string, double> m;
  for (const auto& f : Fields()) m[f.name] = this->*f.member;
  return m;
}

Condition Condition::FromMap(const std::map<std::string, double>& params, const std::string& source,
                             const std::string& name) {
  Condition c;
  c.name = name;
  std::vector<std::string> names = ConditionParameterNames();
  for (const auto& [k, v] : params) {
    bool found = false;
    for (const auto& f : Fields()) {
      if (k == f.name) {
        c.*f.member = v;
        found = true;
      }
    }
    if (!found) {
      std::string msg = source + ": unknown condition parameter '" + k + "'";
      const std::string guess = DidYouMean(k, names);
      if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
      throw InputError(msg);
    }
  }
  for (const auto& f : Fields())
    if (!params.count(f.name))
      throw InputError(source + ": condition parameter '" + std::string(f.name) + "' is missing");
  return c;
}

void Condition::Check() const {
  for (const auto& f : Fields()) {
    const double v = this->*f.member;  // NaN fails every comparison.
    if (!(v >= f.min && v <= f.max)) {
      const std::string n = f.name;
      const std::string constraint =
          f.min == 0 && f.max == 1
              ? "0 <= " + n + " <= 1"
              : n + " >= " + ShortestDouble(f.min) + " && " + n + " <= " + ShortestDouble(f.max);
      throw OptionViolation("Condition", n, internal::OptionValueString(v), constraint);
    }
  }
}

const std::vector<std::string>& ConditionParameterNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& f : Fields()) n.push_back(f.name);
    return n;
  }();
  return names;
}

const std::vector<std::string>& ConditionPresetNames() {
  static const std::vector<std::string> names = {"overcast_summer",
                                                 "overcast_autumn",
                                                 "dawn_winter",
                                                 "night_autumn",
                                                 "sunny_noon",
                                                 "sunset",
                                                 "fog",
                                                 "rain",
                                                 "snow",
                                                 "night_rain"};
  return names;
}

Condition ConditionPreset(const std::string& name) {
  const auto& presets = Presets();
  auto it = presets.find(name);
  if (it == presets.end()) {
    std::string msg = "unknown condition preset '" + name + "'";
    const std::string guess = DidYouMean(name, ConditionPresetNames());
    if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
    msg += "; known presets:";
    for (const auto& n : ConditionPresetNames()) msg += " " + n;
    throw InputError(msg);
  }
  Condition c = it->second();
  c.name = name;
  return c;
}

Condition Interpolate(const Condition& a, const Condition& b, double alpha) {
  if (!(alpha >= 0 && alpha <= 1))
    throw InputError("condition alpha = " + internal::OptionValueString(alpha) +
                     ". Violated constraint: 0 <= alpha <= 1");
  Condition c;
  for (const auto& f : Fields()) c.*f.member = (1 - alpha) * (a.*f.member) + alpha * (b.*f.member);
  c.name = a.name + "_to_" + b.name + "_" + AlphaString(alpha);
  return c;
}

Condition ConditionSpec::Resolve() const {
  Condition c;
  if (from.empty()) {
    c = ConditionPreset(preset);
  } else {
    const Condition a = ConditionPreset(from);
    const Condition b = ConditionPreset(to);
    c = Interpolate(a, b, alpha);
  }
  if (!overrides.empty()) {
    std::map<std::string, double> m = c.ToMap();
    for (const auto& [k, v] : overrides) {
      if (!m.count(k)) {
        std::string msg = "unknown condition parameter '" + k + "'";
        const std::string guess = DidYouMean(k, ConditionParameterNames());
        if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
        throw InputError(msg);
      }
      m[k] = v;
    }
    const std::string name = c.name + "_custom";
    c = Condition::FromMap(m, "condition", name);
  }
  c.Check();
  return c;
}

}  // namespace janus::sim

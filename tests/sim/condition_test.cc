#include "sim/condition.h"

#include <gmock/gmock.h>
#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/test_util.h"

namespace janus::sim {
namespace {

using ::testing::HasSubstr;

TEST(Condition, EveryPresetExistsIsValidAndDistinct) {
  const auto& names = ConditionPresetNames();
  for (const char* required : {"overcast_summer", "overcast_autumn", "dawn_winter", "night_autumn",
                               "sunny_noon", "sunset", "fog", "rain", "snow", "night_rain"})
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  for (size_t i = 0; i < names.size(); ++i) {
    const Condition c = ConditionPreset(names[i]);
    EXPECT_EQ(c.name, names[i]);
    EXPECT_NO_THROW(c.Check()) << names[i];
    for (size_t j = 0; j < i; ++j)
      EXPECT_NE(c.ToMap(), ConditionPreset(names[j]).ToMap()) << names[i] << " " << names[j];
  }
}

TEST(Condition, PresetsMeanWhatTheySay) {
  const Condition night = ConditionPreset("night_autumn");
  EXPECT_EQ(night.night, 1);
  EXPECT_EQ(night.sun_intensity, 0);
  EXPECT_GT(night.street_lamps, 0.5);
  const Condition summer = ConditionPreset("overcast_summer");
  EXPECT_EQ(summer.night, 0);
  EXPECT_GT(summer.overcast, 0.5);
  // Autumn leaves are redder than summer ones.
  EXPECT_GT(ConditionPreset("overcast_autumn").foliage_color_r, summer.foliage_color_r);
  EXPECT_GT(ConditionPreset("fog").fog_density, 0.01);
  EXPECT_GT(ConditionPreset("rain").wetness, 0.5);
  EXPECT_GT(ConditionPreset("snow").snow_cover, 0.5);
  const Condition winter = ConditionPreset("dawn_winter");
  EXPECT_EQ(winter.bare_trees, 1);
  EXPECT_LT(winter.sun_elevation_deg, 10);
  const Condition noon = ConditionPreset("sunny_noon");
  EXPECT_GT(noon.sun_intensity, 0.9);
  EXPECT_LT(noon.overcast, 0.1);
}

// ConditionParameters() is the appearance model: a field of Condition without its row would be
// neither range-checked, written to traverse.yaml, interpolated nor rendered. Condition holds
// its name and doubles only, so its size counts the doubles; each row names a field of its
// own (setting one row's field changes that row only), so together the rows name them all.
TEST(Condition, EveryFieldHasItsRowInTheParameterTable) {
  const auto& rows = ConditionParameters();
  EXPECT_EQ(sizeof(Condition), sizeof(std::string) + rows.size() * sizeof(double))
      << "a double field of Condition has no row in ConditionParameters() (sim/condition.cc)";
  for (size_t i = 0; i < rows.size(); ++i) {
    Condition c;
    for (const auto& r : rows) c.*r.member = 0;
    c.*rows[i].member = 1;
    for (size_t j = 0; j < rows.size(); ++j)
      EXPECT_EQ(c.*rows[j].member, i == j ? 1 : 0) << rows[i].name << " " << rows[j].name;
  }
}

TEST(Condition, MapRoundTrip) {
  const Condition c = ConditionPreset("sunset");
  const auto m = c.ToMap();
  EXPECT_EQ(m.size(), ConditionParameterNames().size());
  EXPECT_EQ(Condition::FromMap(m, "t.yaml", "sunset").ToMap(), m);
  auto bad = m;
  bad["fog_densty"] = 1;
  EXPECT_EQ(
      [&] {
        try {
          Condition::FromMap(bad, "t.yaml");
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      "t.yaml: unknown condition parameter 'fog_densty' (did you mean 'fog_density'?)");
  auto missing = m;
  missing.erase("night");
  EXPECT_THROW(Condition::FromMap(missing, "t.yaml"), InputError);
}

TEST(Condition, InterpolationEndpointsEqualThePresets) {
  const Condition a = ConditionPreset("overcast_autumn"), b = ConditionPreset("night_autumn");
  EXPECT_EQ(Interpolate(a, b, 0).ToMap(), a.ToMap());
  EXPECT_EQ(Interpolate(a, b, 1).ToMap(), b.ToMap());
  EXPECT_EQ(Interpolate(a, b, 0.25).name, "overcast_autumn_to_night_autumn_0.25");
}

TEST(Condition, InterpolationIsMonotonicInAlpha) {
  const Condition a = ConditionPreset("overcast_autumn"), b = ConditionPreset("dawn_winter");
  const auto ma = a.ToMap(), mb = b.ToMap();
  std::map<std::string, double> prev = ma;
  int changing = 0;
  for (int k = 1; k <= 20; ++k) {
    const auto m = Interpolate(a, b, k / 20.0).ToMap();
    for (const auto& [name, v] : m) {
      const double lo = std::min(ma.at(name), mb.at(name)), hi = std::max(ma.at(name), mb.at(name));
      EXPECT_GE(v, lo - 1e-12) << name;
      EXPECT_LE(v, hi + 1e-12) << name;
      // Every parameter moves from a toward b, never back.
      if (mb.at(name) > ma.at(name)) EXPECT_GE(v, prev.at(name) - 1e-12) << name;
      if (mb.at(name) < ma.at(name)) EXPECT_LE(v, prev.at(name) + 1e-12) << name;
    }
    prev = m;
  }
  for (const auto& [name, v] : ma) changing += v != mb.at(name);
  EXPECT_GT(changing, 15);
  // Halfway is halfway.
  EXPECT_NEAR(Interpolate(a, b, 0.5).sun_elevation_deg,
              0.5 * (a.sun_elevation_deg + b.sun_elevation_deg), 1e-12);
}

std::string ErrorOf(const std::function<void()>& f) { return testing_util::InputErrorOf(f, "no error"); }

TEST(Condition, BadInputErrors) {
  EXPECT_EQ(
      ErrorOf([] { ConditionPreset("sunny"); }),
      "unknown condition preset 'sunny' (did you mean 'sunset'?); known presets: overcast_summer "
      "overcast_autumn dawn_winter night_autumn sunny_noon sunset fog rain snow night_rain");
  EXPECT_EQ(ErrorOf([] { Interpolate(ConditionPreset("fog"), ConditionPreset("rain"), 1.5); }),
            "condition alpha = 1.5. Violated constraint: 0 <= alpha <= 1");
  EXPECT_EQ(ErrorOf([] { Interpolate(ConditionPreset("fog"), ConditionPreset("rain"), -0.1); }),
            "condition alpha = -0.1. Violated constraint: 0 <= alpha <= 1");
  ConditionSpec spec;
  spec.from = "fog";
  spec.to = "rain";
  spec.alpha = 0.5;
  spec.overrides["fog_density"] = -1;
  EXPECT_EQ(ErrorOf([&] { spec.Resolve(); }),
            "Condition::fog_density = -1. Violated constraint: fog_density >= 0 && fog_density <= 10");
  // The renderers' ranges: a NaN sun azimuth or an intensity above 100 is refused here, when
  // the world is read, not at render time.
  spec.overrides = {{"sun_azimuth_deg", std::nan("")}};
  EXPECT_EQ(ErrorOf([&] { spec.Resolve(); }),
            "Condition::sun_azimuth_deg = nan. Violated constraint: sun_azimuth_deg >= -360 && sun_azimuth_deg <= 720");
  spec.overrides = {{"sun_intensity", 101}};
  EXPECT_EQ(ErrorOf([&] { spec.Resolve(); }),
            "Condition::sun_intensity = 101. Violated constraint: sun_intensity >= 0 && sun_intensity <= 100");
  spec.overrides = {{"wetness", 2}};
  EXPECT_EQ(ErrorOf([&] { spec.Resolve(); }),
            "Condition::wetness = 2. Violated constraint: 0 <= wetness <= 1");
  spec.overrides = {{"wetness", 0.25}};
  EXPECT_EQ(spec.Resolve().wetness, 0.25);
  EXPECT_EQ(spec.Resolve().name, "fog_to_rain_0.50_custom");
}

}  // namespace
}  // namespace janus::sim

// One appearance model: sim/condition.h's ConditionParameters() is the one
// table of names, fields and ranges. Every parameter must reach what the renderers draw
// from: the Appearance (VTK and the shared post-process read nothing else), the Blender
// job's "appearance" object and the Blender script. A new Condition field that some
// renderer does not handle fails here.
#include "sim/render/appearance.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "core/error.h"
#include "core/io.h"
#include "sim/condition.h"
#include "sim/render/blender/blender_renderer.h"
#include "tests/test_util.h"

namespace janus::sim {
namespace {

using ::testing::HasSubstr;

// What the renderers read of an Appearance: its scalar parameters and its colours as vectors.
std::vector<double> Values(const Appearance& a) {
  std::vector<double> v = {a.sun_elevation_deg, a.sun_azimuth_deg, a.sun_intensity};
  auto add3 = [&](const Eigen::Vector3d& c) { v.insert(v.end(), {c.x(), c.y(), c.z()}); };
  add3(a.sun_rgb());
  v.push_back(a.sky_intensity);
  add3(a.sky_rgb());
  add3(a.horizon_rgb());
  v.insert(v.end(), {a.overcast, a.fog_density});
  add3(a.fog_rgb());
  v.insert(v.end(), {a.rain, a.wetness});
  add3(a.foliage_rgb());
  v.insert(v.end(), {a.foliage_density, a.bare_trees});
  add3(a.grass_rgb());
  v.insert(v.end(), {a.snow_cover, a.night, a.street_lamps, a.lit_windows_fraction,
                     a.headlights, a.exposure, a.sensor_noise_sigma});
  return v;
}

// The Blender job key of a parameter: colours are one [r, g, b] entry.
std::string JobKey(const std::string& parameter) {
  for (const char* suffix : {"_r", "_g", "_b"})
    if (parameter.size() > 2 && parameter.compare(parameter.size() - 2, 2, suffix) == 0)
      return parameter.substr(0, parameter.size() - 2);
  return parameter;
}

// A value inside the parameter's range that differs from the default.
double Perturbed(const ConditionParameter& q, double current) {
  return current != q.min ? q.min : 0.5 * (q.min + q.max);
}

TEST(Appearance, DefaultIsTheDefaultCondition) {
  // No parameter given: every field is Condition's default (the default constructor is
  // Appearance(Condition()) by definition).
  EXPECT_EQ(Values(Appearance::FromParams({})), Values(Appearance()));
  EXPECT_EQ(ConditionParameters().size(), ConditionParameterNames().size());
  EXPECT_EQ(Values(Appearance()).size(), ConditionParameters().size());  // One value each.
}

TEST(Appearance, EveryConditionParameterReachesEveryRenderer) {
  const std::string script =
      ReadFile(testing_util::SourceDir() / "sim/render/blender/render_scene.py");
  // Applied to Blender's frames by janus's own post-process (blender_renderer.cc runs
  // PostProcess on them, fog excepted), so the script need not read them.
  const std::set<std::string> post_processed = {"rain", "exposure", "sensor_noise_sigma"};
  // Deliberately not mapped by Blender: its Nishita sky computes the zenith colour from the
  // sun's position (VTK draws sky_color as the zenith of its gradient sky).
  const std::set<std::string> not_in_blender = {"sky_color"};
  const Condition base;
  const std::vector<double> base_values = Values(Appearance(base));
  const std::string base_json = BlenderAppearanceJson(Appearance(base));
  for (const ConditionParameter& q : ConditionParameters()) {
    SCOPED_TRACE(q.name);
    Condition c = base;
    c.*q.member = Perturbed(q, base.*q.member);
    ASSERT_NO_THROW(c.Check());
    const Appearance a = Appearance(c);
    EXPECT_NE(Values(a), base_values) << "the Appearance does not carry it";
    EXPECT_EQ(Values(Appearance::FromParams(c.ToMap(), "t.yaml")), Values(a))
        << "traverse.yaml's condition_params and the Condition disagree";
    EXPECT_NE(BlenderAppearanceJson(a), base_json) << "the Blender job does not carry it";
    const std::string key = JobKey(q.name);
    EXPECT_THAT(BlenderAppearanceJson(a), HasSubstr("\"" + key + "\":"));
    if (!post_processed.count(key) && !not_in_blender.count(key))
      EXPECT_THAT(script, HasSubstr("a[\"" + key + "\"]")) << "render_scene.py never reads it";
  }
}

// Each colour reaches the renderers as its own _r, _g, _b in that order: the VTK side through
// the Appearance's vectors, Blender's as one [r, g, b] entry.
TEST(Appearance, ColoursKeepTheirChannels) {
  Condition c;
  const char* stems[] = {"sun_color", "sky_color", "horizon_color", "fog_color", "foliage_color", "grass_color"};
  for (const ConditionParameter& q : ConditionParameters()) {
    const std::string name = q.name;
    const char last = name.back();
    if (name.size() > 2 && name[name.size() - 2] == '_' && (last == 'r' || last == 'g' || last == 'b'))
      c.*q.member = last == 'r' ? 0.125 : last == 'g' ? 0.25 : 0.5;
  }
  const Appearance a(c);
  for (const Eigen::Vector3d& v : {a.sun_rgb(), a.sky_rgb(), a.horizon_rgb(), a.fog_rgb(), a.foliage_rgb(), a.grass_rgb()})
    EXPECT_EQ(v, Eigen::Vector3d(0.125, 0.25, 0.5));
  const std::string json = BlenderAppearanceJson(a);
  for (const char* stem : stems)
    EXPECT_THAT(json, HasSubstr("\"" + std::string(stem) + "\":[0.125,0.25,0.5]")) << json;
}

// One range per parameter: what Condition::Check refuses, the renderers refuse, with the
// same bounds.
TEST(Appearance, OneRangePerParameter) {
  for (const ConditionParameter& q : ConditionParameters()) {
    SCOPED_TRACE(q.name);
    for (double bad : {q.max + 1, q.min - 1, std::numeric_limits<double>::quiet_NaN()}) {
      Condition c;
      c.*q.member = bad;
      EXPECT_THROW(c.Check(), OptionViolation);
      try {
        Appearance::FromParams({{q.name, bad}}, "t.yaml");
        ADD_FAILURE() << bad << " accepted by the renderers";
      } catch (const InputError& e) {
        EXPECT_THAT(e.what(), HasSubstr(std::string("t.yaml: condition parameter '") + q.name));
      }
    }
    for (double good : {q.min, q.max}) {
      Condition c;
      c.*q.member = good;
      EXPECT_NO_THROW(c.Check());
      EXPECT_NO_THROW(Appearance::FromParams({{q.name, good}}));
    }
  }
}

}  // namespace
}  // namespace janus::sim

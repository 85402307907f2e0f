#include "sim/world_options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <set>

#include "core/error.h"
#include "sim/traverse.h"
#include "sim/world.h"
#include "tests/test_util.h"

namespace janus::sim {
namespace {

using ::testing::HasSubstr;

std::string ErrorOf(const std::string& yaml) {
  return testing_util::InputErrorOf([&] { LoadWorldSpecFromString(yaml, "w.yaml"); }, "no error");
}

TEST(WorldOptions, LoadsEveryKey) {
  const WorldSpec s = LoadWorldSpecFromString(R"(
seed: 12
route: {length_m: 500, lane_width_m: 3.25, intersection_spacing_m: 0}
density: {tree_spacing_m: 9, parked_car_fraction: 0.25}
rig: {width: 320, height: 240, hfov_deg: 70, camera_height_m: 1.5, stereo_baseline_m: 0.3, cameras: [front, rear]}
traverses:
  - name: ref
    direction: forward
    condition: overcast_autumn
    frame_spacing_m: 3
  - name: q
    direction: backward
    condition: {from: overcast_autumn, to: night_autumn, alpha: 0.4}
    frame_spacing_m: 4
    lane_offset_m: 1.5
    jitter: {yaw_deg: 0.2, pitch_deg: 0.1, lateral_m: 0.1}
    gps_noise_m: 5
    scene_change_fraction: 0.2
    start_m: 100
    end_m: 300
    cameras: [front, rear_right]
  - name: custom
    condition: {preset: fog, overrides: {fog_density: 0.05}}
)",
                                              "w.yaml");
  EXPECT_EQ(s.world.seed, 12u);
  EXPECT_EQ(s.world.route.length_m, 500);
  EXPECT_EQ(s.world.route.lane_width_m, 3.25);
  EXPECT_EQ(s.world.route.intersection_spacing_m, 0);
  EXPECT_EQ(s.world.density.tree_spacing_m, 9);
  EXPECT_EQ(s.rig.width, 320);
  EXPECT_EQ(s.rig.hfov_deg, 70);
  EXPECT_EQ(s.rig.cameras, (std::vector<std::string>{"front", "rear"}));
  ASSERT_EQ(s.traverses.size(), 3u);
  EXPECT_EQ(s.traverses[0].condition.Resolve().name, "overcast_autumn");
  const TraverseOptions& q = s.traverses[1];
  EXPECT_EQ(q.direction, "backward");
  EXPECT_EQ(q.condition.Resolve().name, "overcast_autumn_to_night_autumn_0.40");
  EXPECT_EQ(q.yaw_jitter_deg, 0.2);
  EXPECT_EQ(q.lateral_jitter_m, 0.1);
  EXPECT_EQ(q.gps_noise_m, 5);
  EXPECT_EQ(q.start_m, 100);
  EXPECT_EQ(q.end_m, 300);
  EXPECT_EQ(q.cameras, (std::vector<std::string>{"front", "rear_right"}));
  EXPECT_TRUE(s.traverses[0].cameras.empty());
  EXPECT_EQ(s.traverses[2].condition.Resolve().fog_density, 0.05);
}

TEST(WorldOptions, ShippedScenesLoadAndPlan) {
  for (const char* name : {"tiny.yaml", "default.yaml", "full.yaml", "heldout.yaml", "heldout2.yaml", "heldout3.yaml"}) {
    const WorldSpec s = LoadWorldSpec(testing_util::SourceDir() / "scenes" / name);
    const Scene scene = GenerateWorld(s.world);
    ASSERT_GE(s.traverses.size(), 2u) << name;
    std::set<std::string> directions, conditions;
    for (const auto& t : s.traverses) {
      const TraversePlan p = PlanTraverse(scene, t, s.rig);
      EXPECT_GE(p.poses.size(), 10u) << name << " " << t.name;
      directions.insert(t.direction);
      conditions.insert(p.condition.name);
    }
    EXPECT_EQ(directions.size(), 2u) << name;
    EXPECT_GE(conditions.size(), 2u) << name;
  }
  const WorldSpec tiny = LoadWorldSpec(testing_util::SourceDir() / "scenes" / "tiny.yaml");
  EXPECT_EQ(tiny.rig.width, 160);
  EXPECT_EQ(tiny.rig.height, 120);
  EXPECT_EQ(tiny.world.route.length_m, 100);
  // The paper's conditions are in the default world: reference overcast_autumn, queries.
  const WorldSpec def = LoadWorldSpec(testing_util::SourceDir() / "scenes" / "default.yaml");
  std::set<std::string> presets;
  for (const auto& t : def.traverses) presets.insert(t.condition.preset);
  for (const char* p : {"overcast_autumn", "overcast_summer", "dawn_winter", "night_autumn"})
    EXPECT_TRUE(presets.count(p)) << p;
  EXPECT_EQ(def.traverses[0].condition.preset, "overcast_autumn");
  EXPECT_EQ(def.traverses[0].direction, "forward");
  // The held-out evaluation worlds are the paper world with other seeds: its length, rig and
  // traverses, each seed its own.
  std::set<uint64_t> seeds = {def.world.seed};
  for (const char* name : {"heldout.yaml", "heldout2.yaml", "heldout3.yaml"}) {
    const WorldSpec h = LoadWorldSpec(testing_util::SourceDir() / "scenes" / name);
    EXPECT_EQ(h.world.route.length_m, def.world.route.length_m) << name;
    EXPECT_EQ(h.rig.width, def.rig.width) << name;
    EXPECT_EQ(h.rig.height, def.rig.height) << name;
    ASSERT_EQ(h.traverses.size(), def.traverses.size()) << name;
    for (size_t i = 0; i < h.traverses.size(); ++i)
      EXPECT_EQ(h.traverses[i].condition.preset, def.traverses[i].condition.preset) << name << " " << i;
    EXPECT_TRUE(seeds.insert(h.world.seed).second) << name << " repeats seed " << h.world.seed;
  }
}

// The learning discipline (docs/learning.md): training and validation worlds
// (scenes/train/) never share a seed with a world a preset evaluates on (scenes/*.yaml),
// and every committed model was trained (and any whitening fitted) on scenes/train/ worlds only.
TEST(WorldOptions, TrainingWorldsShareNoSeedWithEvaluationWorlds) {
  namespace fs = std::filesystem;
  const fs::path scenes = testing_util::SourceDir() / "scenes";
  std::map<uint64_t, std::string> evaluation;
  for (const auto& e : fs::directory_iterator(scenes))
    if (e.path().extension() == ".yaml")
      evaluation[LoadWorldSpec(e.path()).world.seed] = e.path().filename().string();
  ASSERT_TRUE(evaluation.count(2019)) << "scenes/default.yaml is the paper world, seed 2019";
  std::set<std::string> training;
  for (const auto& e : fs::directory_iterator(scenes / "train")) {
    if (e.path().extension() != ".yaml") continue;
    const WorldSpec s = LoadWorldSpec(e.path());
    training.insert("scenes/train/" + e.path().filename().string());
    EXPECT_FALSE(evaluation.count(s.world.seed))
        << e.path() << " has seed " << s.world.seed << ", the seed of evaluation world "
        << evaluation[s.world.seed];
  }
  EXPECT_GE(training.size(), 5u);
  int models = 0;
  for (const auto& e : fs::directory_iterator(testing_util::SourceDir() / "models")) {
    if (e.path().extension() != ".yaml") continue;
    const YAML::Node model = YAML::LoadFile(e.path().string());
    // The network's worlds, and those a whitening or a cell VLAD was fitted on.
    for (const char* record : {"training", "whitening_training", "vlad_training"}) {
      if (std::string(record) != "training" && !model[record]) continue;
      const YAML::Node worlds = model[record]["worlds"];
      ASSERT_TRUE(worlds.IsSequence() && worlds.size() > 0) << e.path() << ": no " << record << ".worlds";
      for (const auto& w : worlds) {
        const std::string path = w.as<std::string>();
        const size_t at = path.find("scenes/");
        ASSERT_NE(at, std::string::npos) << e.path() << ": " << path;
        EXPECT_TRUE(training.count(path.substr(at))) << e.path() << " was fitted on " << path;
      }
    }
    ++models;
  }
  EXPECT_GE(models, 1);
}

TEST(WorldOptions, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(ErrorOf("seed: 1\nroute:\n  lenght_m: 300\n"),
            "w.yaml:3: key 'route.lenght_m': unknown key (did you mean 'length_m'?)");
  EXPECT_EQ(ErrorOf("seed: 1\ntraverse: []\n"),
            "w.yaml:2: key 'traverse': unknown key (did you mean 'traverses'?)");
  EXPECT_EQ(ErrorOf("route:\n  length_m: 50\n"),
            "w.yaml:2: key 'route.length_m': RouteOptions::length_m = 50. Violated constraint: "
            "length_m >= 100 && length_m <= 10000");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    frame_spacing_m: 0\n"),
            "w.yaml:3: key 'traverses[0].frame_spacing_m': TraverseOptions::frame_spacing_m = 0. "
            "Violated constraint: frame_spacing_m > 0");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    frame_spacing_m: -2\n"),
            "w.yaml:3: key 'traverses[0].frame_spacing_m': TraverseOptions::frame_spacing_m = -2. "
            "Violated constraint: frame_spacing_m > 0");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    frame_spacing_m: 20\n"),
            "w.yaml:3: key 'traverses[0].frame_spacing_m': TraverseOptions::frame_spacing_m = 20. "
            "Violated constraint: frame_spacing_m >= 0.5 && frame_spacing_m <= 10");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    condition: nigth_autumn\n"),
            "w.yaml:3: key 'traverses[0].condition': unknown condition preset 'nigth_autumn' (did "
            "you mean 'night_autumn'?); "
            "known presets: overcast_summer overcast_autumn dawn_winter night_autumn sunny_noon "
            "sunset fog rain snow night_rain");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    condition:\n      from: fog\n      to: rain\n    "
                    "  alpha: 1.2\n"),
            "w.yaml:6: key 'traverses[0].condition.alpha': alpha = 1.2. Violated constraint: 0 <= "
            "alpha <= 1");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    condition:\n      from: fog\n      to: rian\n    "
                    "  alpha: 0.5\n"),
            "w.yaml:5: key 'traverses[0].condition.to': unknown condition preset 'rian' (did you "
            "mean 'rain'?); "
            "known presets: overcast_summer overcast_autumn dawn_winter night_autumn sunny_noon "
            "sunset fog rain snow night_rain");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    condition:\n      from: fog\n      alpha: 0.5\n"),
            "w.yaml:4: key 'traverses[0].condition.to': required key is missing");
  EXPECT_EQ(
      ErrorOf("traverses:\n  - name: a\n    condition: {preset: fog, overrides: {fog_dens: 1}}\n"),
      "w.yaml:3: key 'traverses[0].condition.overrides.fog_dens': unknown condition parameter (did "
      "you mean 'fog_density'?)");
  // A traverse range shorter than two frames need.
  EXPECT_EQ(
      ErrorOf(
          "traverses:\n  - name: a\n    frame_spacing_m: 5\n    start_m: 100\n    end_m: 103\n"),
      "w.yaml:5: key 'traverses[0].end_m': the traverse covers 3 m of route but needs at least 2 "
      "frames at frame_spacing_m = 5");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    start_m: 300\n    end_m: 200\n"),
            "w.yaml:4: key 'traverses[0].end_m': TraverseOptions::end_m = 200. Violated constraint: "
            "start_m == -1 || end_m == -1 || end_m > start_m");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    end_m: 5000\n"),
            "w.yaml:3: key 'traverses[0].end_m': end_m beyond the end of the route (920 m)");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    jitter: {yaw_deg: 20}\n"),
            "w.yaml:3: key 'traverses[0].jitter.yaw_deg': TraverseOptions::yaw_jitter_deg = 20. "
            "Violated constraint: yaw_jitter_deg >= 0 && yaw_jitter_deg <= 10");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n  - name: a\n"),
            "w.yaml:3: key 'traverses[1].name': duplicate traverse name 'a'");
  EXPECT_EQ(ErrorOf("traverses:\n  - direction: forward\n"),
            "w.yaml:2: key 'traverses[0].name': required key is missing");
  EXPECT_EQ(ErrorOf("rig:\n  cameras: [front, raer]\n"),
            "w.yaml:2: key 'rig.cameras': RigOptions::cameras = raer. Violated constraint: cameras "
            "in {front, rear, "
            "front_right, rear_right}; unknown camera 'raer' (did you mean 'rear'?)");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    direction: up\n"),
            "w.yaml:3: key 'traverses[0].direction': TraverseOptions::direction = up. Violated "
            "constraint: direction == \"forward\" || direction == \"backward\"");
  EXPECT_EQ(ErrorOf("traverses:\n  - name: a\n    cameras: [front, front]\n"),
            "w.yaml:3: key 'traverses[0].cameras': TraverseOptions::cameras = front. Violated "
            "constraint: each camera listed once");
  EXPECT_THAT(ErrorOf("seed: [1\n"), HasSubstr("w.yaml:"));
}

TEST(WorldOptions, MissingFile) {
  EXPECT_THROW(LoadWorldSpec("/nonexistent/world.yaml"), InputError);
}

}  // namespace
}  // namespace janus::sim

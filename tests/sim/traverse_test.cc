#include "sim/traverse.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "sim/world.h"
#include "tests/test_util.h"

namespace janus::sim {
namespace {

using ::testing::HasSubstr;

const Scene& World() {
  static const Scene scene = [] {
    WorldOptions o;
    o.seed = 21;
    o.route.length_m = 400;
    return GenerateWorld(o);
  }();
  return scene;
}

TraverseOptions Options(const std::string& name, const std::string& direction) {
  TraverseOptions t;
  t.name = name;
  t.direction = direction;
  t.frame_spacing_m = 2.5;
  return t;
}

// Signed lateral offset of a pose from the centreline (left of the route's forward
// direction positive).
double Lateral(const Scene& s, const FramePose& f) {
  const RoutePoint rp = RouteAt(s, f.distance_m);
  const Eigen::Vector2d left(-std::sin(rp.heading), std::cos(rp.heading));
  return (f.world_from_vehicle.translation.head<2>() - rp.xy).dot(left);
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

TEST(Traverse, ForwardDrivesTheRightLaneWithTheRoute) {
  const TraversePlan p = PlanTraverse(World(), Options("f", "forward"), RigOptions());
  const double begin = World().drive_begin_m, end = World().drive_end_m;
  ASSERT_EQ(p.poses.size(), static_cast<size_t>(std::floor((end - begin) / 2.5)) + 1);
  for (size_t k = 0; k < p.poses.size(); ++k) {
    const FramePose& f = p.poses[k];
    EXPECT_EQ(f.frame, static_cast<int>(k));
    EXPECT_NEAR(f.distance_m, begin + 2.5 * k, 1e-9);
    EXPECT_NEAR(f.t, 2.5 * k / 10.0, 1e-9);
    // Right-hand lane: 1.75 m right of the centreline, within the 0.25 m lateral jitter.
    EXPECT_NEAR(Lateral(World(), f), -1.75, 0.25 + 1e-3);
    // Heading along the route within the 0.6 degree yaw jitter.
    const double route_h = RouteAt(World(), f.distance_m).heading;
    EXPECT_LE(std::abs(AngleDiff(YawOf(f.world_from_vehicle), route_h)), 0.6 * M_PI / 180 + 1e-3);
    EXPECT_NEAR(f.world_from_vehicle.translation.z(), 0, 1e-12);
  }
  // Consecutive frames are the spacing apart (within jitter).
  for (size_t k = 1; k < p.poses.size(); ++k) {
    const double d =
        (p.poses[k].world_from_vehicle.translation - p.poses[k - 1].world_from_vehicle.translation)
            .norm();
    EXPECT_NEAR(d, 2.5, 0.5);
  }
}

TEST(Traverse, BackwardDrivesTheOppositeLaneAgainstTheRoute) {
  const TraversePlan p = PlanTraverse(World(), Options("b", "backward"), RigOptions());
  EXPECT_NEAR(p.poses.front().distance_m, World().drive_end_m, 1e-9);
  EXPECT_LT(p.poses.back().distance_m, p.poses.front().distance_m);
  for (const FramePose& f : p.poses) {
    EXPECT_NEAR(Lateral(World(), f), +1.75, 0.25 + 1e-3);
    const double route_h = RouteAt(World(), f.distance_m).heading;
    EXPECT_LE(std::abs(AngleDiff(YawOf(f.world_from_vehicle), route_h + M_PI)),
              0.6 * M_PI / 180 + 1e-3);
  }
  EXPECT_EQ(p.info.direction, "backward");
}

TEST(Traverse, JitterIsBoundedSeededAndDiffersBetweenTraverses) {
  TraverseOptions a = Options("a", "forward");
  a.yaw_jitter_deg = 1.0;
  a.pitch_jitter_deg = 0.5;
  a.lateral_jitter_m = 0.3;
  TraverseOptions b = a;
  b.name = "b";
  const TraversePlan pa = PlanTraverse(World(), a, RigOptions());
  const TraversePlan pa2 = PlanTraverse(World(), a, RigOptions());
  const TraversePlan pb = PlanTraverse(World(), b, RigOptions());
  ASSERT_EQ(pa.poses.size(), pb.poses.size());
  double max_yaw = 0, max_pitch = 0, max_lat = 0, max_pose_diff = 0;
  for (size_t k = 0; k < pa.poses.size(); ++k) {
    const FramePose& f = pa.poses[k];
    const double route_h = RouteAt(World(), f.distance_m).heading;
    max_yaw = std::max(max_yaw, std::abs(AngleDiff(YawOf(f.world_from_vehicle), route_h)));
    const Eigen::Vector3d x = f.world_from_vehicle.rotation * Eigen::Vector3d::UnitX();
    max_pitch = std::max(max_pitch, std::abs(std::asin(x.z())));
    max_lat = std::max(max_lat, std::abs(Lateral(World(), f) + 1.75));
    EXPECT_EQ(f.world_from_vehicle.translation, pa2.poses[k].world_from_vehicle.translation);
    EXPECT_EQ(f.gps, pa2.poses[k].gps);
    max_pose_diff = std::max(
        max_pose_diff,
        (f.world_from_vehicle.translation - pb.poses[k].world_from_vehicle.translation).norm());
  }
  EXPECT_LE(max_yaw, 1.0 * M_PI / 180 + 1e-3);
  EXPECT_LE(max_pitch, 0.5 * M_PI / 180 + 1e-9);
  EXPECT_LE(max_lat, 0.3 + 1e-3);
  // The jitter is not degenerate: it uses a good part of its bounds.
  EXPECT_GT(max_yaw, 0.3 * M_PI / 180);
  EXPECT_GT(max_lat, 0.1);
  // Two traverses never share poses.
  EXPECT_GT(max_pose_diff, 0.05);
  for (size_t k = 0; k < pa.poses.size(); ++k)
    EXPECT_NE(pa.poses[k].world_from_vehicle.translation,
              pb.poses[k].world_from_vehicle.translation);
}

TEST(Traverse, GpsNoiseHasTheConfiguredSpread) {
  TraverseOptions t = Options("gps", "forward");
  t.frame_spacing_m = 0.5;
  t.gps_noise_m = 4;
  const TraversePlan p = PlanTraverse(World(), t, RigOptions());
  double sum = 0, sum2 = 0;
  for (const FramePose& f : p.poses) {
    const Eigen::Vector2d e = f.gps - f.world_from_vehicle.translation.head<2>();
    sum += e.x() + e.y();
    sum2 += e.squaredNorm();
  }
  const double n = 2.0 * p.poses.size();  // ~1600 samples
  EXPECT_NEAR(sum / n, 0, 0.4);
  EXPECT_NEAR(std::sqrt(sum2 / n), 4, 0.3);
}

TEST(Traverse, RigExtrinsics) {
  RigOptions rig;
  rig.camera_height_m = 1.6;
  rig.stereo_baseline_m = 0.54;
  const auto cams = MakeRig(rig);
  ASSERT_EQ(cams.size(), 4u);
  std::map<std::string, Pose> vehicle_from;
  for (const auto& c : cams) {
    vehicle_from[c.name] = c.camera_from_vehicle.Inverse();
    EXPECT_EQ(c.camera.width, 640);
    EXPECT_EQ(c.camera.height, 480);
    EXPECT_NEAR(2 * std::atan(0.5 * 640 / c.camera.fx()) * 180 / M_PI, 65, 1e-9);
  }
  const Eigen::Vector3d z(0, 0, 1), x(1, 0, 0), y(0, 1, 0);
  auto axis = [&](const std::string& n, const Eigen::Vector3d& a) {
    return vehicle_from[n].rotation * a;
  };
  // Optical axes: front along vehicle +x, rear along -x; image down is vehicle -z.
  EXPECT_NEAR((axis("front", z) - Eigen::Vector3d(1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((axis("rear", z) - Eigen::Vector3d(-1, 0, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((axis("front", y) - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-12);
  EXPECT_NEAR((axis("rear", y) - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-12);
  // Image right: front = vehicle right (-y), rear = vehicle left (+y).
  EXPECT_NEAR((axis("front", x) - Eigen::Vector3d(0, -1, 0)).norm(), 0, 1e-12);
  EXPECT_NEAR((axis("rear", x) - Eigen::Vector3d(0, 1, 0)).norm(), 0, 1e-12);
  // Positions: 1.6 m up; partners at +baseline along their camera's right axis.
  EXPECT_NEAR((vehicle_from["front"].translation - Eigen::Vector3d(0, 0, 1.6)).norm(), 0, 1e-12);
  EXPECT_NEAR((vehicle_from["front_right"].translation - Eigen::Vector3d(0, -0.54, 1.6)).norm(), 0,
              1e-12);
  EXPECT_NEAR((vehicle_from["rear_right"].translation - Eigen::Vector3d(0, 0.54, 1.6)).norm(), 0,
              1e-12);
  // In the base camera's frame the partner sits at (+baseline, 0, 0), same orientation.
  for (const std::string n : {"front", "rear"}) {
    const Pose base_from_partner =
        cams[n == "front" ? 0 : 1].camera_from_vehicle * vehicle_from[n + "_right"];
    EXPECT_NEAR((base_from_partner.translation - Eigen::Vector3d(0.54, 0, 0)).norm(), 0, 1e-12)
        << n;
    EXPECT_NEAR(base_from_partner.rotation.angularDistance(Eigen::Quaterniond::Identity()), 0,
                1e-12)
        << n;
  }
}

TEST(Traverse, PitchTiltsEveryCameraDown) {
  RigOptions rig;
  rig.pitch_deg = 10;
  rig.cameras = {"front", "rear"};
  for (const auto& c : MakeRig(rig)) {
    const Eigen::Vector3d axis =
        c.camera_from_vehicle.Inverse().rotation * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(axis.z(), -std::sin(10 * M_PI / 180), 1e-12) << c.name;
  }
}

TEST(Traverse, InfoCarriesTheConditionAndCameras) {
  TraverseOptions t = Options("night", "forward");
  t.condition.preset = "night_autumn";
  RigOptions rig;
  rig.cameras = {"rear", "front"};
  const TraversePlan p = PlanTraverse(World(), t, rig);
  EXPECT_EQ(p.info.name, "night");
  EXPECT_EQ(p.info.condition, "night_autumn");
  EXPECT_EQ(p.info.condition_params.at("night"), 1);
  EXPECT_EQ(p.info.condition_params, ConditionPreset("night_autumn").ToMap());
  EXPECT_EQ(p.info.cameras, (std::vector<std::string>{"rear", "front"}));
  // A traverse's own camera list overrides the rig's.
  t.cameras = {"rear_right"};
  const TraversePlan q = PlanTraverse(World(), t, rig);
  ASSERT_EQ(q.cameras.size(), 1u);
  EXPECT_EQ(q.cameras[0].name, "rear_right");
  EXPECT_EQ(q.info.cameras, (std::vector<std::string>{"rear_right"}));
  EXPECT_EQ(p.info.num_frames, static_cast<int>(p.poses.size()));
  EXPECT_DOUBLE_EQ(p.info.frame_spacing_m, 2.5);
}

TEST(Traverse, SceneChangeFlipsTheConfiguredFractionOfGroups) {
  std::set<std::string> groups, default_present;
  for (const auto& o : World().objects) {
    if (!o.movable) continue;
    groups.insert(o.group);
    if (o.params.at("default_present") == 1) default_present.insert(o.group);
  }
  ASSERT_GT(groups.size(), 50u);
  EXPECT_EQ(PresentGroups(World(), 0, 1), default_present);
  for (double f : {0.1, 0.3, 1.0}) {
    const auto present = PresentGroups(World(), f, 99);
    int flipped = 0;
    for (const auto& g : groups) flipped += present.count(g) != default_present.count(g);
    EXPECT_EQ(flipped, std::lround(f * groups.size())) << f;
  }
  // Seeded: another traverse seed flips other groups.
  EXPECT_EQ(PresentGroups(World(), 0.3, 5), PresentGroups(World(), 0.3, 5));
  EXPECT_NE(PresentGroups(World(), 0.3, 5), PresentGroups(World(), 0.3, 6));
  // Through PlanTraverse: the plan's groups and the absent list agree.
  TraverseOptions t = Options("change", "forward");
  t.scene_change_fraction = 0.3;
  const TraversePlan p = PlanTraverse(World(), t, RigOptions());
  EXPECT_EQ(std::stoul(p.info.extra.at("movable_groups")), groups.size());
  EXPECT_NE(p.present_groups, default_present);
}

std::string ErrorOf(const TraverseOptions& t) {
  return testing_util::InputErrorOf([&] { PlanTraverse(World(), t, RigOptions()); }, "no error");
}

TEST(Traverse, BadOptionsAreInputErrors) {
  TraverseOptions t = Options("x", "forward");
  t.frame_spacing_m = 0;
  EXPECT_EQ(ErrorOf(t),
            "TraverseOptions::frame_spacing_m = 0. Violated constraint: frame_spacing_m > 0");
  t = Options("x", "sideways");
  EXPECT_EQ(ErrorOf(t),
            "TraverseOptions::direction = sideways. Violated constraint: direction == \"forward\" "
            "|| direction == \"backward\"");
  t = Options("x", "forward");
  t.start_m = 100;
  t.end_m = 101;
  EXPECT_EQ(ErrorOf(t),
            "traverse 'x': the traverse covers 1 m of route but needs at least 2 frames at "
            "frame_spacing_m = 2.5");
  t = Options("x", "forward");
  t.end_m = 5000;
  EXPECT_EQ(ErrorOf(t),
            "traverse 'x': range [60, 5000] m lies beyond the end of the route (520 m)");
  t = Options("x", "forward");
  t.condition.preset = "nigth_autumn";
  EXPECT_THAT(ErrorOf(t), HasSubstr("traverse 'x': condition: unknown condition preset "
                                    "'nigth_autumn' (did you mean 'night_autumn'?)"));
  t = Options("x", "forward");
  t.lane_offset_m = 3.4;
  EXPECT_EQ(
      ErrorOf(t),
      "traverse 'x': lane_offset_m + jitter lateral_m = 3.65 leaves the lane (lane_width_m = 3.5)");
}

}  // namespace
}  // namespace janus::sim

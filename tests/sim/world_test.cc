#include "sim/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/dataset.h"
#include "sim/scene.h"
#include "tests/test_util.h"

namespace janus::sim {
namespace {

WorldOptions Small(uint64_t seed) {
  WorldOptions o;
  o.seed = seed;
  o.route.length_m = 300;
  return o;
}

TEST(World, SameSeedGivesByteIdenticalJson) {
  const std::string a = SceneToJson(GenerateWorld(Small(5)));
  const std::string b = SceneToJson(GenerateWorld(Small(5)));
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 10000u);
}

TEST(World, DifferentSeedDiffers) {
  const Scene a = GenerateWorld(Small(5));
  const Scene b = GenerateWorld(Small(6));
  EXPECT_NE(SceneToJson(a), SceneToJson(b));
  // Not only a header difference: the route and the layout differ.
  EXPECT_GT((a.route.back().xy - b.route.back().xy).norm(), 1.0);
  EXPECT_NE(a.objects.size(), b.objects.size());
}

TEST(World, RouteIsDenseAndHasTheRequestedLength) {
  WorldOptions o = Small(3);
  o.route.length_m = 1000;
  const Scene s = GenerateWorld(o);
  ASSERT_GE(s.route.size(), 2u);
  EXPECT_NEAR(s.drive_begin_m, o.route.end_margin_m, 1e-9);
  EXPECT_NEAR(s.drive_end_m - s.drive_begin_m, 1000, 1e-9);
  EXPECT_NEAR(s.route.back().distance_m, 1000 + 2 * o.route.end_margin_m, 1e-6);
  for (size_t i = 1; i < s.route.size(); ++i) {
    const double ds = s.route[i].distance_m - s.route[i - 1].distance_m;
    EXPECT_LE(ds, 1.0 + 1e-9);
    // Arc length and chord agree (chord <= arc, close on 1 m steps).
    const double chord = (s.route[i].xy - s.route[i - 1].xy).norm();
    EXPECT_LE(chord, ds + 1e-6);
    EXPECT_GE(chord, ds * 0.999);
  }
}

TEST(World, RouteHasCurvesAndIntersections) {
  WorldOptions o = Small(11);
  o.route.length_m = 1000;
  const Scene s = GenerateWorld(o);
  double max_turn = 0;
  int curved_samples = 0;
  for (size_t i = 1; i < s.route.size(); ++i) {
    const double dh = std::remainder(s.route[i].heading - s.route[i - 1].heading, 2 * M_PI);
    if (std::abs(dh) > 1e-4) ++curved_samples;
    max_turn = std::max(max_turn, std::abs(dh));
  }
  EXPECT_GT(curved_samples, 20);
  EXPECT_LE(max_turn, 1.0 / o.route.min_curve_radius_m + 1e-6);  // radius >= min radius
  int stop_lines = 0, traffic_lights = 0;
  for (const auto& obj : s.objects) {
    stop_lines += obj.type == "stop_line";
    traffic_lights += obj.type == "traffic_light";
  }
  // Mean spacing 150 m over 1120 m of route: several crossings, two stop lines each.
  EXPECT_GE(stop_lines, 6);
  EXPECT_EQ(traffic_lights, 2 * stop_lines);
}

TEST(World, DefaultWorldHasEveryClassAndUniqueIds) {
  const Scene s = GenerateWorld(WorldOptions());
  const auto counts = CountObjectsByClass(s);
  for (int cls : {kBuilding, kRoad, kSidewalk, kFence, kVegetation, kPole, kCar, kTrafficSign,
                  kPedestrian, kBicycle, kLaneMarking, kTrafficLight}) {
    EXPECT_GT(counts.count(cls) ? counts.at(cls) : 0, 0) << "class " << cls;
  }
  std::set<int> ids;
  for (const auto& o : s.objects) {
    EXPECT_GE(o.instance_id, 1);
    EXPECT_TRUE(ids.insert(o.instance_id).second) << o.instance_id;
    if (o.movable) EXPECT_FALSE(o.group.empty());
  }
  EXPECT_FALSE(s.lights.empty());
  EXPECT_GT(counts.at(kBuilding), 60);  // a street, not a row of boxes
  EXPECT_GT(counts.at(kCar), 100);
}

}  // namespace
}  // namespace janus::sim

namespace janus::sim {
namespace {

// Ground truth of the layout: no building stands in the street, none overlaps another.
TEST(World, BuildingsKeepOffTheStreetAndEachOther) {
  WorldOptions o;
  o.seed = 8;
  o.route.length_m = 600;
  const Scene s = GenerateWorld(o);
  const double street_half =
      o.route.lane_width_m + o.route.parking_lane_width_m + 0.2 + o.route.sidewalk_width_m;
  struct Rect {
    Eigen::Vector2d c, ax, ay;  // centre, half-extent axes
  };
  std::vector<Rect> rects;
  for (const auto& b : s.objects) {
    if (b.type != "building") continue;
    const Eigen::Matrix3d R = b.world_from_object.rotation.toRotationMatrix();
    Rect r{b.world_from_object.translation.head<2>(), R.block<2, 1>(0, 0) * b.size.x() / 2,
           R.block<2, 1>(0, 1) * b.size.y() / 2};
    // Corners and edge midpoints stay outside the route corridor (5 cm tolerance).
    for (double i : {-1.0, 0.0, 1.0})
      for (double j : {-1.0, 0.0, 1.0}) {
        const Eigen::Vector2d p = r.c + i * r.ax + j * r.ay;
        double best = 1e18;
        for (size_t k = 0; k + 1 < s.route.size(); ++k) {
          const Eigen::Vector2d a = s.route[k].xy, d = s.route[k + 1].xy - a;
          const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
          best = std::min(best, (a + t * d - p).norm());
        }
        EXPECT_GE(best, street_half - 0.05) << "building " << b.instance_id;
      }
    rects.push_back(r);
  }
  ASSERT_GT(rects.size(), 50u);
  // Separating-axis test between every pair (1 cm tolerance).
  auto project = [](const Rect& r, const Eigen::Vector2d& axis, double* lo, double* hi) {
    const double c = r.c.dot(axis), e = std::abs(r.ax.dot(axis)) + std::abs(r.ay.dot(axis));
    *lo = c - e;
    *hi = c + e;
  };
  int overlaps = 0;
  for (size_t i = 0; i < rects.size(); ++i)
    for (size_t j = i + 1; j < rects.size(); ++j) {
      bool separated = false;
      for (const Rect* r : {&rects[i], &rects[j]})
        for (const Eigen::Vector2d& axis :
             {Eigen::Vector2d(r->ax.normalized()), Eigen::Vector2d(r->ay.normalized())}) {
          double a0, a1, b0, b1;
          project(rects[i], axis, &a0, &a1);
          project(rects[j], axis, &b0, &b1);
          if (a1 <= b0 + 0.01 || b1 <= a0 + 0.01) separated = true;
        }
      overlaps += !separated;
    }
  EXPECT_EQ(overlaps, 0);
}

TEST(World, ShippedDefaultWorldHasEveryClass) {
  const WorldSpec spec = LoadWorldSpec(testing_util::SourceDir() / "scenes" / "default.yaml");
  const auto counts = CountObjectsByClass(GenerateWorld(spec.world));
  for (int cls : {kBuilding, kRoad, kSidewalk, kFence, kVegetation, kPole, kCar, kTrafficSign,
                  kPedestrian, kBicycle, kLaneMarking, kTrafficLight})
    EXPECT_GT(counts.count(cls) ? counts.at(cls) : 0, 0) << "class " << cls;
}

}  // namespace
}  // namespace janus::sim

namespace janus::sim {
namespace {

// Every object is drawable from its fields alone: known class, valid shape data.
TEST(World, EveryObjectIsWellFormed) {
  const Scene s = GenerateWorld(WorldOptions());
  std::set<int> classes;
  for (const auto& [id, name] : LabelTable()) classes.insert(id);
  for (const auto& o : s.objects) {
    SCOPED_TRACE(o.type + " " + std::to_string(o.instance_id));
    EXPECT_TRUE(classes.count(o.class_id));
    EXPECT_NE(o.class_id, kVoid);
    EXPECT_NE(o.class_id, kSky);
    EXPECT_FALSE(o.type.empty());
    EXPECT_FALSE(o.material.empty());
    EXPECT_NEAR(o.world_from_object.rotation.norm(), 1, 1e-9);
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(o.color[i], 0);
      EXPECT_LE(o.color[i], 1);
    }
    if (o.shape == Shape::kPolygon) {
      ASSERT_GE(o.polygon.size(), 3u);
      double area = 0;
      for (size_t i = 0; i < o.polygon.size(); ++i) {
        const auto& a = o.polygon[i];
        const auto& b = o.polygon[(i + 1) % o.polygon.size()];
        area += a.x() * b.y() - b.x() * a.y();
      }
      EXPECT_GT(area, 0) << "polygons are counter-clockwise";
      if (o.params.count("strip")) EXPECT_EQ(o.polygon.size() % 2, 0u);
    } else {
      EXPECT_GT(o.size.minCoeff(), 0);
    }
    if (o.movable) {
      EXPECT_FALSE(o.group.empty());
      EXPECT_TRUE(o.params.count("default_present"));
    } else {
      EXPECT_TRUE(o.group.empty());
    }
    if (o.params.count("part_of")) {
      const int root = static_cast<int>(o.params.at("part_of"));
      ASSERT_GE(root, 1);
      ASSERT_LE(root, o.instance_id);
      EXPECT_EQ(s.objects[root - 1].instance_id, root);
    }
  }
  // Ids are 1..N in order (object i has id i + 1).
  for (size_t i = 0; i < s.objects.size(); ++i) EXPECT_EQ(s.objects[i].instance_id, static_cast<int>(i) + 1);
  // Every street lamp head has its light just below it.
  int heads = 0;
  for (const auto& o : s.objects) heads += o.type == "lamp_head";
  EXPECT_EQ(static_cast<size_t>(heads), s.lights.size());
}

}  // namespace
}  // namespace janus::sim

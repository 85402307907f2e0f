// Vehicles and people of the world builder (sim/world_movables.h).
#include "sim/world_movables.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "core/dataset.h"
#include "tests/sim/world_test_util.h"

namespace janus::sim::worldgen {
namespace {

using Eigen::Vector2d;

Scene Parking(const WorldOptions& o) {
  WorldContext ctx(o);
  MovablesBuilder(ctx).BuildParking();
  return std::move(ctx.scene);
}

// Cars stand in the parking lanes, one per slot, never within 12 m of a crossing's lanes;
// the fraction present by default is parked_car_fraction (within 4 standard deviations).
TEST(WorldMovables, ParkedCarsFillTheParkingLanes) {
  WorldOptions o = TinyWorld(5);
  o.route.length_m = 1500;
  o.route.intersection_spacing_m = 120;
  o.density.parked_car_fraction = 0.3;
  WorldContext probe(o);
  ASSERT_GE(probe.street.crossings.size(), 3u);
  const Scene s = Parking(o);
  const StreetSection x(o.route);
  const auto bodies = OfType(s, "car_body");
  ASSERT_GT(bodies.size(), 200u);
  int present = 0;
  for (const SceneObject* b : bodies) {
    const auto rc = ToRoute(s, b->world_from_object.translation.head<2>());
    EXPECT_NEAR(std::abs(rc.u), x.kerb_u - o.route.parking_lane_width_m / 2 + 0.1, 0.02);
    for (const auto& c : probe.street.crossings)  // the whole slot is clear of the zone
      EXPECT_GE(std::abs(rc.s - c.s), x.lane_width + 12 + o.density.parking_slot_m / 2 - 0.02);
    present += b->params.at("default_present") != 0;
  }
  const double n = bodies.size(), p = o.density.parked_car_fraction;
  EXPECT_NEAR(present / n, p, 4 * std::sqrt(p * (1 - p) / n));
  // Per side the slots are parking_slot_m apart.
  for (int side : {+1, -1}) {
    std::vector<double> at;
    for (const SceneObject* b : bodies) {
      const auto rc = ToRoute(s, b->world_from_object.translation.head<2>());
      if (rc.u * side > 0) at.push_back(rc.s);
    }
    std::sort(at.begin(), at.end());
    for (size_t i = 1; i < at.size(); ++i) {
      const double gap = at[i] - at[i - 1];
      const double slots = std::round(gap / o.density.parking_slot_m);
      EXPECT_NEAR(gap, slots * o.density.parking_slot_m, 0.02);
    }
  }
}

TEST(WorldMovables, NarrowParkingLanesStayEmpty) {
  WorldOptions o = TinyWorld(5);
  o.route.parking_lane_width_m = 1.5;
  EXPECT_TRUE(Parking(o).objects.empty());
}

TEST(WorldMovables, CountsAreDeterministicForASeed) {
  EXPECT_EQ(Parking(TinyWorld(3)).objects.size(), Parking(TinyWorld(3)).objects.size());
  EXPECT_EQ(SceneToJson(Parking(TinyWorld(3))), SceneToJson(Parking(TinyWorld(3))));
  EXPECT_NE(SceneToJson(Parking(TinyWorld(3))), SceneToJson(Parking(TinyWorld(4))));
}

// Each thing is one movable group whose parts share the group, the presence and part_of.
TEST(WorldMovables, EveryThingIsOneGroup) {
  WorldContext ctx(BareWorld(8));
  MovablesBuilder movables(ctx);
  for (int k = 0; k < 20; ++k) {
    movables.Car(Vector2d(10 * k, 50), 0, k % 2 == 0);
    movables.Pedestrian(Vector2d(10 * k, 60), 0);
    movables.Bicycle(Vector2d(10 * k, 70), 0);
  }
  struct Group {
    std::map<std::string, int> types;
    std::set<double> present, part_of;
    std::set<int> classes;
  };
  std::map<std::string, Group> groups;
  for (const auto& o : ctx.scene.objects) {
    ASSERT_TRUE(o.movable);
    Group& g = groups[o.group];
    ++g.types[o.type];
    g.present.insert(o.params.at("default_present"));
    g.part_of.insert(o.params.at("part_of"));
    g.classes.insert(o.class_id);
  }
  ASSERT_EQ(groups.size(), 60u);
  EXPECT_TRUE(groups.count("car_0001") && groups.count("car_0020") &&
              groups.count("pedestrian_0020") && groups.count("bicycle_0020"));
  int vans = 0;
  for (const auto& [name, g] : groups) {
    EXPECT_EQ(g.present.size(), 1u) << name;
    EXPECT_EQ(g.part_of.size(), 1u) << name;
    EXPECT_EQ(g.classes.size(), 1u) << name;
    if (name.rfind("car_", 0) == 0) {
      EXPECT_EQ(*g.classes.begin(), kCar);
      EXPECT_EQ(g.types.at("car_body"), 1);
      EXPECT_EQ(g.types.at("car_wheel"), 4);
      vans += g.types.count("car_cabin") == 0;
      EXPECT_EQ(*g.present.begin(), (std::stoi(name.substr(4)) - 1) % 2 == 0) << name;
    } else if (name.rfind("pedestrian_", 0) == 0) {
      EXPECT_EQ(*g.classes.begin(), kPedestrian);
      EXPECT_EQ(g.types.size(), 3u);
    } else {
      EXPECT_EQ(*g.classes.begin(), kBicycle);
      EXPECT_EQ(g.types.at("bicycle_wheel"), 2);
      EXPECT_EQ(g.types.at("bicycle_frame"), 1);
    }
  }
  EXPECT_LT(vans, 10);  // 12% are vans
}

}  // namespace
}  // namespace janus::sim::worldgen

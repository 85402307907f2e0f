// Street furniture and the kerbside row of the world builder (sim/world_furniture.h).
#include "sim/world_furniture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "core/dataset.h"
#include "sim/world_movables.h"
#include "sim/world_road.h"
#include "sim/world_vegetation.h"
#include "tests/sim/world_test_util.h"

namespace janus::sim::worldgen {
namespace {

using Eigen::Vector2d;

// The kerbside row of a world (after its crossings' traffic lights when `crossings`).
Scene Kerbside(const WorldOptions& o, bool crossings = false) {
  WorldContext ctx(o);
  StreetFurnitureBuilder furniture(ctx);
  VegetationBuilder vegetation(ctx);
  MovablesBuilder movables(ctx);
  if (crossings) RoadBuilder(ctx).BuildIntersections(furniture);
  furniture.BuildKerbside(vegetation, movables);
  return std::move(ctx.scene);
}

// Route distances of the objects of a type on one side (+1 left, -1 right), sorted.
std::vector<double> Along(const Scene& s, const std::string& type, int side) {
  std::vector<double> out;
  for (const SceneObject* o : OfType(s, type)) {
    const auto rc = ToRoute(s, o->world_from_object.translation.head<2>());
    if (rc.u * side > 0) out.push_back(rc.s);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Street trees alone: per side every tree_spacing_m x U(0.75, 1.25), 1 m behind the kerb.
// Every gap is within that range (to 2 cm, the precision of ToRoute)
// and the mean gap within 10% of the configured spacing.
TEST(WorldFurniture, StreetTreeSpacingMatchesTheConfiguredSpacing) {
  for (double spacing : {8.0, 14.0}) {
    WorldOptions o = BareWorld(6);
    o.route.length_m = 600;
    o.density.tree_spacing_m = spacing;
    const Scene s = Kerbside(o);
    const StreetSection x(o.route);
    for (int side : {+1, -1}) {
      const auto at = Along(s, "tree_trunk", side);
      ASSERT_GT(at.size(), 30u);
      std::vector<double> gaps;
      for (size_t i = 1; i < at.size(); ++i) gaps.push_back(at[i] - at[i - 1]);
      for (double g : gaps) {
        EXPECT_GE(g, 0.75 * spacing - 0.02) << "spacing " << spacing;
        EXPECT_LE(g, 1.25 * spacing + 0.02) << "spacing " << spacing;
      }
      const double mean = std::accumulate(gaps.begin(), gaps.end(), 0.0) / gaps.size();
      EXPECT_NEAR(mean, spacing, 0.1 * spacing);
    }
    for (const SceneObject* t : OfType(s, "tree_trunk")) {
      const auto rc = ToRoute(s, t->world_from_object.translation.head<2>());
      EXPECT_NEAR(std::abs(rc.u), x.kerb_u + kKerbWidth + 1.0, 0.02);
      EXPECT_NEAR(t->world_from_object.translation.z(), x.kerb_height, 1e-12);
    }
  }
}

// Lamps alone: every lamp_spacing_m, staggered (left at 0.25, right at 0.75 of the
// spacing), each +-1.5 m; one SceneLight per lamp.
TEST(WorldFurniture, LampsAreEvenlySpacedAndLit) {
  WorldOptions o = BareWorld(7);
  o.density.lamp_spacing_m = 30;
  const Scene s = Kerbside(o);
  EXPECT_EQ(s.lights.size(), OfType(s, "lamp_pole").size());
  EXPECT_EQ(OfType(s, "lamp_head").size(), OfType(s, "lamp_pole").size());
  for (int side : {+1, -1}) {
    const auto at = Along(s, "lamp_pole", side);
    const double first = (side > 0 ? 0.25 : 0.75) * 30;
    const double total = o.route.length_m + 2 * o.route.end_margin_m;
    EXPECT_EQ(at.size(), static_cast<size_t>(std::ceil((total - first) / 30)));
    for (size_t i = 0; i < at.size(); ++i)
      EXPECT_NEAR(at[i], first + 30 * i, 1.5 + 0.02) << "side " << side << " lamp " << i;
  }
}

// With crossings: nothing of the row stands in a crossing's zone, and lamps, trees and
// signs keep their gaps from each other and from the traffic lights.
TEST(WorldFurniture, KerbsideKeepsClearOfCrossingsAndTrafficLights) {
  WorldOptions o = TinyWorld(3);
  o.route.length_m = 600;
  o.route.intersection_spacing_m = 100;
  WorldContext probe(o);
  ASSERT_GE(probe.street.crossings.size(), 2u);
  const Scene s = Kerbside(o, /*crossings=*/true);
  const StreetSection x(o.route);
  const double half = x.lane_width + kKerbWidth + x.sidewalk_width + 2.0;
  for (int side : {+1, -1}) {
    const auto lights = Along(s, "traffic_light_pole", side);
    ASSERT_EQ(lights.size(), probe.street.crossings.size());
    std::vector<std::pair<double, double>> placed;  // (s, gap)
    for (const auto& [type, gap] : {std::pair<std::string, double>{"lamp_pole", 2.5},
                                    {"tree_trunk", 3.0},
                                    {"sign_pole", 2.0}})
      for (double at : Along(s, type, side)) {
        for (const auto& c : probe.street.crossings)
          EXPECT_GE(std::abs(at - c.s), half + gap / 2 - 0.02) << type;
        for (double l : lights) EXPECT_GE(std::abs(at - l), gap - 0.02) << type;
        placed.emplace_back(at, gap);
      }
    std::sort(placed.begin(), placed.end());
    for (size_t i = 1; i < placed.size(); ++i)  // the later one kept the earlier one's gap
      EXPECT_GE(placed[i].first - placed[i - 1].first,
                std::min(placed[i].second, placed[i - 1].second) - 0.02);
    for (const char* type : {"utility_pole", "pedestrian_legs", "bicycle_frame"})
      for (double at : Along(s, type, side))
        for (const auto& c : probe.street.crossings)
          EXPECT_GE(std::abs(at - c.s), half + 1 - 0.02) << type;
  }
}

TEST(WorldFurniture, CountsAreDeterministicForASeed) {
  const auto counts = [](uint64_t seed) {
    const Scene s = Kerbside(TinyWorld(seed), /*crossings=*/true);
    std::vector<size_t> n;
    for (const char* type : {"lamp_pole", "tree_trunk", "sign_plate", "utility_pole",
                             "pedestrian_legs", "bicycle_frame", "traffic_light"})
      n.push_back(OfType(s, type).size());
    n.push_back(s.objects.size());
    return n;
  };
  EXPECT_EQ(counts(11), counts(11));
  EXPECT_NE(counts(11), counts(12));
}

TEST(WorldFurniture, PartsShareTheirPoleAndClasses) {
  WorldOptions o = TinyWorld(2);
  o.route.length_m = 600;
  const Scene s = Kerbside(o, /*crossings=*/true);
  std::map<int, const SceneObject*> by_id;
  for (const auto& o : s.objects) by_id[o.instance_id] = &o;
  const std::map<std::string, std::pair<std::string, int>> kParentAndClass = {
      {"lamp_arm", {"lamp_pole", kPole}},
      {"lamp_head", {"lamp_pole", kPole}},
      {"crossarm", {"utility_pole", kPole}},
      {"sign_plate", {"sign_pole", kTrafficSign}},
      {"traffic_light", {"traffic_light_pole", kTrafficLight}},
      {"traffic_light_lamp", {"traffic_light_pole", kTrafficLight}},
      {"traffic_light_arm", {"traffic_light_pole", kPole}}};
  for (const auto& [type, parent] : kParentAndClass) {
    const auto parts = OfType(s, type);
    EXPECT_FALSE(parts.empty()) << type;
    for (const SceneObject* p : parts) {
      EXPECT_EQ(by_id.at(static_cast<int>(p->params.at("part_of")))->type, parent.first);
      EXPECT_EQ(p->class_id, parent.second) << type;
    }
  }
  // Three lamps per housing, two housings per traffic light, one lit lamp per housing.
  EXPECT_EQ(OfType(s, "traffic_light_lamp").size(), 3 * OfType(s, "traffic_light").size());
  EXPECT_EQ(OfType(s, "traffic_light").size(), 2 * OfType(s, "traffic_light_pole").size());
  int lit = 0;
  for (const SceneObject* l : OfType(s, "traffic_light_lamp")) lit += l->params.at("on") != 0;
  EXPECT_EQ(static_cast<size_t>(lit), OfType(s, "traffic_light").size());
}

TEST(WorldFurniture, FencesAreFrontYardWide) {
  WorldContext ctx(BareWorld(4));
  StreetFurnitureBuilder furniture(ctx);
  for (int k = 0; k < 30; ++k) furniture.Fence(Vector2d(10 * k, 40), 0, 12);
  std::set<int> styles;
  for (const SceneObject* f : OfType(ctx.scene, "fence")) {
    EXPECT_NEAR(f->size.x(), 11.6, 1e-12);
    EXPECT_GE(f->size.z(), 0.9);
    EXPECT_LE(f->size.z(), 1.6);
    EXPECT_EQ(f->class_id, kFence);
    const int style = static_cast<int>(f->params.at("fence_style"));
    EXPECT_EQ(f->material, style == 1 ? "metal" : "wood");
    styles.insert(style);
  }
  EXPECT_EQ(styles.size(), 3u);
}

}  // namespace
}  // namespace janus::sim::worldgen

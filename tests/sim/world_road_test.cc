// The ground and road surface of the world builder (sim/world_road.h).
#include "sim/world_road.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/dataset.h"
#include "tests/sim/world_test_util.h"

namespace janus::sim::worldgen {
namespace {

using Eigen::Vector2d;

struct Built {
  StreetLayout street;
  Scene scene;
};
Built Road(const WorldOptions& o) {
  WorldContext ctx(o);
  RoadBuilder road(ctx);
  StreetFurnitureBuilder furniture(ctx);
  road.BuildTerrain();
  road.BuildRoad();
  road.BuildIntersections(furniture);
  return {ctx.street, std::move(ctx.scene)};
}

Vector2d Centroid(const SceneObject& o) {
  Vector2d c = Vector2d::Zero();
  for (const auto& p : o.polygon) c += p;
  return o.world_from_object.translation.head<2>() + c / o.polygon.size();
}

TEST(WorldRoad, TerrainCoversTheRouteWithAMargin) {
  const Built b = Road(TinyWorld(1));
  const auto terrain = OfType(b.scene, "terrain");
  ASSERT_EQ(terrain.size(), 1u);
  EXPECT_EQ(terrain[0]->class_id, kVegetation);
  EXPECT_EQ(terrain[0]->world_from_object.translation.z(), kTerrainZ);
  Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
  for (const auto& p : terrain[0]->polygon) {
    lo = lo.cwiseMin(p + terrain[0]->world_from_object.translation.head<2>());
    hi = hi.cwiseMax(p + terrain[0]->world_from_object.translation.head<2>());
  }
  for (const auto& r : b.scene.route) {
    EXPECT_GE((r.xy - lo).minCoeff(), 250 - 1e-9);
    EXPECT_GE((hi - r.xy).minCoeff(), 250 - 1e-9);
  }
}

TEST(WorldRoad, RoadSpansTheKerbsAndMarkingsKeepOutOfCrossings) {
  WorldOptions o = TinyWorld(4);
  o.route.length_m = 800;
  o.route.intersection_spacing_m = 120;
  const Built b = Road(o);
  ASSERT_GE(b.street.crossings.size(), 2u);
  const StreetSection& x = b.street.section;
  // The route's road strips: every vertex at |u| = kerb_u.
  int strips = 0;
  for (const SceneObject* r : OfType(b.scene, "road")) {
    if (!r->params.count("strip")) continue;
    ++strips;
    for (const auto& p : r->polygon) {
      const auto rc = ToRoute(b.scene, p + r->world_from_object.translation.head<2>());
      EXPECT_NEAR(std::abs(rc.u), x.kerb_u, 0.02);
    }
  }
  EXPECT_GT(strips, 0);
  // Centre-line dashes (|u| < 0.1) stay 5.5 m beyond every crossing's lanes.
  int dashes = 0;
  for (const SceneObject* m : OfType(b.scene, "lane_marking")) {
    if (m->params.count("arrow")) continue;
    const auto rc = ToRoute(b.scene, Centroid(*m));
    if (std::abs(rc.u) > 0.1) continue;
    ++dashes;
    for (const auto& c : b.street.crossings)
      EXPECT_GE(std::abs(rc.s - c.s), x.lane_width + 5.5 + 1.5 - 0.02);
  }
  EXPECT_GT(dashes, 20);
  // Per crossing: two stop lines and two arrows; zebra stripes both sides.
  const size_t n = b.street.crossings.size();
  EXPECT_EQ(OfType(b.scene, "stop_line").size(), 2 * n);
  size_t arrows = 0;
  for (const SceneObject* m : OfType(b.scene, "lane_marking")) arrows += m->params.count("arrow");
  EXPECT_EQ(arrows, 2 * n);
  EXPECT_EQ(OfType(b.scene, "zebra_stripe").size() % (2 * n), 0u);
  EXPECT_EQ(OfType(b.scene, "traffic_light_pole").size(), 2 * n);
}

TEST(WorldRoad, SameSeedSameRoad) {
  EXPECT_EQ(SceneToJson(Road(TinyWorld(6)).scene), SceneToJson(Road(TinyWorld(6)).scene));
}

}  // namespace
}  // namespace janus::sim::worldgen

// Buildings of the world builder (sim/world_buildings.h), on tiny worlds.
#include "sim/world_buildings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "core/dataset.h"
#include "core/error.h"
#include "sim/world.h"
#include "sim/world_furniture.h"
#include "sim/world_vegetation.h"
#include "tests/sim/world_test_util.h"

namespace janus::sim::worldgen {
namespace {

using Eigen::Vector2d;

// The lots and the ends of a world, built alone (no road, furniture or cars).
Scene BuildingsOnly(const WorldOptions& o) {
  WorldContext ctx(o);
  VegetationBuilder vegetation(ctx);
  StreetFurnitureBuilder furniture(ctx);
  BuildingsBuilder buildings(ctx);
  buildings.BuildLots(vegetation, furniture);
  buildings.BuildEnds();
  return std::move(ctx.scene);
}

Footprint FootprintOf(const SceneObject& b) {
  const Eigen::Matrix3d R = b.world_from_object.rotation.toRotationMatrix();
  return {b.world_from_object.translation.head<2>(), b.size.head<2>() / 2,
          std::atan2(R(1, 0), R(0, 0))};
}

// No building stands on the road, the kerb or (but for 5 cm) the sidewalk of the route:
// every point of every wall, 0.25 m apart, is at least side_u - 0.05 from the centre line.
// The crossing streets are switched off so only the route's corridor counts.
TEST(WorldBuildings, NoWallStandsInTheStreet) {
  for (uint64_t seed : {1, 2, 3}) {
    WorldOptions o = TinyWorld(seed);
    o.route.intersection_spacing_m = 0;
    const Scene s = BuildingsOnly(o);
    const StreetSection x(o.route);
    const auto buildings = OfType(s, "building");
    ASSERT_GT(buildings.size(), 10u) << "seed " << seed;
    double closest = 1e18;
    for (const SceneObject* b : buildings) {
      const auto c = FootprintOf(*b).Corners();
      for (int i = 0; i < 4; ++i) {
        const Vector2d a = c[i], e = c[(i + 1) % 4];
        const int n = static_cast<int>(std::ceil((e - a).norm() / 0.25));
        for (int k = 0; k <= n; ++k) {
          const Vector2d p = a + (e - a) * (static_cast<double>(k) / n);
          const auto rc = ToRoute(s, p);
          if (rc.s <= 0 || rc.s >= s.route.back().distance_m) continue;  // end buildings
          closest = std::min(closest, std::abs(rc.u));
        }
      }
    }
    EXPECT_GE(closest, x.side_u - 0.05 - 1e-6) << "seed " << seed;
  }
}

TEST(WorldBuildings, BuildingsDoNotOverlapEachOther) {
  const Scene s = BuildingsOnly(TinyWorld(4));
  const auto buildings = OfType(s, "building");
  ASSERT_GT(buildings.size(), 10u);
  int overlaps = 0;
  for (size_t i = 0; i < buildings.size(); ++i)
    for (size_t j = i + 1; j < buildings.size(); ++j) {
      Footprint a = FootprintOf(*buildings[i]), b = FootprintOf(*buildings[j]);
      a.half -= Vector2d::Constant(0.01);  // 1 cm tolerance for touching walls
      b.half -= Vector2d::Constant(0.01);
      overlaps += Overlap(a, b);
    }
  EXPECT_EQ(overlaps, 0);
}

TEST(WorldBuildings, CountsAreDeterministicForASeed) {
  const auto counts = [](uint64_t seed) {
    const Scene s = BuildingsOnly(TinyWorld(seed));
    return std::vector<size_t>{OfType(s, "building").size(), OfType(s, "roof").size(),
                               OfType(s, "balcony").size(), OfType(s, "fence").size(),
                               s.objects.size()};
  };
  EXPECT_EQ(counts(9), counts(9));
  EXPECT_NE(counts(9), counts(10));
}

// Each of `values` of the density option `field` is refused by DensityOptions::Check.
void ExpectDensityRefused(double DensityOptions::*field, std::initializer_list<double> values) {
  for (double v : values) {
    WorldOptions bad = TinyWorld(5);
    bad.density.*field = v;
    EXPECT_THROW(bad.density.Check(), InputError) << v;
  }
}

// density.facade_colour_spread scales each facade's colour jitter around its material's base
// colour and nothing else: the same seed gives the same buildings in the same places, the
// default is 1, and 3 spreads the colours exactly 3 times as far from their base colours as 1
// does (the mean relative deviation of a channel from the colour of spread 0, the base colour).
// That spread 1 leaves the colours as they were before the parameter existed was checked
// outside the suite: `./janus paper --scale tiny` gave byte-identical results.sqlite files
// and dataset files before and after it (2026-12-24).
TEST(WorldBuildings, FacadeColourSpreadChangesTheColoursOnly) {
  const auto buildings = [](double spread) {
    WorldOptions o = TinyWorld(5);
    o.density.facade_colour_spread = spread;
    const Scene s = BuildingsOnly(o);
    std::vector<SceneObject> out;
    for (const SceneObject* b : OfType(s, "building")) out.push_back(*b);
    return out;
  };
  const std::vector<SceneObject> base = buildings(1), wide = buildings(3);
  WorldOptions defaults = TinyWorld(5);
  ASSERT_EQ(defaults.density.facade_colour_spread, 1);
  ASSERT_GT(base.size(), 10u);
  ASSERT_EQ(wide.size(), base.size());
  // The spread's mean relative deviation from the colour the building's colour was jittered
  // from, estimated as the colour of spread 0 (the base colour itself: Jitter(c, 0) = c).
  const std::vector<SceneObject> flat = buildings(0);
  ASSERT_EQ(flat.size(), base.size());
  double dev1 = 0, dev3 = 0;
  int n = 0;
  for (size_t i = 0; i < base.size(); ++i) {
    EXPECT_EQ(wide[i].world_from_object.translation, base[i].world_from_object.translation) << i;
    EXPECT_EQ(wide[i].size, base[i].size) << i;
    EXPECT_EQ(wide[i].material, base[i].material) << i;
    for (int c = 0; c < 3; ++c) {
      const double b0 = flat[i].color[c];
      if (b0 <= 0 || wide[i].color[c] <= 0 || wide[i].color[c] >= 1) continue;  // Clamped.
      dev1 += std::abs(base[i].color[c] / b0 - 1);
      dev3 += std::abs(wide[i].color[c] / b0 - 1);
      ++n;
    }
  }
  ASSERT_GT(n, 20);
  EXPECT_NEAR(dev3 / dev1, 3.0, 1e-6) << n << " channels";
  ExpectDensityRefused(&DensityOptions::facade_colour_spread, {-1, 9});
}

// density.shop_sign_probability: with 0 (the default) the world is what it was; with p > 0
// the whole world up to the signs is object for object the same, and the signs come after:
// two boxes each (a band and a block on it), both building class and part of a street-front
// building, on its street facade above the awnings, of saturated colours, lit at night. With
// 1 every street-front building has one; with 0.5 about half of them do.
TEST(WorldBuildings, ShopSignsAreAddedAfterEverythingElseOnStreetFacades) {
  auto world = [](double p) {
    WorldOptions o = TinyWorld(5);
    o.density.shop_sign_probability = p;
    return GenerateWorld(o);
  };
  ASSERT_EQ(TinyWorld(5).density.shop_sign_probability, 0);
  const Scene none = world(0), all = world(1), half = world(0.5);
  ASSERT_GT(all.objects.size(), none.objects.size());
  for (size_t i = 0; i < none.objects.size(); ++i) {
    const SceneObject &a = none.objects[i], &b = all.objects[i];
    ASSERT_EQ(a.type, b.type) << i;
    EXPECT_EQ(a.world_from_object.translation, b.world_from_object.translation) << i;
    EXPECT_EQ(a.size, b.size) << i;
    EXPECT_EQ(a.color, b.color) << i;
    EXPECT_EQ(a.texture_seed, b.texture_seed) << i;
    EXPECT_EQ(a.instance_id, b.instance_id) << i;
  }
  std::map<int, const SceneObject*> buildings;
  for (const SceneObject& o : none.objects)
    if (o.type == "building" && o.params.count("backdrop") == 0) buildings[o.instance_id] = &o;
  std::map<int, int> signs_per_building;
  for (size_t i = none.objects.size(); i < all.objects.size(); ++i) {
    const SceneObject& s = all.objects[i];
    ASSERT_EQ(s.type, "shop_sign") << i;
    EXPECT_EQ(s.class_id, kBuilding);
    EXPECT_EQ(s.params.at("emissive_night"), 1);
    const int part = static_cast<int>(s.params.at("part_of"));
    ASSERT_EQ(buildings.count(part), 1u) << "a sign on a street-front building, got part " << part;
    ++signs_per_building[part];
    // In the building's frame: on its street facade (+y, half its depth out), 2 to 20 cm
    // proud, within its width, its bottom above the awnings (2.9 m), its top below 4.7 m.
    const SceneObject& b = *buildings[part];
    const Eigen::Vector3d local = b.world_from_object.rotation.inverse() *
                                  (s.world_from_object.translation - b.world_from_object.translation);
    const double front = local.y() - 0.5 * b.size.y();
    EXPECT_GT(front - 0.5 * s.size.y(), 0.0) << i;
    EXPECT_LT(front + 0.5 * s.size.y(), 0.21) << i;
    EXPECT_LE(std::abs(local.x()) + 0.5 * s.size.x(), 0.5 * b.size.x() + 1e-9) << i;
    const double bottom = s.world_from_object.translation.z() - 0.5 * s.size.z();
    EXPECT_GT(bottom, 2.9) << i;
    EXPECT_LT(bottom + s.size.z(), 4.7) << i;
    // Saturated: the largest channel at least 1.5 times the smallest.
    EXPECT_GE(s.color.maxCoeff(), 1.5 * s.color.minCoeff()) << i;
  }
  ASSERT_GT(buildings.size(), 10u);
  EXPECT_EQ(signs_per_building.size(), buildings.size());
  for (const auto& [part, n] : signs_per_building) EXPECT_EQ(n, 2) << part;
  const size_t half_signs = (half.objects.size() - none.objects.size()) / 2;
  EXPECT_GT(half_signs, buildings.size() / 4);
  EXPECT_LT(half_signs, 3 * buildings.size() / 4);
  ExpectDensityRefused(&DensityOptions::shop_sign_probability, {-0.1, 1.1});
}

TEST(WorldBuildings, PartsBelongToTheirBuilding) {
  const Scene s = BuildingsOnly(TinyWorld(5));
  std::map<int, const SceneObject*> by_id;
  for (const auto& o : s.objects) by_id[o.instance_id] = &o;
  int parts = 0;
  for (const char* type : {"roof", "rooftop", "balcony", "awning"})
    for (const SceneObject* p : OfType(s, type)) {
      const SceneObject* b = by_id.at(static_cast<int>(p->params.at("part_of")));
      EXPECT_EQ(b->type, "building") << type;
      EXPECT_LT(b->instance_id, p->instance_id);
      ++parts;
    }
  EXPECT_GT(parts, 0);
  for (const SceneObject* b : OfType(s, "building")) {
    EXPECT_GE(b->params.at("floors"), 1);
    EXPECT_NEAR(b->params.at("floors") * b->params.at("floor_height_m"), b->size.z(), 1e-9);
    EXPECT_EQ(b->class_id, kBuilding);
  }
}

TEST(WorldBuildings, UrbanityIsAWaveInTheUnitInterval) {
  WorldOptions o = TinyWorld(1);
  WorldContext ctx(o);
  const BuildingsBuilder wave(ctx);
  double lo = 1, hi = 0;
  for (double s = 0; s < 3000; s += 5) {
    lo = std::min(lo, wave.Urbanity(s));
    hi = std::max(hi, wave.Urbanity(s));
  }
  EXPECT_GE(lo, 0);
  EXPECT_LE(hi, 1);
  EXPECT_GT(hi - lo, 0.5);  // the route really passes centres and suburbs
  o.density.neighbourhood_scale_m = 0;
  WorldContext flat_ctx(o);
  EXPECT_EQ(BuildingsBuilder(flat_ctx).Urbanity(123), 0.5);
}

TEST(WorldBuildings, ABuildingTakesItsGroundAndShrinksToFit) {
  WorldOptions o = TinyWorld(2);
  o.route.intersection_spacing_m = 0;
  WorldContext ctx(o);
  BuildingsBuilder buildings(ctx);
  const StreetSection x(o.route);
  // Behind the left sidewalk at the start of the route (heading east: left is +y).
  const Vector2d front(40, x.side_u), out(0, 1);
  ASSERT_TRUE(buildings.Building(front, out, 12, 10, 9, 0, false));
  const SceneObject& first = ctx.scene.objects.front();
  EXPECT_EQ(first.type, "building");
  EXPECT_NEAR(first.size.x(), 12, 1e-12);
  EXPECT_NEAR(first.world_from_object.translation.y(), x.side_u + 5, 1e-9);
  const size_t n = ctx.scene.objects.size();
  EXPECT_FALSE(buildings.Building(front, out, 12, 10, 9, 0, false));  // the ground is taken
  EXPECT_EQ(ctx.scene.objects.size(), n);
  // 20 m wide with its centre 15 m on would overlap it by 1 m: placed shrunk to 16 m
  // wide (x 0.8) and 7.5 m deep (x 0.75).
  ASSERT_TRUE(buildings.Building(front + Vector2d(15, 0), out, 20, 10, 9, 0, false));
  EXPECT_NEAR(ctx.scene.objects[n].size.x(), 16, 1e-9);
  EXPECT_NEAR(ctx.scene.objects[n].size.y(), 7.5, 1e-9);
}

}  // namespace
}  // namespace janus::sim::worldgen

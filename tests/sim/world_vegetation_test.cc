// Vegetation of the world builder (sim/world_vegetation.h): trees and hedges.
#include "sim/world_vegetation.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "core/dataset.h"
#include "tests/sim/world_test_util.h"

namespace janus::sim::worldgen {
namespace {

using Eigen::Vector2d;

// Far from the street (the bare world's route starts at the origin heading east).
const Vector2d kYard(40, 60);

TEST(WorldVegetation, EachSpeciesHasItsShapeAndSize) {
  // species: trunk radius at size 1, crown shape, branches, lobes.
  struct Expect {
    int species;
    double trunk_r;
    Shape crown;
    size_t branches;
    bool lobes;
  };
  const Expect kExpect[] = {{0, 0.2, Shape::kEllipsoid, 3, true},
                            {1, 0.14, Shape::kEllipsoid, 3, false},
                            {2, 0.16, Shape::kCone, 0, false},
                            {3, 0.25, Shape::kEllipsoid, 3, true},
                            {4, 0.11, Shape::kEllipsoid, 3, false}};
  for (const Expect& e : kExpect) {
    const WorldOptions o = BareWorld(1);
    WorldContext ctx(o);
    VegetationBuilder vegetation(ctx);
    vegetation.Tree(kYard, 0.15, e.species, 1.0);
    const Scene& s = ctx.scene;
    const auto trunks = OfType(s, "tree_trunk");
    ASSERT_EQ(trunks.size(), 1u);
    const SceneObject& trunk = *trunks[0];
    // size = scale * U(0.8, 1.25).
    EXPECT_GE(trunk.size.x(), 0.8 * e.trunk_r - 1e-12) << "species " << e.species;
    EXPECT_LE(trunk.size.x(), 1.25 * e.trunk_r + 1e-12) << "species " << e.species;
    EXPECT_NEAR(trunk.world_from_object.translation.z(), 0.15, 1e-12);
    EXPECT_EQ(OfType(s, "tree_branch").size(), e.branches);
    const auto crowns = OfType(s, "tree_canopy");
    ASSERT_GE(crowns.size(), 1u);
    EXPECT_EQ(crowns[0]->shape, e.crown);
    if (e.lobes) {
      EXPECT_GE(crowns.size(), 3u);
      EXPECT_LE(crowns.size(), 4u);
    } else {
      EXPECT_EQ(crowns.size(), 1u);
    }
    for (const auto& part : s.objects) {
      EXPECT_EQ(part.class_id, kVegetation);
      EXPECT_EQ(part.params.at("part_of"), trunk.instance_id);
      EXPECT_EQ(part.params.at("species"), e.species);
      // Every part stands within a few metres of the trunk.
      EXPECT_LT((part.world_from_object.translation.head<2>() - kYard).norm(), 6.0);
    }
    EXPECT_EQ(crowns[0]->params.at("season_dependent"), e.species != 2);
  }
}

TEST(WorldVegetation, RandomSpeciesIsDrawnAndDeterministic) {
  std::vector<int> species;
  for (int run = 0; run < 2; ++run) {
    WorldContext ctx(BareWorld(3));
    VegetationBuilder vegetation(ctx);
    for (int k = 0; k < 40; ++k) vegetation.Tree(kYard + Vector2d(10 * k, 0), 0, -1, 1.0);
    std::vector<int> drawn;
    for (const SceneObject* t : OfType(ctx.scene, "tree_trunk"))
      drawn.push_back(static_cast<int>(t->params.at("species")));
    if (run == 0) species = drawn;
    EXPECT_EQ(drawn, species);
  }
  ASSERT_EQ(species.size(), 40u);
  for (int k = 0; k <= 4; ++k)
    EXPECT_NE(std::find(species.begin(), species.end(), k), species.end()) << "species " << k;
}

TEST(WorldVegetation, HedgesStayOutOfTheStreet) {
  const WorldOptions o = BareWorld(2);
  WorldContext ctx(o);
  VegetationBuilder vegetation(ctx);
  const StreetSection x(o.route);
  // A 10 m yard at the back of the left sidewalk: the hedge is 0.2 m behind the line.
  EXPECT_TRUE(vegetation.Hedge(Vector2d(40, x.side_u), Vector2d(0, 1), 0, 10, 6));
  const auto hedges = OfType(ctx.scene, "hedge");
  ASSERT_EQ(hedges.size(), 1u);
  EXPECT_NEAR(hedges[0]->size.x(), 9.4, 1e-12);
  EXPECT_NEAR(hedges[0]->size.y(), 0.9, 1e-12);
  EXPECT_NEAR(hedges[0]->world_from_object.translation.y(), x.side_u + 0.2 + 0.45, 1e-12);
  // The same yard on the sidewalk itself: refused, nothing drawn or added.
  const size_t n = ctx.scene.objects.size();
  EXPECT_FALSE(vegetation.Hedge(Vector2d(60, x.side_u - 1), Vector2d(0, 1), 0, 10, 6));
  EXPECT_EQ(ctx.scene.objects.size(), n);
}

}  // namespace
}  // namespace janus::sim::worldgen

// The spatial index of the world builder (sim/world_space.h).
#include "sim/world_space.h"

#include <gtest/gtest.h>

#include <cmath>

namespace janus::sim::worldgen {
namespace {

using Eigen::Vector2d;

TEST(WorldSpace, FootprintCornersFollowTheYaw) {
  const Footprint f{Vector2d(1, 2), Vector2d(2, 1), M_PI / 2};
  const auto c = f.Corners();
  // Local x points north: the first corner (+x, +y) is north-west of the centre.
  EXPECT_NEAR(c[0].x(), 0, 1e-12);
  EXPECT_NEAR(c[0].y(), 4, 1e-12);
  EXPECT_NEAR(c[2].x(), 2, 1e-12);
  EXPECT_NEAR(c[2].y(), 0, 1e-12);
}

TEST(WorldSpace, OverlapSeparatesTouchingAndRotatedRectangles) {
  const Footprint a{Vector2d(0, 0), Vector2d(1, 1), 0};
  EXPECT_TRUE(Overlap(a, {Vector2d(1.9, 0), Vector2d(1, 1), 0}));
  EXPECT_FALSE(Overlap(a, {Vector2d(2.0, 0), Vector2d(1, 1), 0}));  // touching
  EXPECT_FALSE(Overlap(a, {Vector2d(0, 2.5), Vector2d(1, 1), 0}));
  // A diamond (a square rotated 45 degrees) off a's corner: the bounding boxes overlap,
  // the shapes do not; moved in, its tip is 0.57 m inside a.
  const double r = std::sqrt(2.0);
  EXPECT_FALSE(Overlap(a, {Vector2d(1 + r * 0.95, 1 + r * 0.95), Vector2d(1, 1), M_PI / 4}));
  EXPECT_TRUE(Overlap(a, {Vector2d(1 + r * 0.6, 0), Vector2d(1, 1), M_PI / 4}));
}

TEST(WorldSpace, PointSegmentDistance) {
  EXPECT_NEAR(PointSegmentDistance({5, 3}, {0, 0}, {10, 0}), 3, 1e-12);
  EXPECT_NEAR(PointSegmentDistance({13, 4}, {0, 0}, {10, 0}), 5, 1e-12);
  EXPECT_NEAR(PointSegmentDistance({1, 1}, {0, 0}, {0, 0}), std::sqrt(2.0), 1e-12);
}

TEST(WorldSpace, GridVisitsTheItemsOfTheTouchedCells) {
  Grid g(10);
  g.Insert({0, 0}, {5, 5}, 1);
  g.Insert({25, 25}, {45, 28}, 2);
  int n1 = 0, n2 = 0;
  g.Visit({-1, -1}, {1, 1}, [&](int i) {
    ++(i == 1 ? n1 : n2);
    return true;
  });
  EXPECT_EQ(n1, 1);
  EXPECT_EQ(n2, 0);
  n1 = n2 = 0;
  g.Visit({0, 0}, {50, 50}, [&](int i) {
    ++(i == 1 ? n1 : n2);
    return true;
  });
  EXPECT_EQ(n1, 1);
  EXPECT_EQ(n2, 3);  // item 2 spans cells x = 2, 3, 4
  int visits = 0;
  g.Visit({0, 0}, {50, 50}, [&](int) { return ++visits < 2; });  // stops when f is false
  EXPECT_EQ(visits, 2);
}

TEST(WorldSpace, CorridorsAndFootprintsBlockPlacements) {
  SpaceIndex space;
  space.AddCorridor({0, 0}, {100, 0}, 5);
  EXPECT_FALSE(space.Clear({50, 4.9}));
  EXPECT_TRUE(space.Clear({50, 5.1}));
  EXPECT_FALSE(space.Clear({50, 5.5}, /*margin=*/1));
  EXPECT_TRUE(space.Clear({50, 5.5}, /*margin=*/-0.6));
  EXPECT_TRUE(space.Clear({106, 0}));                          // beyond the segment's end cap
  const Footprint house{Vector2d(50, 10), Vector2d(4, 4), 0};  // 1 m off the corridor
  EXPECT_TRUE(space.FootprintFree(house));
  EXPECT_FALSE(space.FootprintFree(house, /*corridor_margin=*/1.5));
  space.AddFootprint(house);
  EXPECT_FALSE(space.FootprintFree({Vector2d(57, 10), Vector2d(4, 4), 0}));
  EXPECT_TRUE(space.FootprintFree({Vector2d(58, 10), Vector2d(4, 4), 0}));  // touching
  EXPECT_FALSE(space.FootprintFree({Vector2d(50, 6), Vector2d(1, 2), 0}));  // into the road
}

}  // namespace
}  // namespace janus::sim::worldgen

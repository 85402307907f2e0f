// The route and street layout of the world builder (sim/world_route.h).
#include "sim/world_route.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/sim/world_test_util.h"

namespace janus::sim::worldgen {
namespace {

TEST(WorldRoute, StraightThenQuarterCircleEndsWhereGeometrySays) {
  RouteGeometry g;
  g.Add(10, 0);
  g.Add(5 * kPi, 1.0 / 10);  // a quarter circle of radius 10 to the left
  EXPECT_NEAR(g.Length(), 10 + 5 * kPi, 1e-12);
  const Frame2 mid = g.At(5);
  EXPECT_NEAR(mid.p.x(), 5, 1e-12);
  EXPECT_NEAR(mid.p.y(), 0, 1e-12);
  const Frame2 end = g.At(g.Length());
  EXPECT_NEAR(end.p.x(), 20, 1e-9);
  EXPECT_NEAR(end.p.y(), 10, 1e-9);
  EXPECT_NEAR(end.h, kPi / 2, 1e-12);
  // Lateral offsets: left of the straight is +y; the arc's centre is (10, 10).
  EXPECT_NEAR(g.Offset(5, 2).y(), 2, 1e-12);
  EXPECT_NEAR((g.Offset(10 + 2.5 * kPi, 4) - Eigen::Vector2d(10, 10)).norm(), 6, 1e-9);
  EXPECT_TRUE(g.IsStraight(0, 10));
  EXPECT_FALSE(g.IsStraight(9, 11));
  EXPECT_EQ(g.IndexAt(9.99), 0);
  EXPECT_EQ(g.IndexAt(10), 1);
  // Pieces split at the segment boundary and by the piece lengths.
  const auto pieces = g.Pieces(0, g.Length(), 4, 2);
  ASSERT_EQ(pieces.size(), 3u + 8u);  // ceil(10 / 4) + ceil(15.7 / 2)
  EXPECT_NEAR(pieces[2].second, 10, 1e-12);
}

TEST(WorldRoute, IntervalsComplementAndIntersect) {
  const std::vector<Interval> blocked = {{30, 40}, {5, 10}, {38, 45}};
  const auto free = Complement(0, 50, blocked);
  ASSERT_EQ(free.size(), 3u);
  EXPECT_EQ(free[0], Interval(0, 5));
  EXPECT_EQ(free[1], Interval(10, 30));
  EXPECT_EQ(free[2], Interval(45, 50));
  EXPECT_TRUE(Complement(0, 10, {{0.02, 10}}).empty());  // 2 cm piece dropped
  double skip = 0;
  EXPECT_TRUE(Intersects(9, 12, blocked, &skip));
  EXPECT_EQ(skip, 10);
  EXPECT_FALSE(Intersects(10, 30, blocked));  // touching is no overlap
}

TEST(WorldRoute, PlannedStreetHasTheBuiltLengthAndKeepsItsBounds) {
  for (uint64_t seed : {1, 2, 3, 4, 5}) {
    RouteOptions r;
    r.length_m = 1000;
    Rng rng(seed);
    const StreetLayout street = PlanStreet(r, rng);
    EXPECT_EQ(street.total_m, r.length_m + 2 * r.end_margin_m);
    EXPECT_GE(street.route.Length(), street.total_m);
    const auto& segs = street.route.segments();
    ASSERT_FALSE(segs.empty());
    EXPECT_EQ(segs[0].curvature, 0);
    EXPECT_GE(segs[0].length, r.end_margin_m + 20);  // the first straight covers the margin
    for (const Segment& g : segs) {
      EXPECT_LE(std::abs(g.h0), r.max_heading_deg * kPi / 180 + 1e-9);
      if (g.curvature == 0) {
        EXPECT_GE(g.length, r.min_straight_m);
        EXPECT_LE(g.length, r.max_straight_m);
      } else {
        EXPECT_GE(1 / std::abs(g.curvature), r.min_curve_radius_m);
        EXPECT_LE(1 / std::abs(g.curvature), r.max_curve_radius_m);
      }
    }
    // Crossings: on straights, clear of both ends of their segment, in order.
    const double need = r.lane_width_m + kKerbWidth + r.sidewalk_width_m + 12;
    double last = -1;
    for (const Crossing& c : street.crossings) {
      const Segment& g = segs[street.route.IndexAt(c.s)];
      EXPECT_EQ(g.curvature, 0) << "seed " << seed << " s " << c.s;
      EXPECT_GE(c.s, g.s0 + need - 1e-9);
      EXPECT_LE(c.s, g.s0 + g.length - need + 1e-9);
      EXPECT_GT(c.s, last);
      EXPECT_TRUE(c.sides >= 0 && c.sides <= 2);
      last = c.s;
    }
  }
}

TEST(WorldRoute, SameSeedSameStreetOtherSeedOtherStreet) {
  RouteOptions r;
  auto plan = [&](uint64_t seed) {
    Rng rng(seed);
    return PlanStreet(r, rng);
  };
  const StreetLayout a = plan(7), b = plan(7), c = plan(8);
  ASSERT_EQ(a.route.segments().size(), b.route.segments().size());
  for (size_t i = 0; i < a.route.segments().size(); ++i) {
    EXPECT_EQ(a.route.segments()[i].length, b.route.segments()[i].length);
    EXPECT_EQ(a.route.segments()[i].curvature, b.route.segments()[i].curvature);
  }
  ASSERT_EQ(a.crossings.size(), b.crossings.size());
  for (size_t i = 0; i < a.crossings.size(); ++i) EXPECT_EQ(a.crossings[i].s, b.crossings[i].s);
  EXPECT_GT((a.route.At(a.total_m).p - c.route.At(c.total_m).p).norm(), 1.0);
}

TEST(WorldRoute, SampledRouteIsDenseAndMatchesTheGeometry) {
  RouteOptions r;
  r.length_m = 300;
  Rng rng(3);
  const StreetLayout street = PlanStreet(r, rng);
  const auto points = SampleRoute(street);
  ASSERT_EQ(points.size(), static_cast<size_t>(std::ceil(street.total_m)) + 1);
  EXPECT_EQ(points.front().distance_m, 0);
  EXPECT_NEAR(points.back().distance_m, street.total_m, 1e-9);
  for (size_t i = 1; i < points.size(); ++i) {
    EXPECT_LE(points[i].distance_m - points[i - 1].distance_m, 1.0 + 1e-12);
    EXPECT_NEAR((points[i].xy - street.route.At(points[i].distance_m).p).norm(), 0, 1e-12);
    EXPECT_LE(std::abs(points[i].heading), kPi + 1e-12);
  }
}

TEST(WorldRoute, SectionAndZonesFollowTheOptions) {
  RouteOptions r;
  const StreetSection x(r);
  EXPECT_EQ(x.kerb_u, r.lane_width_m + r.parking_lane_width_m);
  EXPECT_NEAR(x.side_u, x.kerb_u + kKerbWidth + r.sidewalk_width_m, 1e-12);
  StreetLayout street(r);
  street.crossings = {{100, 0}, {200, 1}, {300, 2}};
  EXPECT_EQ(street.CrossingZones(5, 1).size(), 3u);
  EXPECT_EQ(street.CrossingZones(5, 1)[1], Interval(194, 206));
  const auto left = street.ArmZones(+1, 5, 0), right = street.ArmZones(-1, 5, 0);
  ASSERT_EQ(left.size(), 2u);
  ASSERT_EQ(right.size(), 2u);
  EXPECT_EQ(left[1].first, 195);
  EXPECT_EQ(right[1].first, 295);
}

}  // namespace
}  // namespace janus::sim::worldgen

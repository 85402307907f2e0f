// The ground and the road surface of the procedural world (sim/world_road.h).
#include "sim/world_road.h"

#include <algorithm>

#include "core/dataset.h"

namespace janus::sim::worldgen {

using Eigen::Vector2d;
using Eigen::Vector3d;

void RoadBuilder::BuildTerrain() {
  Vector2d lo = scene_.route.front().xy, hi = lo;
  for (const auto& p : scene_.route) {
    lo = lo.cwiseMin(p.xy);
    hi = hi.cwiseMax(p.xy);
  }
  const double m = 250;
  SceneObject& o = Polygon("terrain", kVegetation,
                           {{lo.x() - m, lo.y() - m},
                            {hi.x() + m, lo.y() - m},
                            {hi.x() + m, hi.y() + m},
                            {lo.x() - m, hi.y() + m}},
                           kTerrainZ, "grass", Rgb(0.25, 0.42, 0.15), 3.0);
  o.params["season_dependent"] = 1;
}

void RoadBuilder::BuildRoad() {
  const Vector3d asphalt = Rgb(0.22, 0.22, 0.23);
  const Vector3d paint = Rgb(0.92, 0.92, 0.88);
  const Vector3d concrete = Rgb(0.62, 0.61, 0.58);
  const Vector3d paving = Jitter(rng_, Rgb(0.58, 0.55, 0.52), 0.1);
  RouteStrip("road", kRoad, 0, total_, -kerb_u_, kerb_u_, 0, "asphalt", asphalt, 4.0);
  // Centre line: dashes of 3 m every 9 m, interrupted at crossings.
  const auto centre_free = Complement(0, total_, street_.CrossingZones(W_, 5.5));
  for (const auto& [a, b] : centre_free) {
    for (double s = a + 1; s + 3 <= b; s += 9)
      RouteStrip("lane_marking", kLaneMarking, s, s + 3, -0.06, 0.06, kMarkingZ, "paint", paint,
                 1.0);
  }
  // Edge lines between lanes and parking lanes.
  for (const auto& [a, b] : Complement(0, total_, street_.CrossingZones(W_, 4.6))) {
    RouteStrip("lane_marking", kLaneMarking, a, b, -W_ - 0.06, -W_ + 0.06, kMarkingZ, "paint",
               paint, 1.0, 25);
    RouteStrip("lane_marking", kLaneMarking, a, b, W_ - 0.06, W_ + 0.06, kMarkingZ, "paint", paint,
               1.0, 25);
  }
  // Manhole covers and drain grates in the lanes and along the kerbs.
  for (double s = rng_.Uniform(5, 30); s < total_; s += rng_.Uniform(15, 45)) {
    if (Intersects(s - 1, s + 1, street_.CrossingZones(W_, 6.0))) continue;
    const bool grate = rng_.Bernoulli(0.4);
    const int side = rng_.Bernoulli(0.5) ? 1 : -1;
    const double u = grate ? side * (kerb_u_ - 0.35) : side * rng_.Uniform(0.9, 2.6);
    const Frame2 f = route_.At(s);
    const Vector2d c = route_.Offset(s, u);
    std::vector<Vector2d> pts;
    if (grate) {
      for (const auto& q :
           {Vector2d(-0.5, -0.25), Vector2d(0.5, -0.25), Vector2d(0.5, 0.25), Vector2d(-0.5, 0.25)})
        pts.push_back(c + q.x() * Dir(f.h) + q.y() * LeftOf(f.h));
    } else {
      for (int k = 0; k < 16; ++k) pts.push_back(c + 0.35 * Dir(2 * kPi * k / 16));
    }
    SceneObject& m = Polygon(grate ? "drain_grate" : "manhole", kRoad, pts, 0.006, "metal",
                             Rgb(0.16, 0.16, 0.16), 0.5);
    m.params["part_of"] = m.instance_id;
  }
  // Kerbs and sidewalks, interrupted where a crossing street's arm joins.
  for (int side : {+1, -1}) {
    const double k0 = side * kerb_u_, k1 = side * (kerb_u_ + kKerbWidth);
    const double w0 = side * (kerb_u_ + kKerbWidth), w1 = side * side_u_;
    for (const auto& [a, b] : Complement(0, total_, street_.ArmZones(side, W_ + kKerbWidth, 0))) {
      RouteBoxes("kerb", kSidewalk, a, b, std::min(k0, k1), std::max(k0, k1), kerb_h_, "concrete",
                 concrete);
      RouteStrip("sidewalk", kSidewalk, a, b, std::min(w0, w1), std::max(w0, w1), kerb_h_, "paving",
                 paving, 1.5);
    }
  }
}

void RoadBuilder::BuildIntersections(StreetFurnitureBuilder& furniture) {
  const RouteOptions& r = o_.route;
  const Vector3d asphalt = Rgb(0.22, 0.22, 0.23);
  const Vector3d paint = Rgb(0.92, 0.92, 0.88);
  const Vector3d concrete = Rgb(0.62, 0.61, 0.58);
  const Vector3d paving = Rgb(0.58, 0.55, 0.52);
  const double L = r.cross_street_length_m;
  for (const auto& c : street_.crossings) {
    const double s = c.s;
    for (int side : {+1, -1}) {
      if (!c.HasArm(side)) continue;
      auto lat = [&](double u0, double u1, double* lo, double* hi) {
        *lo = std::min(side * u0, side * u1);
        *hi = std::max(side * u0, side * u1);
      };
      double lo, hi;
      // Arm road from the main kerb line outward.
      lat(kerb_u_, side_u_ + L, &lo, &hi);
      RouteRect("road", kRoad, s - W_, s + W_, lo, hi, 0, "asphalt", asphalt, 4.0);
      // Arm kerbs (along both sides of the arm, from the main kerb line).
      for (double e : {-1.0, 1.0}) {
        const double a = e < 0 ? s - W_ - kKerbWidth : s + W_;
        lat(kerb_u_, side_u_ + L, &lo, &hi);
        const Vector2d p0 = route_.Offset(a + kKerbWidth / 2, lo),
                       p1 = route_.Offset(a + kKerbWidth / 2, hi);
        const Vector2d d = p1 - p0;
        Box("kerb", kSidewalk, 0.5 * (p0 + p1), 0, std::atan2(d.y(), d.x()),
            Vector3d(d.norm(), kKerbWidth, kerb_h_), "concrete", concrete);
        // Arm sidewalk beyond the main sidewalk.
        const double b0 = e < 0 ? s - W_ - kKerbWidth - S_ : s + W_ + kKerbWidth;
        lat(side_u_, side_u_ + L, &lo, &hi);
        RouteRect("sidewalk", kSidewalk, b0, b0 + S_, lo, hi, kerb_h_, "paving", paving, 1.5);
      }
      // Arm centre line.
      for (double u = side_u_ + 2; u + 3 <= side_u_ + L; u += 9) {
        lat(u, u + 3, &lo, &hi);
        RouteRect("lane_marking", kLaneMarking, s - 0.06, s + 0.06, lo, hi, kMarkingZ, "paint",
                  paint, 1.0);
      }
    }
    // Zebra crossings and stop lines on the route both sides of the crossing.
    for (double e : {-1.0, 1.0}) {
      const double z0 = e < 0 ? s - W_ - 4.0 : s + W_ + 1.0;
      for (double u = -kerb_u_ + 0.4; u + 0.5 <= kerb_u_ - 0.3; u += 1.0)
        RouteRect("zebra_stripe", kLaneMarking, z0, z0 + 3.0, u, u + 0.5, kMarkingZ, "paint", paint,
                  1.0);
    }
    RouteRect("stop_line", kLaneMarking, s - W_ - 5.0, s - W_ - 4.6, -W_, 0, kMarkingZ, "paint",
              paint, 1.0);
    RouteRect("stop_line", kLaneMarking, s + W_ + 4.6, s + W_ + 5.0, 0, W_, kMarkingZ, "paint",
              paint, 1.0);
    // Lane arrows before the stop lines, bollards at the corners of every arm.
    LaneArrow(s - W_ - 13.0, -1);
    LaneArrow(s + W_ + 13.0, +1);
    for (int side : {+1, -1}) {
      if (!c.HasArm(side)) continue;
      for (double e : {-1.0, 1.0})
        for (double k : {0.6, 1.8})
          furniture.Bollard(
              route_.Offset(s + e * (W_ + kKerbWidth + k), side * (kerb_u_ + kKerbWidth + 0.35)));
    }
    // Traffic lights for both directions of the route.
    const int state = rng_.UniformInt(0, 2);
    furniture.TrafficLight(s - W_ - kKerbWidth - S_ - 0.8, -1, state);
    furniture.TrafficLight(s + W_ + kKerbWidth + S_ + 0.8, +1, 2 - state);
  }
}

void RoadBuilder::LaneArrow(double s, int side) {
  const double dir = side < 0 ? 1 : -1;  // along the route for the forward lane
  const double uc = side * W_ / 2;
  // (along, lateral) outline of an arrow 5 m long, tip at 0, pointing +along.
  const std::vector<Vector2d> shape = {{0, 0},      {-1.6, 0.45},  {-1.6, 0.15}, {-5, 0.15},
                                       {-5, -0.15}, {-1.6, -0.15}, {-1.6, -0.45}};
  std::vector<Vector2d> pts;
  for (const auto& q : shape) pts.push_back(route_.Offset(s + dir * q.x(), uc + dir * q.y()));
  Polygon("lane_marking", kLaneMarking, pts, kMarkingZ, "paint", Rgb(0.92, 0.92, 0.88), 1.0)
      .params["arrow"] = 1;
}

}  // namespace janus::sim::worldgen

// The route and the street layout of the procedural world (sim/world_route.h).
#include "sim/world_route.h"

#include <algorithm>

namespace janus::sim::worldgen {

using Eigen::Vector2d;

void RouteGeometry::Add(double length, double curvature) {
  Segment s;
  if (!segs_.empty()) {
    const Segment& b = segs_.back();
    const Frame2 e = EvalSeg(b, b.length);
    s.s0 = b.s0 + b.length;
    s.p0 = e.p;
    s.h0 = e.h;
  }
  s.length = length;
  s.curvature = curvature;
  segs_.push_back(s);
}

int RouteGeometry::IndexAt(double s) const {
  int i = 0;
  while (i + 1 < static_cast<int>(segs_.size()) && s >= segs_[i + 1].s0) ++i;
  return i;
}

Frame2 RouteGeometry::At(double s) const {
  const Segment& g = segs_[IndexAt(s)];
  return EvalSeg(g, std::clamp(s - g.s0, 0.0, g.length));
}

Vector2d RouteGeometry::Offset(double s, double u) const {
  const Frame2 f = At(s);
  return f.p + u * LeftOf(f.h);
}

std::vector<std::pair<double, double>> RouteGeometry::Pieces(double a, double b,
                                                             double max_straight,
                                                             double max_curved) const {
  std::vector<std::pair<double, double>> out;
  for (const Segment& g : segs_) {
    const double lo = std::max(a, g.s0), hi = std::min(b, g.s0 + g.length);
    if (hi - lo < 1e-6) continue;
    const double max_len = g.curvature == 0 ? max_straight : max_curved;
    const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / max_len - 1e-9)));
    for (int i = 0; i < n; ++i)
      out.emplace_back(lo + (hi - lo) * i / n, lo + (hi - lo) * (i + 1) / n);
  }
  return out;
}

bool RouteGeometry::IsStraight(double a, double b) const {
  for (const Segment& g : segs_)
    if (g.s0 < b && g.s0 + g.length > a && g.curvature != 0) return false;
  return true;
}

Frame2 RouteGeometry::EvalSeg(const Segment& g, double ds) {
  if (g.curvature == 0) return {g.p0 + ds * Dir(g.h0), g.h0};
  const double h = g.h0 + g.curvature * ds;
  const Vector2d p = g.p0 + (1.0 / g.curvature) * Vector2d(std::sin(h) - std::sin(g.h0),
                                                           -(std::cos(h) - std::cos(g.h0)));
  return {p, h};
}

bool Intersects(double a, double b, const std::vector<Interval>& blocked, double* skip_to) {
  for (const auto& [lo, hi] : blocked)
    if (a < hi && b > lo) {
      if (skip_to) *skip_to = hi;
      return true;
    }
  return false;
}

std::vector<Interval> Complement(double a, double b, std::vector<Interval> blocked) {
  std::sort(blocked.begin(), blocked.end());
  std::vector<Interval> out;
  double cur = a;
  for (const auto& [lo, hi] : blocked) {
    if (hi <= cur) continue;
    if (lo > cur) out.emplace_back(cur, std::min(lo, b));
    cur = std::max(cur, hi);
    if (cur >= b) break;
  }
  if (cur < b) out.emplace_back(cur, b);
  std::vector<Interval> kept;
  for (const auto& iv : out)
    if (iv.second - iv.first > 0.05) kept.push_back(iv);
  return kept;
}

StreetSection::StreetSection(const RouteOptions& r)
    : lane_width(r.lane_width_m),
      kerb_u(r.lane_width_m + r.parking_lane_width_m),
      side_u(kerb_u + kKerbWidth + r.sidewalk_width_m),
      kerb_height(r.kerb_height_m),
      sidewalk_width(r.sidewalk_width_m) {}

std::vector<Interval> StreetLayout::CrossingZones(double half, double pad) const {
  std::vector<Interval> z;
  for (const auto& c : crossings) z.emplace_back(c.s - half - pad, c.s + half + pad);
  return z;
}

std::vector<Interval> StreetLayout::ArmZones(int side, double half, double pad) const {
  std::vector<Interval> z;
  for (const auto& c : crossings)
    if (c.HasArm(side)) z.emplace_back(c.s - half - pad, c.s + half + pad);
  return z;
}

StreetLayout PlanStreet(const RouteOptions& r, Rng& rng) {
  StreetLayout street(r);
  RouteGeometry& route = street.route;
  const double W = street.section.lane_width, S = street.section.sidewalk_width;
  const double total = r.length_m + 2 * r.end_margin_m;
  const double hmax = r.max_heading_deg * kPi / 180;
  double heading = 0;
  bool first = true;
  while (route.Length() < total) {
    double straight = rng.Uniform(r.min_straight_m, r.max_straight_m);
    if (first) straight = std::max(straight, r.end_margin_m + 20);
    first = false;
    route.Add(straight, 0);
    if (route.Length() >= total) break;
    if (!rng.Bernoulli(r.curve_probability)) continue;
    double angle = rng.Uniform(r.min_curve_angle_deg, r.max_curve_angle_deg) * kPi / 180;
    double sign = rng.Bernoulli(0.5) ? 1 : -1;
    if (std::abs(heading + sign * angle) > hmax) sign = -sign;
    if (std::abs(heading + sign * angle) > hmax) angle = hmax - std::abs(heading);
    if (angle < r.min_curve_angle_deg * kPi / 180 * 0.5) continue;
    const double radius = rng.Uniform(r.min_curve_radius_m, r.max_curve_radius_m);
    route.Add(radius * angle, sign / radius);
    heading += sign * angle;
  }
  street.total_m = total;

  // Crossing streets on straight parts, about intersection_spacing_m apart.
  if (r.intersection_spacing_m > 0) {
    const double need = W + kKerbWidth + S + 12;  // clearance to a segment end
    double next = rng.Uniform(0.4, 1.0) * r.intersection_spacing_m;
    for (const Segment& g : route.segments()) {
      if (g.curvature != 0) continue;
      double s = std::max(g.s0 + need, next);
      while (s <= g.s0 + g.length - need && s < total - need) {
        const int sides = rng.UniformInt(0, 2);  // 0 both arms, 1 left only, 2 right only
        street.crossings.push_back({s, sides});
        next = s + r.intersection_spacing_m * rng.Uniform(0.7, 1.3);
        s = next;
      }
    }
  }
  return street;
}

std::vector<RoutePoint> SampleRoute(const StreetLayout& street) {
  std::vector<RoutePoint> points;
  const double total = street.total_m;
  const int n = static_cast<int>(std::ceil(total));
  for (int i = 0; i <= n; ++i) {
    const double s = total * i / n;  // spacing total/n <= 1 m
    const Frame2 f = street.route.At(s);
    RoutePoint p;
    p.xy = f.p;
    p.distance_m = s;
    p.heading = std::atan2(std::sin(f.h), std::cos(f.h));
    points.push_back(p);
  }
  return points;
}

}  // namespace janus::sim::worldgen

// The procedural street world (conventions in sim/world.h).
//
// Generation order is fixed and every random draw comes from a stream derived from the
// world seed, so the same options give the same scene byte for byte.
#include "sim/world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <unordered_map>

#include "core/dataset.h"
#include "core/error.h"
#include "core/rng.h"

#ifndef JANUS_VERSION_STRING
#define JANUS_VERSION_STRING "0.1.0"
#endif

namespace janus::sim {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kPi = M_PI;
constexpr double kKerbWidth = 0.2;   // Kerb stone width, metres.
constexpr double kMarkingZ = 0.01;   // Lane markings above the road.
constexpr double kTerrainZ = -0.02;  // Grass ground below the road.

Vector2d Dir(double heading) { return {std::cos(heading), std::sin(heading)}; }
Vector2d LeftOf(double heading) { return {-std::sin(heading), std::cos(heading)}; }

// ------------------------------------------------------------------ route geometry

struct Segment {
  double s0 = 0;                   // Route distance at the start.
  double length = 0;               // Arc length.
  Vector2d p0 = Vector2d::Zero();  // Start point.
  double h0 = 0;                   // Start heading.
  double curvature = 0;            // 1/R, signed (positive = left turn); 0 = straight.
};

struct Frame2 {
  Vector2d p;  // Point.
  double h;    // Heading.
};

class RouteGeometry {
 public:
  void Add(double length, double curvature) {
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
  double Length() const { return segs_.empty() ? 0 : segs_.back().s0 + segs_.back().length; }
  const std::vector<Segment>& segments() const { return segs_; }
  int IndexAt(double s) const {
    int i = 0;
    while (i + 1 < static_cast<int>(segs_.size()) && s >= segs_[i + 1].s0) ++i;
    return i;
  }
  Frame2 At(double s) const {
    const Segment& g = segs_[IndexAt(s)];
    return EvalSeg(g, std::clamp(s - g.s0, 0.0, g.length));
  }
  // A point at lateral offset u (left positive) at route distance s.
  Vector2d Offset(double s, double u) const {
    const Frame2 f = At(s);
    return f.p + u * LeftOf(f.h);
  }
  // Splits [a, b] at segment boundaries and into pieces of at most max_straight (straight
  // segments) / max_curved (curves) metres.
  std::vector<std::pair<double, double>> Pieces(double a, double b, double max_straight,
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
  bool IsStraight(double a, double b) const {
    for (const Segment& g : segs_)
      if (g.s0 < b && g.s0 + g.length > a && g.curvature != 0) return false;
    return true;
  }

 private:
  static Frame2 EvalSeg(const Segment& g, double ds) {
    if (g.curvature == 0) return {g.p0 + ds * Dir(g.h0), g.h0};
    const double h = g.h0 + g.curvature * ds;
    const Vector2d p = g.p0 + (1.0 / g.curvature) * Vector2d(std::sin(h) - std::sin(g.h0),
                                                             -(std::cos(h) - std::cos(g.h0)));
    return {p, h};
  }
  std::vector<Segment> segs_;
};

// ------------------------------------------------------------------ spatial checks

// An oriented rectangle on the ground.
struct Footprint {
  Vector2d c;     // Centre.
  Vector2d half;  // Half extents along its local x, y.
  double yaw = 0;
  std::array<Vector2d, 4> Corners() const {
    const Vector2d ax = Dir(yaw) * half.x(), ay = LeftOf(yaw) * half.y();
    return {c + ax + ay, c - ax + ay, c - ax - ay, c + ax - ay};
  }
};

bool Overlap(const Footprint& a, const Footprint& b) {
  const auto ca = a.Corners(), cb = b.Corners();
  for (const Footprint* f : {&a, &b}) {
    for (const Vector2d& axis : {Dir(f->yaw), LeftOf(f->yaw)}) {
      double amin = 1e18, amax = -1e18, bmin = 1e18, bmax = -1e18;
      for (const auto& p : ca) {
        amin = std::min(amin, p.dot(axis));
        amax = std::max(amax, p.dot(axis));
      }
      for (const auto& p : cb) {
        bmin = std::min(bmin, p.dot(axis));
        bmax = std::max(bmax, p.dot(axis));
      }
      if (amax <= bmin || bmax <= amin) return false;
    }
  }
  return true;
}

double PointSegmentDistance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Uniform grid of items keyed by cell.
class Grid {
 public:
  explicit Grid(double cell) : cell_(cell) {}
  void Insert(const Vector2d& lo, const Vector2d& hi, int item) {
    for (long x = Cell(lo.x()); x <= Cell(hi.x()); ++x)
      for (long y = Cell(lo.y()); y <= Cell(hi.y()); ++y) cells_[Key(x, y)].push_back(item);
  }
  template <typename F>
  void Visit(const Vector2d& lo, const Vector2d& hi, F f) const {
    for (long x = Cell(lo.x()); x <= Cell(hi.x()); ++x)
      for (long y = Cell(lo.y()); y <= Cell(hi.y()); ++y) {
        auto it = cells_.find(Key(x, y));
        if (it == cells_.end()) continue;
        for (int item : it->second)
          if (!f(item)) return;
      }
  }

 private:
  long Cell(double v) const { return static_cast<long>(std::floor(v / cell_)); }
  static long long Key(long x, long y) {
    return (static_cast<long long>(x) << 32) ^ (y & 0xffffffffLL);
  }
  double cell_;
  std::unordered_map<long long, std::vector<int>> cells_;
};

// Corridors (route and crossing streets) that nothing may stand in, and footprints of
// placed solid objects.
class SpaceIndex {
 public:
  SpaceIndex() : corridor_grid_(20), footprint_grid_(20) {}

  void AddCorridor(const Vector2d& a, const Vector2d& b, double half_width) {
    corridors_.push_back({a, b, half_width});
    const Vector2d r = Vector2d::Constant(half_width);
    corridor_grid_.Insert(a.cwiseMin(b) - r, a.cwiseMax(b) + r,
                          static_cast<int>(corridors_.size()) - 1);
  }
  // True when p is at least `margin` outside every corridor.
  bool Clear(const Vector2d& p, double margin = 0) const {
    bool clear = true;
    const Vector2d r = Vector2d::Constant(std::max(margin, 0.0) + 0.01);
    corridor_grid_.Visit(p - r, p + r, [&](int i) {
      const Corridor& c = corridors_[i];
      if (PointSegmentDistance(p, c.a, c.b) < c.half_width + margin) clear = false;
      return clear;
    });
    return clear;
  }
  bool FootprintFree(const Footprint& f, double corridor_margin = 0) const {
    for (const auto& p : f.Corners())
      if (!Clear(p, corridor_margin)) return false;
    const auto cs = f.Corners();
    for (int i = 0; i < 4; ++i)
      if (!Clear(0.5 * (cs[i] + cs[(i + 1) % 4]), corridor_margin)) return false;
    if (!Clear(f.c, corridor_margin)) return false;
    bool free = true;
    Vector2d lo, hi;
    Bounds(f, &lo, &hi);
    footprint_grid_.Visit(lo, hi, [&](int i) {
      if (Overlap(f, footprints_[i])) free = false;
      return free;
    });
    return free;
  }
  void AddFootprint(const Footprint& f) {
    footprints_.push_back(f);
    Vector2d lo, hi;
    Bounds(f, &lo, &hi);
    footprint_grid_.Insert(lo, hi, static_cast<int>(footprints_.size()) - 1);
  }

 private:
  struct Corridor {
    Vector2d a, b;
    double half_width;
  };
  static void Bounds(const Footprint& f, Vector2d* lo, Vector2d* hi) {
    const double r = f.half.norm();
    *lo = f.c - Vector2d::Constant(r);
    *hi = f.c + Vector2d::Constant(r);
  }
  std::vector<Corridor> corridors_;
  Grid corridor_grid_;
  std::vector<Footprint> footprints_;
  Grid footprint_grid_;
};

// Intervals [a, b] of route distance.
using Interval = std::pair<double, double>;
bool Intersects(double a, double b, const std::vector<Interval>& blocked,
                double* skip_to = nullptr) {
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

Vector3d Rgb(double r, double g, double b) { return {r, g, b}; }
Vector3d Jitter(Rng& rng, const Vector3d& c, double amount) {
  Vector3d out;
  for (int i = 0; i < 3; ++i)
    out[i] = std::clamp(c[i] * (1 + rng.Uniform(-amount, amount)), 0.0, 1.0);
  return out;
}

double PolygonArea(const std::vector<Vector2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vector2d& u = p[i];
    const Vector2d& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

// ------------------------------------------------------------------ the builder

class WorldBuilder {
 public:
  explicit WorldBuilder(const WorldOptions& o)
      : o_(o),
        rng_(DeriveSeed(o.seed, "world")),
        tex_rng_(DeriveSeed(o.seed, "textures")),
        W_(o.route.lane_width_m),
        kerb_u_(o.route.lane_width_m + o.route.parking_lane_width_m),
        side_u_(kerb_u_ + kKerbWidth + o.route.sidewalk_width_m),
        kerb_h_(o.route.kerb_height_m),
        S_(o.route.sidewalk_width_m) {}

  Scene Build() {
    Rng phase_rng(DeriveSeed(o_.seed, "neighbourhoods"));
    urban_phase_[0] = phase_rng.Uniform(0, 2 * kPi);
    urban_phase_[1] = phase_rng.Uniform(0, 2 * kPi);
    scene_.generator_version = JANUS_VERSION_STRING;
    scene_.seed = o_.seed;
    scene_.lane_width_m = W_;
    BuildRoute();
    BuildTerrain();
    BuildRoad();
    BuildIntersections();
    BuildStreetFurniture();
    BuildParking();
    BuildLots();
    BuildEnds();
    return std::move(scene_);
  }

 private:
  // ---------------------------------------------------------------- objects
  SceneObject& Add(const std::string& type, int class_id, Shape shape, const std::string& material,
                   const Vector3d& color, double texture_scale = 1.0) {
    SceneObject o;
    o.instance_id = static_cast<int>(scene_.objects.size()) + 1;
    o.class_id = class_id;
    o.type = type;
    o.shape = shape;
    o.material = material;
    o.color = color;
    o.texture_seed = tex_rng_.Next();
    o.texture_scale_m = texture_scale;
    scene_.objects.push_back(std::move(o));
    return scene_.objects.back();
  }
  static Pose Placement(const Vector3d& t, double yaw) {
    Pose p;
    p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
    p.translation = t;
    return p;
  }
  // A box standing on z = base (its centre at base + h/2).
  SceneObject& Box(const std::string& type, int cls, const Vector2d& c, double base, double yaw,
                   const Vector3d& size, const std::string& mat, const Vector3d& color,
                   double tex_scale = 1.0) {
    SceneObject& o = Add(type, cls, Shape::kBox, mat, color, tex_scale);
    o.world_from_object = Placement(Vector3d(c.x(), c.y(), base + size.z() / 2), yaw);
    o.size = size;
    return o;
  }
  SceneObject& Cylinder(const std::string& type, int cls, const Vector3d& base, double radius,
                        double height, const std::string& mat, const Vector3d& color) {
    SceneObject& o = Add(type, cls, Shape::kCylinder, mat, color, 1.0);
    o.world_from_object = Placement(base, 0);
    o.size = Vector3d(radius, radius, height);
    return o;
  }
  // A flat polygon at height z (vertices in world xy).
  SceneObject& Polygon(const std::string& type, int cls, std::vector<Vector2d> pts, double z,
                       const std::string& mat, const Vector3d& color, double tex_scale) {
    JANUS_CHECK(pts.size() >= 3);
    if (PolygonArea(pts) < 0) std::reverse(pts.begin(), pts.end());
    SceneObject& o = Add(type, cls, Shape::kPolygon, mat, color, tex_scale);
    const Vector2d origin = pts.front();
    o.world_from_object = Placement(Vector3d(origin.x(), origin.y(), z), 0);
    for (const auto& p : pts) o.polygon.push_back(p - origin);
    o.size = Vector3d::Zero();
    return o;
  }
  // A strip along the route over [a, b] between lateral offsets u0 < u1, as pieces.
  void RouteStrip(const std::string& type, int cls, double a, double b, double u0, double u1,
                  double z, const std::string& mat, const Vector3d& color, double tex_scale,
                  double max_piece = 12) {
    for (const auto& [pa, pb] : route_.Pieces(a, b, max_piece, max_piece)) {
      const bool straight = route_.IsStraight(pa, pb);
      const int n = straight ? 1 : std::max(1, static_cast<int>(std::ceil(pb - pa)));
      std::vector<Vector2d> right, left;
      for (int i = 0; i <= n; ++i) {
        const double s = pa + (pb - pa) * i / n;
        right.push_back(route_.Offset(s, u0));
        left.push_back(route_.Offset(s, u1));
      }
      std::vector<Vector2d> pts = right;
      pts.insert(pts.end(), left.rbegin(), left.rend());
      SceneObject& o = Polygon(type, cls, pts, z, mat, color, tex_scale);
      o.params["strip"] = 1;
    }
  }
  // A rectangle in the frame of the route at s (straight parts): s in [a, b], u in [u0, u1].
  void RouteRect(const std::string& type, int cls, double a, double b, double u0, double u1,
                 double z, const std::string& mat, const Vector3d& color, double tex_scale) {
    Polygon(
        type, cls,
        {route_.Offset(a, u0), route_.Offset(b, u0), route_.Offset(b, u1), route_.Offset(a, u1)}, z,
        mat, color, tex_scale);
  }
  // Boxes of height h along the route over [a, b] between laterals u0 < u1 (kerbs).
  void RouteBoxes(const std::string& type, int cls, double a, double b, double u0, double u1,
                  double h, const std::string& mat, const Vector3d& color) {
    for (const auto& [pa, pb] : route_.Pieces(a, b, 12, 1.5)) {
      const Vector2d p0 = route_.Offset(pa, 0.5 * (u0 + u1));
      const Vector2d p1 = route_.Offset(pb, 0.5 * (u0 + u1));
      const Vector2d d = p1 - p0;
      Box(type, cls, 0.5 * (p0 + p1), 0, std::atan2(d.y(), d.x()),
          Vector3d(d.norm() + 0.02, u1 - u0, h), mat, color, 1.0);
    }
  }

  // ---------------------------------------------------------------- route
  void BuildRoute() {
    const RouteOptions& r = o_.route;
    const double total = r.length_m + 2 * r.end_margin_m;
    const double hmax = r.max_heading_deg * kPi / 180;
    double heading = 0;
    bool first = true;
    while (route_.Length() < total) {
      double straight = rng_.Uniform(r.min_straight_m, r.max_straight_m);
      if (first) straight = std::max(straight, r.end_margin_m + 20);
      first = false;
      route_.Add(straight, 0);
      if (route_.Length() >= total) break;
      if (!rng_.Bernoulli(r.curve_probability)) continue;
      double angle = rng_.Uniform(r.min_curve_angle_deg, r.max_curve_angle_deg) * kPi / 180;
      double sign = rng_.Bernoulli(0.5) ? 1 : -1;
      if (std::abs(heading + sign * angle) > hmax) sign = -sign;
      if (std::abs(heading + sign * angle) > hmax) angle = hmax - std::abs(heading);
      if (angle < r.min_curve_angle_deg * kPi / 180 * 0.5) continue;
      const double radius = rng_.Uniform(r.min_curve_radius_m, r.max_curve_radius_m);
      route_.Add(radius * angle, sign / radius);
      heading += sign * angle;
    }
    total_ = total;
    scene_.drive_begin_m = r.end_margin_m;
    scene_.drive_end_m = r.end_margin_m + r.length_m;
    const int n = static_cast<int>(std::ceil(total));
    for (int i = 0; i <= n; ++i) {
      const double s = total * i / n;  // spacing total/n <= 1 m
      const Frame2 f = route_.At(s);
      RoutePoint p;
      p.xy = f.p;
      p.distance_m = s;
      p.heading = std::atan2(std::sin(f.h), std::cos(f.h));
      scene_.route.push_back(p);
    }
    for (size_t i = 0; i + 1 < scene_.route.size(); ++i)
      space_.AddCorridor(scene_.route[i].xy, scene_.route[i + 1].xy, side_u_);

    // Crossing streets on straight parts, about intersection_spacing_m apart.
    if (r.intersection_spacing_m > 0) {
      const double need = W_ + kKerbWidth + S_ + 12;  // clearance to a segment end
      double next = rng_.Uniform(0.4, 1.0) * r.intersection_spacing_m;
      for (const Segment& g : route_.segments()) {
        if (g.curvature != 0) continue;
        double s = std::max(g.s0 + need, next);
        while (s <= g.s0 + g.length - need && s < total - need) {
          const int sides = rng_.UniformInt(0, 2);  // 0 both arms, 1 left only, 2 right only
          crossings_.push_back({s, sides});
          next = s + r.intersection_spacing_m * rng_.Uniform(0.7, 1.3);
          s = next;
        }
      }
      for (const auto& c : crossings_) {
        const Frame2 f = route_.At(c.s);
        for (int side : {+1, -1}) {
          if (!HasArm(c, side)) continue;
          const Vector2d a = f.p + side * kerb_u_ * LeftOf(f.h);
          const Vector2d b =
              f.p +
              side * (side_u_ + r.cross_street_length_m - (W_ + kKerbWidth + S_)) * LeftOf(f.h);
          space_.AddCorridor(a, b, W_ + kKerbWidth + S_);
        }
      }
    }
  }
  struct Crossing {
    double s;   // Route distance of the crossing's centre line.
    int sides;  // 0 both arms, 1 left arm only, 2 right arm only.
  };
  static bool HasArm(const Crossing& c, int side) {
    return c.sides == 0 || (c.sides == 1 && side > 0) || (c.sides == 2 && side < 0);
  }
  // Route intervals around every crossing, widened by `pad`.
  std::vector<Interval> CrossingZones(double half, double pad) const {
    std::vector<Interval> z;
    for (const auto& c : crossings_) z.emplace_back(c.s - half - pad, c.s + half + pad);
    return z;
  }
  std::vector<Interval> ArmZones(int side, double half, double pad) const {
    std::vector<Interval> z;
    for (const auto& c : crossings_)
      if (HasArm(c, side)) z.emplace_back(c.s - half - pad, c.s + half + pad);
    return z;
  }

  void BuildTerrain() {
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

  // ---------------------------------------------------------------- road
  void BuildRoad() {
    const Vector3d asphalt = Rgb(0.22, 0.22, 0.23);
    const Vector3d paint = Rgb(0.92, 0.92, 0.88);
    const Vector3d concrete = Rgb(0.62, 0.61, 0.58);
    const Vector3d paving = Jitter(rng_, Rgb(0.58, 0.55, 0.52), 0.1);
    RouteStrip("road", kRoad, 0, total_, -kerb_u_, kerb_u_, 0, "asphalt", asphalt, 4.0);
    // Centre line: dashes of 3 m every 9 m, interrupted at crossings.
    const auto centre_free = Complement(0, total_, CrossingZones(W_, 5.5));
    for (const auto& [a, b] : centre_free) {
      for (double s = a + 1; s + 3 <= b; s += 9)
        RouteStrip("lane_marking", kLaneMarking, s, s + 3, -0.06, 0.06, kMarkingZ, "paint",
                   paint, 1.0);
    }
    // Edge lines between lanes and parking lanes.
    for (const auto& [a, b] : Complement(0, total_, CrossingZones(W_, 4.6))) {
      RouteStrip("lane_marking", kLaneMarking, a, b, -W_ - 0.06, -W_ + 0.06, kMarkingZ,
                 "paint", paint, 1.0, 25);
      RouteStrip("lane_marking", kLaneMarking, a, b, W_ - 0.06, W_ + 0.06, kMarkingZ, "paint",
                 paint, 1.0, 25);
    }
    // Manhole covers and drain grates in the lanes and along the kerbs.
    for (double s = rng_.Uniform(5, 30); s < total_; s += rng_.Uniform(15, 45)) {
      if (Intersects(s - 1, s + 1, CrossingZones(W_, 6.0))) continue;
      const bool grate = rng_.Bernoulli(0.4);
      const int side = rng_.Bernoulli(0.5) ? 1 : -1;
      const double u = grate ? side * (kerb_u_ - 0.35) : side * rng_.Uniform(0.9, 2.6);
      const Frame2 f = route_.At(s);
      const Vector2d c = route_.Offset(s, u);
      std::vector<Vector2d> pts;
      if (grate) {
        for (const auto& q : {Vector2d(-0.5, -0.25), Vector2d(0.5, -0.25), Vector2d(0.5, 0.25),
                              Vector2d(-0.5, 0.25)})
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
      for (const auto& [a, b] : Complement(0, total_, ArmZones(side, W_ + kKerbWidth, 0))) {
        RouteBoxes("kerb", kSidewalk, a, b, std::min(k0, k1), std::max(k0, k1), kerb_h_,
                   "concrete", concrete);
        RouteStrip("sidewalk", kSidewalk, a, b, std::min(w0, w1), std::max(w0, w1), kerb_h_,
                   "paving", paving, 1.5);
      }
    }
  }

  void BuildIntersections() {
    const RouteOptions& r = o_.route;
    const Vector3d asphalt = Rgb(0.22, 0.22, 0.23);
    const Vector3d paint = Rgb(0.92, 0.92, 0.88);
    const Vector3d concrete = Rgb(0.62, 0.61, 0.58);
    const Vector3d paving = Rgb(0.58, 0.55, 0.52);
    const double L = r.cross_street_length_m;
    for (const auto& c : crossings_) {
      const double s = c.s;
      for (int side : {+1, -1}) {
        if (!HasArm(c, side)) continue;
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
          RouteRect("sidewalk", kSidewalk, b0, b0 + S_, lo, hi, kerb_h_, "paving", paving,
                    1.5);
        }
        // Arm centre line.
        for (double u = side_u_ + 2; u + 3 <= side_u_ + L; u += 9) {
          lat(u, u + 3, &lo, &hi);
          RouteRect("lane_marking", kLaneMarking, s - 0.06, s + 0.06, lo, hi, kMarkingZ,
                    "paint", paint, 1.0);
        }
      }
      // Zebra crossings and stop lines on the route both sides of the crossing.
      for (double e : {-1.0, 1.0}) {
        const double z0 = e < 0 ? s - W_ - 4.0 : s + W_ + 1.0;
        for (double u = -kerb_u_ + 0.4; u + 0.5 <= kerb_u_ - 0.3; u += 1.0)
          RouteRect("zebra_stripe", kLaneMarking, z0, z0 + 3.0, u, u + 0.5, kMarkingZ, "paint",
                    paint, 1.0);
      }
      RouteRect("stop_line", kLaneMarking, s - W_ - 5.0, s - W_ - 4.6, -W_, 0, kMarkingZ,
                "paint", paint, 1.0);
      RouteRect("stop_line", kLaneMarking, s + W_ + 4.6, s + W_ + 5.0, 0, W_, kMarkingZ,
                "paint", paint, 1.0);
      // Lane arrows before the stop lines, bollards at the corners of every arm.
      LaneArrow(s - W_ - 13.0, -1);
      LaneArrow(s + W_ + 13.0, +1);
      for (int side : {+1, -1}) {
        if (!HasArm(c, side)) continue;
        for (double e : {-1.0, 1.0})
          for (double k : {0.6, 1.8}) {
            const Vector2d b =
                route_.Offset(s + e * (W_ + kKerbWidth + k), side * (kerb_u_ + kKerbWidth + 0.35));
            SceneObject& bo = Cylinder("bollard", kPole, Vector3d(b.x(), b.y(), kerb_h_), 0.08,
                                       0.9, "metal", Rgb(0.2, 0.2, 0.22));
            bo.params["part_of"] = bo.instance_id;
          }
      }
      // Traffic lights for both directions of the route.
      const int state = rng_.UniformInt(0, 2);
      TrafficLight(s - W_ - kKerbWidth - S_ - 0.8, -1, state);
      TrafficLight(s + W_ + kKerbWidth + S_ + 0.8, +1, 2 - state);
      crossing_furniture_.push_back(s - W_ - kKerbWidth - S_ - 0.8);
      crossing_furniture_.push_back(s + W_ + kKerbWidth + S_ + 0.8);
    }
  }

  // A straight-ahead arrow painted in the lane of `side` (-1: the forward lane, pointing
  // along the route; +1: the backward lane, pointing against it), tip at route distance s.
  void LaneArrow(double s, int side) {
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

  // A traffic light on `side` at route distance s facing the traffic approaching on that
  // side, with a mast arm over the lane.
  void TrafficLight(double s, int side, int state) {
    const Frame2 f = route_.At(s);
    const Vector2d facing = side < 0 ? Vector2d(-Dir(f.h)) : Vector2d(Dir(f.h));  // toward drivers
    const Vector2d base = route_.Offset(s, side * (kerb_u_ + kKerbWidth + 0.5));
    const Vector3d metal = Rgb(0.25, 0.26, 0.27);
    SceneObject& pole = Cylinder("traffic_light_pole", kPole,
                                 Vector3d(base.x(), base.y(), kerb_h_), 0.1, 5.8, "metal", metal);
    const int part = pole.instance_id;
    pole.params["part_of"] = part;
    const double yaw = std::atan2(facing.y(), facing.x()) - kPi / 2;  // local +y = facing
    auto housing = [&](const Vector2d& p, double z) {
      SceneObject& h = Box("traffic_light", kTrafficLight, p, z, yaw,
                           Vector3d(0.34, 0.28, 0.95), "metal", Rgb(0.12, 0.12, 0.1));
      h.params["part_of"] = part;
      h.params["state"] = state;
      for (int k = 0; k < 3; ++k) {
        const Vector2d lp = p + facing * 0.15;
        SceneObject& l = Add("traffic_light_lamp", kTrafficLight, Shape::kEllipsoid, "glass",
                             k == 0   ? Rgb(0.8, 0.1, 0.05)
                             : k == 1 ? Rgb(0.9, 0.6, 0.05)
                                      : Rgb(0.1, 0.75, 0.3));
        l.world_from_object = Placement(Vector3d(lp.x(), lp.y(), z + 0.78 - 0.3 * k), yaw);
        l.size = Vector3d(0.11, 0.05, 0.11);
        l.params["light"] = k;
        l.params["on"] = (k == 0 && state == 0) || (k == 1 && state == 1) || (k == 2 && state == 2);
        l.params["emissive_night"] = 1;
        l.params["part_of"] = part;
      }
    };
    housing(base + facing * 0.2, kerb_h_ + 2.2);
    // Mast arm toward the centre line, a second light over the lane.
    const Vector2d inward = -side * LeftOf(f.h);
    const double arm_len = kerb_u_ + kKerbWidth + 0.5 - W_ * 0.5;
    SceneObject& arm =
        Box("traffic_light_arm", kPole, base + inward * (arm_len / 2), kerb_h_ + 5.6,
            std::atan2(inward.y(), inward.x()), Vector3d(arm_len, 0.12, 0.12), "metal", metal);
    arm.params["part_of"] = part;
    housing(base + inward * arm_len + facing * 0.2, kerb_h_ + 4.6);
  }

  // ---------------------------------------------------------------- furniture
  void BuildStreetFurniture() {
    const DensityOptions& d = o_.density;
    const auto zones = CrossingZones(W_ + kKerbWidth + S_, 2.0);
    for (int side : {+1, -1}) {
      std::vector<double> used = crossing_furniture_;  // kerbside positions taken
      auto free_at = [&](double s, double gap) {
        if (Intersects(s - gap / 2, s + gap / 2, zones)) return false;
        for (double u : used)
          if (std::abs(u - s) < gap) return false;
        return true;
      };
      // Lamps, staggered between sides.
      if (d.lamp_spacing_m > 0) {
        for (double s = (side > 0 ? 0.25 : 0.75) * d.lamp_spacing_m; s < total_;
             s += d.lamp_spacing_m) {
          const double ss = s + rng_.Uniform(-1.5, 1.5);
          if (!free_at(ss, 2.5)) continue;
          used.push_back(ss);
          Lamp(ss, side);
        }
      }
      if (d.tree_spacing_m > 0) {
        for (double s = rng_.Uniform(0, d.tree_spacing_m); s < total_;
             s += d.tree_spacing_m * rng_.Uniform(0.75, 1.25)) {
          if (!free_at(s, 3.0)) continue;
          used.push_back(s);
          const Vector2d p = route_.Offset(s, side * (kerb_u_ + kKerbWidth + 1.0));
          Tree(p, kerb_h_, rng_.Bernoulli(0.5) ? species_street_[side > 0] : -1, 0.8);
        }
      }
      if (d.sign_spacing_m > 0) {
        for (double s = rng_.Uniform(0.2, 1.0) * d.sign_spacing_m; s < total_;
             s += d.sign_spacing_m * rng_.Uniform(0.7, 1.3)) {
          if (!free_at(s, 2.0)) continue;
          used.push_back(s);
          Sign(s, side);
        }
      }
      // Utility poles at the back of the sidewalk.
      if (d.pole_spacing_m > 0) {
        for (double s = rng_.Uniform(0, d.pole_spacing_m); s < total_;
             s += d.pole_spacing_m * rng_.Uniform(0.85, 1.15)) {
          if (Intersects(s - 1, s + 1, zones)) continue;
          const Vector2d p = route_.Offset(s, side * (side_u_ - 0.35));
          SceneObject& pole = Cylinder("utility_pole", kPole, Vector3d(p.x(), p.y(), kerb_h_),
                                       0.14, 9.0, "wood", Jitter(rng_, Rgb(0.35, 0.27, 0.2), 0.15));
          pole.params["part_of"] = pole.instance_id;
          const int part = pole.instance_id;
          const Vector3d wood = pole.color;
          const Frame2 f = route_.At(s);
          SceneObject& arm = Box("crossarm", kPole, p, kerb_h_ + 8.2, f.h + kPi / 2,
                                 Vector3d(1.8, 0.12, 0.12), "wood", wood);
          arm.params["part_of"] = part;
        }
      }
      // Pedestrians and parked bicycles on the sidewalk (movable).
      if (d.pedestrian_spacing_m > 0) {
        for (double s = rng_.Uniform(0, d.pedestrian_spacing_m); s < total_;
             s += d.pedestrian_spacing_m * rng_.Uniform(0.5, 1.5)) {
          if (Intersects(s - 1, s + 1, zones)) continue;
          const Vector2d p =
              route_.Offset(s, side * rng_.Uniform(kerb_u_ + kKerbWidth + 0.8, side_u_ - 0.6));
          Pedestrian(p, rng_.Uniform(-kPi, kPi));
        }
      }
      if (d.bicycle_spacing_m > 0) {
        for (double s = rng_.Uniform(0, d.bicycle_spacing_m); s < total_;
             s += d.bicycle_spacing_m * rng_.Uniform(0.6, 1.4)) {
          if (Intersects(s - 1.5, s + 1.5, zones)) continue;
          const Vector2d p = route_.Offset(s, side * (side_u_ - 0.8));
          Bicycle(p, route_.At(s).h + (rng_.Bernoulli(0.5) ? 0 : kPi));
        }
      }
    }
  }

  void Lamp(double s, int side) {
    const Frame2 f = route_.At(s);
    const Vector2d p = route_.Offset(s, side * (kerb_u_ + kKerbWidth + 0.5));
    const Vector2d inward = -side * LeftOf(f.h);
    const Vector3d metal = Rgb(0.3, 0.32, 0.33);
    const double h = 7.0;
    SceneObject& pole =
        Cylinder("lamp_pole", kPole, Vector3d(p.x(), p.y(), kerb_h_), 0.08, h, "metal", metal);
    const int part = pole.instance_id;
    pole.params["part_of"] = part;
    SceneObject& arm =
        Box("lamp_arm", kPole, p + inward * 0.9, kerb_h_ + h - 0.12,
            std::atan2(inward.y(), inward.x()), Vector3d(1.8, 0.08, 0.08), "metal", metal);
    arm.params["part_of"] = part;
    const Vector2d hp = p + inward * 1.75;
    SceneObject& head =
        Box("lamp_head", kPole, hp, kerb_h_ + h - 0.3, std::atan2(inward.y(), inward.x()),
            Vector3d(0.6, 0.28, 0.18), "metal", Rgb(0.85, 0.82, 0.7));
    head.params["part_of"] = part;
    head.params["emissive_night"] = 1;
    SceneLight light;
    light.position = Vector3d(hp.x(), hp.y(), kerb_h_ + h - 0.4);
    light.color = Rgb(1.0, 0.85, 0.62);
    light.intensity = 1.0;
    light.range_m = 22;
    scene_.lights.push_back(light);
  }

  void Sign(double s, int side) {
    const Frame2 f = route_.At(s);
    const Vector2d p = route_.Offset(s, side * (kerb_u_ + kKerbWidth + 0.35));
    const Vector2d facing = side < 0 ? Vector2d(-Dir(f.h)) : Vector2d(Dir(f.h));
    SceneObject& pole = Cylinder("sign_pole", kPole, Vector3d(p.x(), p.y(), kerb_h_), 0.035,
                                 2.7, "metal", Rgb(0.55, 0.56, 0.57));
    const int part = pole.instance_id;
    pole.params["part_of"] = part;
    const int kind = rng_.UniformInt(0, 3);
    static const Vector3d kColors[] = {Rgb(0.8, 0.1, 0.1), Rgb(0.1, 0.25, 0.7), Rgb(0.95, 0.8, 0.1),
                                       Rgb(0.95, 0.95, 0.95)};
    const Vector3d color = kColors[rng_.UniformInt(0, 3)];
    const double yaw = std::atan2(facing.y(), facing.x()) - kPi / 2;  // local +y = facing
    const Vector2d c = p + facing * 0.06;
    const double zc = kerb_h_ + 2.35;
    // Rotation taking local z to `facing` (and local x horizontal, local y down).
    const Eigen::Quaterniond upright(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(-kPi / 2, Vector3d::UnitX()));
    SceneObject* plate = nullptr;
    if (kind == 1) {
      plate = &Box("sign_plate", kTrafficSign, c, zc - 0.35, yaw, Vector3d(0.6, 0.03, 0.7),
                   "paint", color);
    } else if (kind == 0) {
      plate = &Add("sign_plate", kTrafficSign, Shape::kCylinder, "paint", color);
      plate->world_from_object.rotation = upright;
      plate->world_from_object.translation = Vector3d(c.x(), c.y(), zc);
      plate->size = Vector3d(0.33, 0.33, 0.03);
    } else {
      std::vector<Vector2d> pts;
      const int n = kind == 2 ? 3 : 8;
      const double r = kind == 2 ? 0.45 : 0.36;
      for (int i = 0; i < n; ++i) {
        const double a =
            (kind == 2 ? -kPi / 2 : kPi / 8) + 2 * kPi * i / n;  // triangle apex up (local y down)
        pts.emplace_back(r * std::cos(a), r * std::sin(a));
      }
      if (PolygonArea(pts) < 0) std::reverse(pts.begin(), pts.end());
      plate = &Add("sign_plate", kTrafficSign, Shape::kPolygon, "paint",
                   kind == 3 ? kColors[0] : color);
      plate->world_from_object.rotation = upright;
      plate->world_from_object.translation = Vector3d(c.x(), c.y(), zc);
      plate->polygon = pts;
      plate->size = Vector3d::Zero();
    }
    plate->params["sign_kind"] = kind;
    plate->params["part_of"] = part;
  }

  // Tree species: 0 oak, 1 poplar, 2 spruce, 3 plane, 4 birch. species < 0: random.
  void Tree(const Vector2d& p, double base_z, int species, double scale) {
    if (species < 0) species = rng_.UniformInt(0, 4);
    const bool deciduous = species != 2;
    const double size = scale * rng_.Uniform(0.8, 1.25);
    double trunk_h, trunk_r, cz;
    Vector3d canopy;
    Vector3d bark = Rgb(0.3, 0.22, 0.16);
    switch (species) {
      case 0:  // oak: round crown
        trunk_h = 3.0 * size;
        trunk_r = 0.2 * size;
        canopy = Vector3d(3.0, 3.0, 2.6) * size;
        cz = trunk_h + 1.6 * size;
        break;
      case 1:  // poplar: columnar
        trunk_h = 2.0 * size;
        trunk_r = 0.14 * size;
        canopy = Vector3d(1.3, 1.3, 5.0) * size;
        cz = trunk_h + 4.0 * size;
        break;
      case 2:  // spruce: cone
        trunk_h = 1.6 * size;
        trunk_r = 0.16 * size;
        canopy = Vector3d(2.0, 2.0, 8.5) * size;
        cz = 1.0 * size;
        break;
      case 3:  // plane: broad crown
        trunk_h = 3.8 * size;
        trunk_r = 0.25 * size;
        canopy = Vector3d(4.2, 4.2, 3.0) * size;
        cz = trunk_h + 1.8 * size;
        bark = Rgb(0.45, 0.42, 0.33);
        break;
      default:  // birch: light trunk, small crown
        trunk_h = 3.2 * size;
        trunk_r = 0.11 * size;
        canopy = Vector3d(1.9, 1.9, 2.6) * size;
        cz = trunk_h + 1.4 * size;
        bark = Rgb(0.85, 0.84, 0.8);
        break;
    }
    // Trunks of deciduous trees reach into the crown so bare trees keep their shape.
    const double trunk_total = deciduous ? cz + 0.4 * canopy.z() : trunk_h;
    SceneObject& trunk = Cylinder("tree_trunk", kVegetation, Vector3d(p.x(), p.y(), base_z),
                                  trunk_r, trunk_total, "bark", Jitter(rng_, bark, 0.1));
    const int part = trunk.instance_id;
    trunk.params["part_of"] = part;
    trunk.params["species"] = species;
    const Vector3d bark_color = trunk.color;  // (references die when objects grow)
    static const Vector3d kLeaf[] = {Rgb(0.2, 0.42, 0.12), Rgb(0.25, 0.45, 0.15),
                                     Rgb(0.1, 0.28, 0.12), Rgb(0.22, 0.4, 0.14),
                                     Rgb(0.3, 0.5, 0.18)};
    if (deciduous) {
      for (int k = 0; k < 3; ++k) {  // branches, visible when the tree is bare
        const double az = rng_.Uniform(0, 2 * kPi) + k * 2 * kPi / 3;
        const double tilt = rng_.Uniform(0.5, 0.9);
        SceneObject& b = Add("tree_branch", kVegetation, Shape::kCylinder, "bark", bark_color);
        b.world_from_object.rotation = Eigen::Quaterniond(
            Eigen::AngleAxisd(az, Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt, Vector3d::UnitY()));
        b.world_from_object.translation =
            Vector3d(p.x(), p.y(), base_z + trunk_h * rng_.Uniform(0.75, 1.0));
        b.size = Vector3d(trunk_r * 0.45, trunk_r * 0.45, 0.8 * std::max(canopy.x(), 1.2));
        b.params["part_of"] = part;
        b.params["species"] = species;
      }
    }
    SceneObject& crown =
        Add("tree_canopy", kVegetation, species == 2 ? Shape::kCone : Shape::kEllipsoid,
            "foliage", Jitter(rng_, kLeaf[species], 0.12), 2.0);
    crown.world_from_object =
        Placement(Vector3d(p.x(), p.y(), base_z + cz), rng_.Uniform(0, 2 * kPi));
    crown.size = Vector3d(canopy.x() * rng_.Uniform(0.9, 1.1), canopy.y() * rng_.Uniform(0.9, 1.1),
                          canopy.z());
    crown.params["part_of"] = part;
    crown.params["species"] = species;
    crown.params["deciduous"] = deciduous;
    crown.params["season_dependent"] = deciduous;
    // Broad crowns (oak, plane) are clusters: two or three smaller lobes around the main one.
    if (species == 0 || species == 3) {
      const Vector3d main_size = crown.size, leaf = crown.color;
      const int lobes = rng_.UniformInt(2, 3);
      for (int k = 0; k < lobes; ++k) {
        const double az = rng_.Uniform(0, 2 * kPi);
        const double r = main_size.x() * rng_.Uniform(0.45, 0.65);
        SceneObject& lobe = Add("tree_canopy", kVegetation, Shape::kEllipsoid, "foliage",
                                Jitter(rng_, leaf, 0.08), 2.0);
        lobe.world_from_object =
            Placement(Vector3d(p.x() + r * std::cos(az), p.y() + r * std::sin(az),
                               base_z + cz + main_size.z() * rng_.Uniform(-0.35, 0.2)),
                      rng_.Uniform(0, 2 * kPi));
        lobe.size = main_size * rng_.Uniform(0.5, 0.7);
        lobe.params["part_of"] = part;
        lobe.params["species"] = species;
        lobe.params["deciduous"] = deciduous;
        lobe.params["season_dependent"] = deciduous;
      }
    }
  }

  std::string NextGroup(const std::string& kind) {
    const int n = ++group_counts_[kind];
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%s_%04d", kind.c_str(), n);
    return buf;
  }
  static void MarkMovable(SceneObject& o, const std::string& group, bool present, int part) {
    o.movable = true;
    o.group = group;
    o.params["default_present"] = present;
    o.params["part_of"] = part;
  }

  void Pedestrian(const Vector2d& p, double yaw) {
    const std::string g = NextGroup("pedestrian");
    const bool present = rng_.Bernoulli(0.6);
    const double h = rng_.Uniform(1.55, 1.9);
    static const Vector3d kClothes[] = {Rgb(0.1, 0.1, 0.12), Rgb(0.2, 0.25, 0.45),
                                        Rgb(0.55, 0.1, 0.1), Rgb(0.4, 0.4, 0.38),
                                        Rgb(0.7, 0.6, 0.4),  Rgb(0.15, 0.35, 0.2)};
    SceneObject& legs =
        Box("pedestrian_legs", kPedestrian, p, kerb_h_, yaw, Vector3d(0.3, 0.22, 0.47 * h),
            "cloth", kClothes[rng_.UniformInt(0, 5)]);
    const int part = legs.instance_id;
    MarkMovable(legs, g, present, part);
    SceneObject& torso = Add("pedestrian_torso", kPedestrian, Shape::kEllipsoid, "cloth",
                             kClothes[rng_.UniformInt(0, 5)]);
    torso.world_from_object = Placement(Vector3d(p.x(), p.y(), kerb_h_ + 0.62 * h), yaw);
    torso.size = Vector3d(0.21, 0.14, 0.17 * h);
    MarkMovable(torso, g, present, part);
    SceneObject& head = Add("pedestrian_head", kPedestrian, Shape::kEllipsoid, "skin",
                            Jitter(rng_, Rgb(0.75, 0.58, 0.45), 0.3));
    head.world_from_object = Placement(Vector3d(p.x(), p.y(), kerb_h_ + 0.91 * h), yaw);
    head.size = Vector3d(0.1, 0.11, 0.12);
    MarkMovable(head, g, present, part);
  }

  void Bicycle(const Vector2d& p, double yaw) {
    const std::string g = NextGroup("bicycle");
    const bool present = rng_.Bernoulli(0.6);
    static const Vector3d kFrame[] = {Rgb(0.1, 0.1, 0.1), Rgb(0.7, 0.1, 0.1), Rgb(0.1, 0.3, 0.6),
                                      Rgb(0.8, 0.8, 0.8)};
    const Vector3d color = kFrame[rng_.UniformInt(0, 3)];
    SceneObject& frame = Box("bicycle_frame", kBicycle, p, kerb_h_ + 0.45, yaw,
                             Vector3d(1.0, 0.05, 0.45), "metal", color);
    const int part = frame.instance_id;
    MarkMovable(frame, g, present, part);
    for (double e : {-0.55, 0.55}) {
      const Vector2d c = p + e * Dir(yaw);
      SceneObject& w =
          Add("bicycle_wheel", kBicycle, Shape::kCylinder, "rubber", Rgb(0.05, 0.05, 0.05));
      // Axis horizontal, across the bicycle (local y): rotate z -> y.
      w.world_from_object.rotation =
          Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(kPi / 2, Vector3d::UnitX()));
      const Vector2d off = LeftOf(yaw) * 0.02;  // cylinder base at -0.02 along the axis
      w.world_from_object.translation = Vector3d(c.x() + off.x(), c.y() + off.y(), kerb_h_ + 0.34);
      w.size = Vector3d(0.34, 0.34, 0.04);
      MarkMovable(w, g, present, part);
    }
  }

  void Car(const Vector2d& p, double yaw, bool present) {
    const std::string g = NextGroup("car");
    static const Vector3d kPaint[] = {
        Rgb(0.8, 0.8, 0.82),   Rgb(0.08, 0.08, 0.09), Rgb(0.45, 0.46, 0.48), Rgb(0.6, 0.05, 0.05),
        Rgb(0.05, 0.15, 0.45), Rgb(0.9, 0.9, 0.88),   Rgb(0.15, 0.3, 0.15),  Rgb(0.75, 0.55, 0.1)};
    const Vector3d paint = Jitter(rng_, kPaint[rng_.UniformInt(0, 7)], 0.08);
    const double len = rng_.Uniform(3.9, 4.9), wid = rng_.Uniform(1.7, 1.9),
                 body_h = rng_.Uniform(0.65, 0.85);
    const bool van = rng_.Bernoulli(0.12);
    SceneObject& body = Box("car_body", kCar, p, 0.28, yaw,
                            Vector3d(len, wid, van ? body_h + 0.9 : body_h), "car_paint", paint);
    const int part = body.instance_id;
    MarkMovable(body, g, present, part);
    if (!van) {
      const double cab_len = len * rng_.Uniform(0.45, 0.6);
      const Vector2d cp = p - Dir(yaw) * (len * rng_.Uniform(0.0, 0.08));
      SceneObject& cab =
          Box("car_cabin", kCar, cp, 0.28 + body_h, yaw,
              Vector3d(cab_len, wid * 0.9, rng_.Uniform(0.45, 0.6)), "car_glass", paint * 0.6);
      MarkMovable(cab, g, present, part);
    }
    for (double ex : {-0.36, 0.36})
      for (double ey : {-1.0, 1.0}) {
        const Vector2d c = p + Dir(yaw) * (ex * len) + LeftOf(yaw) * (ey * (wid / 2 - 0.12) - 0.11);
        SceneObject& w =
            Add("car_wheel", kCar, Shape::kCylinder, "rubber", Rgb(0.04, 0.04, 0.04));
        w.world_from_object.rotation =
            Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-kPi / 2, Vector3d::UnitX()));
        w.world_from_object.translation = Vector3d(c.x(), c.y(), 0.33);
        w.size = Vector3d(0.33, 0.33, 0.22);
        MarkMovable(w, g, present, part);
      }
  }

  void BuildParking() {
    const DensityOptions& d = o_.density;
    if (o_.route.parking_lane_width_m < 1.8) return;
    const auto zones = CrossingZones(W_, 12.0);
    for (int side : {+1, -1}) {
      for (double s = rng_.Uniform(0, d.parking_slot_m); s + d.parking_slot_m < total_;
           s += d.parking_slot_m) {
        const double mid = s + d.parking_slot_m / 2;
        if (Intersects(s, s + d.parking_slot_m, zones)) continue;
        const Frame2 f = route_.At(mid);
        const Vector2d p =
            route_.Offset(mid, side * (kerb_u_ - o_.route.parking_lane_width_m / 2 + 0.1));
        const double yaw = (side < 0 ? f.h : f.h + kPi) + rng_.Uniform(-0.03, 0.03);
        Car(p, yaw, rng_.Bernoulli(d.parked_car_fraction));
      }
    }
  }

  // ---------------------------------------------------------------- buildings
  struct StreetLine {
    // Point on the property line at parameter l, the line's tangent and the outward
    // normal (away from the street).
    std::function<void(double l, Vector2d* p, Vector2d* t, Vector2d* out)> at;
    double l0, l1;
    std::vector<Interval> blocked;
    std::function<double(double l)> route_s;  // Route distance of parameter l.
  };

  // How urban the street is at route distance s, in [0, 1]: a slow seeded wave (two
  // sinusoids of wavelength ~neighbourhood_scale_m and ~0.4 of it), so the route passes
  // through a dense, tall centre and low, green residential stretches.
  double Urbanity(double s) const {
    const double L = o_.density.neighbourhood_scale_m;
    if (L <= 0) return 0.5;
    const double v = 0.65 * std::sin(2 * kPi * s / L + urban_phase_[0]) +
                     0.35 * std::sin(2 * kPi * s / (0.4 * L) + urban_phase_[1]);
    return std::clamp(0.5 + 0.5 * v, 0.0, 1.0);
  }

  // Places a building whose street facade is centred at front_mid + out * setback; where
  // it does not fit (inside of curves, corners) it shrinks, narrower and shallower, up to
  // three times before giving up. Returns whether it was placed.
  bool Building(const Vector2d& front_mid, const Vector2d& out, double width, double depth,
                double height, double setback, bool backdrop) {
    const double yaw = std::atan2(out.x(), -out.y());  // local +y = -out (toward the street)
    Vector2d c;
    bool placed = false;
    for (int attempt = 0; attempt < 4 && !placed; ++attempt) {
      if (attempt > 0) {
        width *= 0.8;
        depth *= 0.75;
      }
      if (width < 4 || depth < 5) break;
      c = front_mid + out * (setback + depth / 2);
      Footprint fp{c, Vector2d(width / 2, depth / 2), yaw};
      if (space_.FootprintFree(fp, -0.05)) {
        space_.AddFootprint(fp);
        placed = true;
      }
    }
    if (!placed) return false;
    // Material and colour.
    std::string mat;
    Vector3d color;
    const double u = rng_.Uniform();
    if (height > 18 ? u < 0.45 : u < 0.08) {
      mat = "glass";
      color = Jitter(rng_, rng_.Bernoulli(0.5) ? Rgb(0.35, 0.45, 0.5) : Rgb(0.25, 0.3, 0.35), 0.15);
    } else if (u < (height > 18 ? 0.75 : 0.4)) {
      mat = "concrete";
      color = Jitter(rng_, Rgb(0.6, 0.6, 0.58), 0.2);
    } else if (u < (height > 18 ? 0.85 : 0.72)) {
      mat = "brick";
      static const Vector3d kBrick[] = {Rgb(0.55, 0.25, 0.18), Rgb(0.45, 0.2, 0.15),
                                        Rgb(0.62, 0.42, 0.3), Rgb(0.35, 0.18, 0.14)};
      color = Jitter(rng_, kBrick[rng_.UniformInt(0, 3)], 0.1);
    } else {
      mat = "plaster";
      static const Vector3d kPlaster[] = {Rgb(0.9, 0.86, 0.75),  Rgb(0.85, 0.78, 0.62),
                                          Rgb(0.78, 0.82, 0.85), Rgb(0.92, 0.9, 0.88),
                                          Rgb(0.8, 0.65, 0.55),  Rgb(0.7, 0.78, 0.65)};
      color = Jitter(rng_, kPlaster[rng_.UniformInt(0, 5)], 0.06);
    }
    SceneObject& b = Box("building", kBuilding, c, 0, yaw, Vector3d(width, depth, height), mat,
                         color, mat == "brick" ? 1.0 : 2.0);
    const int part = b.instance_id;
    const double floor_h = mat == "glass" ? rng_.Uniform(3.4, 4.0) : rng_.Uniform(2.9, 3.5);
    const int floors = std::max(1, static_cast<int>(std::round(height / floor_h)));
    const double cell_w = mat == "glass" ? rng_.Uniform(1.5, 2.2) : rng_.Uniform(2.4, 3.6);
    b.params["part_of"] = part;
    b.params["floors"] = floors;
    b.params["floor_height_m"] = height / floors;
    b.params["window_rows"] = floors;
    b.params["window_cols"] = std::max(1, static_cast<int>(std::round(width / cell_w)));
    b.params["window_cols_side"] = std::max(1, static_cast<int>(std::round(depth / cell_w)));
    b.params["window_width_frac"] =
        mat == "glass" ? rng_.Uniform(0.8, 0.95) : rng_.Uniform(0.35, 0.6);
    b.params["window_height_frac"] =
        mat == "glass" ? rng_.Uniform(0.75, 0.9) : rng_.Uniform(0.4, 0.62);
    const bool b_shop = rng_.Bernoulli(0.35);
    b.params["shop_front"] = !backdrop && floors >= 2 && b_shop;
    b.params["emissive_night"] = 1;
    const Vector3d wc = Jitter(rng_, Rgb(0.15, 0.18, 0.22), 0.3);
    b.params["window_color_r"] = wc.x();
    b.params["window_color_g"] = wc.y();
    b.params["window_color_b"] = wc.z();
    if (backdrop) b.params["backdrop"] = 1;
    // Gabled roof on low brick / plaster houses; rooftop boxes on tall flat ones.
    if ((mat == "brick" || mat == "plaster") && height < 14 && rng_.Bernoulli(roof_probability_)) {
      const double a = depth / std::sqrt(2.0);
      SceneObject& roof =
          Add("roof", kBuilding, Shape::kBox, "roof_tiles",
              Jitter(rng_, rng_.Bernoulli(0.6) ? Rgb(0.45, 0.2, 0.15) : Rgb(0.25, 0.25, 0.28), 0.1),
              1.0);
      roof.world_from_object.rotation =
          Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(kPi / 4, Vector3d::UnitX()));
      roof.world_from_object.translation = Vector3d(c.x(), c.y(), height);
      roof.size = Vector3d(width + 0.3, a, a);
      roof.params["part_of"] = part;
    } else if (height > 10 && rng_.Bernoulli(0.5)) {
      const Vector3d rs(rng_.Uniform(2, 5), rng_.Uniform(2, 4), rng_.Uniform(1.5, 3));
      const Vector2d rc = c + Dir(yaw) * rng_.Uniform(-0.25, 0.25) * width +
                          LeftOf(yaw) * rng_.Uniform(-0.2, 0.2) * depth;
      SceneObject& box = Box("rooftop", kBuilding, rc, height, yaw, rs, "concrete",
                             Jitter(rng_, Rgb(0.5, 0.5, 0.5), 0.1));
      box.params["part_of"] = part;
    }
    // Relief on street-front facades: balconies on residential blocks, an awning over a
    // shop front.
    const bool shop = !backdrop && floors >= 2 && b_shop;
    const Vector2d fwd = Dir(yaw), toward = LeftOf(yaw);  // local x, local +y (street side)
    const Vector2d facade = c + toward * (depth / 2);
    if (!backdrop && mat != "glass" && floors >= 3 && rng_.Bernoulli(0.35)) {
      const int cols = std::max(1, static_cast<int>(std::round(width / cell_w)));
      const Vector3d bc = Jitter(rng_, color * 0.85, 0.05);
      const int step = rng_.UniformInt(1, 2);
      for (int col = step > 1 ? 1 : 0; col < cols; col += step) {
        const double x = -width / 2 + (col + 0.5) * width / cols;
        for (int f = shop ? 1 : 1; f < floors; ++f) {
          const Vector2d bp = facade + fwd * x + toward * 0.5;
          SceneObject& bal = Box("balcony", kBuilding, bp, f * (height / floors), yaw,
                                 Vector3d(std::min(cell_w * 0.8, 2.4), 1.0, 1.0), mat, bc, 1.0);
          bal.params["part_of"] = part;
        }
      }
    }
    if (shop) {
      static const Vector3d kAwning[] = {Rgb(0.6, 0.1, 0.1), Rgb(0.1, 0.35, 0.2),
                                         Rgb(0.15, 0.2, 0.5), Rgb(0.8, 0.6, 0.15)};
      const Vector2d ap = facade + toward * 0.6;
      SceneObject& aw =
          Add("awning", kBuilding, Shape::kBox, "cloth", kAwning[rng_.UniformInt(0, 3)], 1.0);
      aw.world_from_object.rotation = Eigen::Quaterniond(
          Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.3, Vector3d::UnitX()));
      aw.world_from_object.translation = Vector3d(ap.x(), ap.y(), 2.9);
      aw.size = Vector3d(width * rng_.Uniform(0.5, 0.85), 1.3, 0.06);
      aw.params["part_of"] = part;
    }
    return true;
  }

  void BuildLotsAlong(const StreetLine& line, bool main) {
    const DensityOptions& d = o_.density;
    double l = line.l0;
    while (l < line.l1 - d.min_building_width_m) {
      const double urban = Urbanity(line.route_s(l));
      const bool build = rng_.Bernoulli(std::pow(d.building_frontage, 1.5 - urban));
      const double w = build ? rng_.Uniform(d.min_building_width_m, d.max_building_width_m)
                             : rng_.Uniform(4, 14);
      double skip = 0;
      if (l + w > line.l1) break;
      if (Intersects(l, l + w, line.blocked, &skip)) {
        l = skip;
        continue;
      }
      Vector2d p, t, out;
      line.at(l + w / 2, &p, &t, &out);
      if (build) {
        const double setback = rng_.Bernoulli(0.1 + 0.75 * urban)
                                   ? 0.0
                                   : rng_.Uniform(1.5, std::max(1.5, d.max_setback_m));
        const double depth = rng_.Uniform(8, 18);
        const double height =
            d.min_building_height_m + (d.max_building_height_m - d.min_building_height_m) *
                                          std::pow(rng_.Uniform(), 2.6 - 2.0 * urban);
        roof_probability_ = 0.9 - 0.8 * urban;
        if (w > 12 && rng_.Bernoulli(0.3)) {
          // A main block and a lower wing set further back: an L-shaped frontage.
          const double main_w = w * rng_.Uniform(0.55, 0.72), wing_w = w - main_w;
          const double dir = rng_.Bernoulli(0.5) ? 1 : -1;  // wing after or before the block
          Vector2d pm, tm, om, pw, tw, ow;
          line.at(l + (dir > 0 ? main_w / 2 : wing_w + main_w / 2), &pm, &tm, &om);
          line.at(l + (dir > 0 ? main_w + wing_w / 2 : wing_w / 2), &pw, &tw, &ow);
          Building(pm, om, main_w - 0.05, depth, height, setback, false);
          Building(pw, ow, wing_w - 0.05, depth * rng_.Uniform(0.5, 0.8),
                   std::max(d.min_building_height_m, height * rng_.Uniform(0.35, 0.7)),
                   setback + rng_.Uniform(2, 5), false);
        } else {
          Building(p, out, w - 0.05, depth, height, setback, false);
        }
        if (setback > 1.0) FrontYard(line, l, w, setback, main);
        if (rng_.Bernoulli(d.backdrop_buildings)) {
          const double d2 = rng_.Uniform(10, 22);
          const double h2 = std::max(height + rng_.Uniform(2, 12), rng_.Uniform(12, 35));
          Building(p, out, w * rng_.Uniform(0.8, 1.3), d2,
                   std::min(h2, d.max_building_height_m * 1.6),
                   setback + depth + rng_.Uniform(2, 8), true);
        }
      } else {
        // A gap: a yard with a tree or two behind a fence or hedge.
        FrontYard(line, l, w, 6.0, main);
        const int trees = rng_.UniformInt(1, 2);
        for (int k = 0; k < trees; ++k) {
          Vector2d tp, tt, to;
          line.at(l + w * (k + 1) / (trees + 1), &tp, &tt, &to);
          const Vector2d pos = tp + to * rng_.Uniform(3, 9);
          Footprint fp{pos, Vector2d(0.5, 0.5), 0};
          if (!space_.FootprintFree(fp, 0.5)) continue;
          space_.AddFootprint(fp);
          Tree(pos, 0, -1, rng_.Uniform(0.9, 1.3));
        }
        if (rng_.Bernoulli(d.backdrop_buildings)) {
          Building(p, out, w * rng_.Uniform(1.0, 1.6), rng_.Uniform(10, 20), rng_.Uniform(12, 30),
                   rng_.Uniform(12, 20), true);
        }
      }
      l += w;
    }
  }

  void FrontYard(const StreetLine& line, double l, double w, double depth, bool main) {
    const DensityOptions& d = o_.density;
    const double u = rng_.Uniform();
    Vector2d p, t, out;
    line.at(l + w / 2, &p, &t, &out);
    const double yaw = std::atan2(t.y(), t.x());
    const Vector2d c = p + out * 0.3;
    if (u < d.fence_probability) {
      const int style = rng_.UniformInt(0, 2);
      SceneObject& f =
          Box("fence", kFence, c, main ? 0.0 : 0.0, yaw,
              Vector3d(w - 0.4, 0.06, rng_.Uniform(0.9, 1.6)), style == 1 ? "metal" : "wood",
              style == 1 ? Rgb(0.3, 0.32, 0.3) : Jitter(rng_, Rgb(0.55, 0.45, 0.35), 0.2));
      f.params["fence_style"] = style;
    } else if (u < d.fence_probability + d.hedge_probability) {
      const double hd = std::min(0.9, depth * 0.5);
      Footprint fp{p + out * (0.2 + hd / 2), Vector2d((w - 0.6) / 2, hd / 2), yaw};
      if (!space_.FootprintFree(fp, 0.1)) return;
      SceneObject& h = Box("hedge", kVegetation, fp.c, 0, yaw,
                           Vector3d(w - 0.6, hd, rng_.Uniform(0.9, 1.8)), "foliage",
                           Jitter(rng_, Rgb(0.16, 0.33, 0.12), 0.15), 1.0);
      h.params["season_dependent"] = 1;
    }
  }

  void BuildLots() {
    const double L = o_.route.cross_street_length_m;
    // Along the route, both sides.
    for (int side : {+1, -1}) {
      StreetLine line;
      line.at = [this, side](double l, Vector2d* p, Vector2d* t, Vector2d* out) {
        const Frame2 f = route_.At(l);
        *p = f.p + side * side_u_ * LeftOf(f.h);
        *t = Dir(f.h);
        *out = side * LeftOf(f.h);
      };
      line.l0 = 0;
      line.l1 = total_;
      line.route_s = [](double l) { return l; };
      line.blocked = ArmZones(side, W_ + kKerbWidth + S_, 0.5);
      BuildLotsAlong(line, true);
    }
    // Along both sides of every crossing-street arm, and a building closing its end.
    for (const auto& c : crossings_) {
      const Frame2 f = route_.At(c.s);
      for (int side : {+1, -1}) {
        if (!HasArm(c, side)) continue;
        const Vector2d axis = side * LeftOf(f.h);  // along the arm, away from the route
        for (int e : {-1, 1}) {
          StreetLine line;
          const Vector2d origin = f.p + Dir(f.h) * (e * (W_ + kKerbWidth + S_));
          line.at = [origin, axis, e, f](double l, Vector2d* p, Vector2d* t, Vector2d* out) {
            *p = origin + axis * l;
            *t = axis;
            *out = e * Dir(f.h);
          };
          line.l0 = side_u_ + 0.5;
          line.l1 = side_u_ + L;
          const double cs = c.s;
          line.route_s = [cs](double) { return cs; };
          BuildLotsAlong(line, false);
        }
        const Vector2d end = f.p + axis * (side_u_ + L + 0.3);
        Building(end, axis, 2 * (W_ + kKerbWidth + S_) + rng_.Uniform(6, 14), rng_.Uniform(10, 16),
                 rng_.Uniform(10, 22), 0, true);
      }
    }
  }

  // Buildings closing the street at both ends of the route.
  void BuildEnds() {
    for (int e : {-1, 1}) {
      const double s = e < 0 ? 0 : total_;
      const Frame2 f = route_.At(s);
      const Vector2d out = e * Dir(f.h);
      const Vector2d p = f.p + out * (side_u_ + 0.3);
      Building(p, out, 2 * side_u_ + rng_.Uniform(8, 20), rng_.Uniform(10, 16),
               rng_.Uniform(12, 24), 0, true);
    }
  }

  const WorldOptions& o_;
  Rng rng_;
  Rng tex_rng_;
  const double W_, kerb_u_, side_u_, kerb_h_, S_;
  double total_ = 0;
  RouteGeometry route_;
  SpaceIndex space_;
  std::vector<Crossing> crossings_;
  std::vector<double> crossing_furniture_;
  std::map<std::string, int> group_counts_;

  const int species_street_[2] = {3, 0};
  double urban_phase_[2] = {0, 0};
  double roof_probability_ =
      0.6;  // of the building being placed  // street trees: plane on the right, oak on the left
  Scene scene_;
};

}  // namespace

Scene GenerateWorld(const WorldOptions& options) {
  options.Check();
  return WorldBuilder(options).Build();
}

std::map<int, int> CountObjectsByClass(const Scene& scene) {
  std::map<int, int> counts;
  for (const auto& o : scene.objects) ++counts[o.class_id];
  return counts;
}

}  // namespace janus::sim

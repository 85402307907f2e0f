// The route of the procedural world (sim/world.h) and the street laid along it: the
// centre line (straight segments joined by circular arcs), the street's cross-section and
// the crossing streets. Part of the world builder; the conventions are in sim/world.h.
//
//   Rng rng(DeriveSeed(options.seed, "world"));
//   StreetLayout street = PlanStreet(options.route, rng);  // the first draws of the stream
//   std::vector<RoutePoint> route = SampleRoute(street);    // Scene::route, <= 1 m apart
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <utility>
#include <vector>

#include "core/rng.h"
#include "sim/scene.h"
#include "sim/world_options.h"

namespace janus::sim::worldgen {

constexpr double kPi = M_PI;
constexpr double kKerbWidth = 0.2;   // Kerb stone width, metres.
constexpr double kMarkingZ = 0.01;   // Lane markings above the road.
constexpr double kTerrainZ = -0.02;  // Grass ground below the road.

// Unit vector of a heading (radians, counter-clockwise from east) and its left normal.
inline Eigen::Vector2d Dir(double heading) { return {std::cos(heading), std::sin(heading)}; }
inline Eigen::Vector2d LeftOf(double heading) { return {-std::sin(heading), std::cos(heading)}; }

// One piece of the centre line.
struct Segment {
  double s0 = 0;                                 // Route distance at the start.
  double length = 0;                             // Arc length.
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero();  // Start point.
  double h0 = 0;                                 // Start heading.
  double curvature = 0;  // 1/R, signed (positive = left turn); 0 = straight.
};

// A point of the centre line with its heading.
struct Frame2 {
  Eigen::Vector2d p;  // Point.
  double h;           // Heading.
};

// The centre line: segments appended end to end, evaluated by route distance s.
class RouteGeometry {
 public:
  // Appends a segment of `length` metres and `curvature` (1/m, 0 = straight).
  void Add(double length, double curvature);
  // Total arc length, metres.
  double Length() const { return segs_.empty() ? 0 : segs_.back().s0 + segs_.back().length; }
  const std::vector<Segment>& segments() const { return segs_; }
  // Index of the segment holding route distance s (clamped to the ends).
  int IndexAt(double s) const;
  // Point and heading at route distance s.
  Frame2 At(double s) const;
  // A point at lateral offset u (left positive) at route distance s.
  Eigen::Vector2d Offset(double s, double u) const;
  // Splits [a, b] at segment boundaries and into pieces of at most max_straight (straight
  // segments) / max_curved (curves) metres.
  std::vector<std::pair<double, double>> Pieces(double a, double b, double max_straight,
                                                double max_curved) const;
  // True when no curve overlaps (a, b).
  bool IsStraight(double a, double b) const;

 private:
  static Frame2 EvalSeg(const Segment& g, double ds);
  std::vector<Segment> segs_;
};

// Intervals [a, b] of route distance (or of any street line's parameter).
using Interval = std::pair<double, double>;
// True when (a, b) overlaps an interval of `blocked`; *skip_to = that interval's end.
bool Intersects(double a, double b, const std::vector<Interval>& blocked,
                double* skip_to = nullptr);
// The parts of [a, b] outside `blocked`, dropping pieces of 5 cm or less.
std::vector<Interval> Complement(double a, double b, std::vector<Interval> blocked);

// Lateral offsets of the street's cross-section (u = left of the route, metres).
struct StreetSection {
  explicit StreetSection(const RouteOptions& r);
  double lane_width;      // One lane; the road spans |u| <= lane_width.
  double kerb_u;          // The kerb line: lanes and parking lanes.
  double side_u;          // Back of the sidewalk: kerb_u + kKerbWidth + sidewalk_width.
  double kerb_height;     // Sidewalk height above the road.
  double sidewalk_width;  // Sidewalk width.
};

// A crossing street on a straight part of the route.
struct Crossing {
  double s;   // Route distance of the crossing's centre line.
  int sides;  // 0 both arms, 1 left arm only, 2 right arm only.
  // Whether the crossing has an arm on `side` (+1 left, -1 right).
  bool HasArm(int side) const {
    return sides == 0 || (sides == 1 && side > 0) || (sides == 2 && side < 0);
  }
};

// The street: centre line, cross-section and crossings.
struct StreetLayout {
  explicit StreetLayout(const RouteOptions& r) : section(r) {}
  RouteGeometry route;
  double total_m = 0;  // Built length: RouteOptions::length_m + 2 * end_margin_m.
  StreetSection section;
  std::vector<Crossing> crossings;  // In order of route distance.

  // Route intervals around every crossing, [s - half - pad, s + half + pad].
  std::vector<Interval> CrossingZones(double half, double pad) const;
  // The same for the crossings with an arm on `side`.
  std::vector<Interval> ArmZones(int side, double half, double pad) const;
};

// Draws the centre line and then the crossing streets from `rng` (the world's "world"
// stream; these are its first draws).
StreetLayout PlanStreet(const RouteOptions& r, Rng& rng);

// The centre line sampled at ceil(total_m) + 1 evenly spaced points (<= 1 m apart),
// headings wrapped to (-pi, pi].
std::vector<RoutePoint> SampleRoute(const StreetLayout& street);

}  // namespace janus::sim::worldgen

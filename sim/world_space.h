// The spatial index of the world builder (sim/world.h): corridors (the route and the
// crossing streets) that nothing may stand in, and the ground footprints of placed solid
// objects, each in a uniform grid so a placement check costs a few cells.
//
//   SpaceIndex space;
//   space.AddCorridor(a, b, /*half_width=*/8.9);
//   Footprint fp{centre, half_extents, yaw};
//   if (space.FootprintFree(fp)) space.AddFootprint(fp);
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <unordered_map>
#include <vector>

namespace janus::sim::worldgen {

// An oriented rectangle on the ground.
struct Footprint {
  Eigen::Vector2d c;     // Centre.
  Eigen::Vector2d half;  // Half extents along its local x, y.
  double yaw = 0;        // Rotation of its local x from world x, radians.
  // Corners, counter-clockwise from (+x, +y).
  std::array<Eigen::Vector2d, 4> Corners() const;
};

// True when the rectangles' interiors overlap (separating-axis test; touching is no
// overlap).
bool Overlap(const Footprint& a, const Footprint& b);

// Distance from p to the segment [a, b].
double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b);

// Uniform grid of integer items keyed by cell.
class Grid {
 public:
  explicit Grid(double cell) : cell_(cell) {}
  // Adds `item` to every cell the box [lo, hi] touches.
  void Insert(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int item);
  // Calls f(item) for the items of every cell the box [lo, hi] touches (an item once per
  // cell it is in) until f returns false.
  template <typename F>
  void Visit(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, F f) const {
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

  // A corridor: the points within half_width of the segment [a, b].
  void AddCorridor(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double half_width);
  // True when p is at least `margin` outside every corridor.
  bool Clear(const Eigen::Vector2d& p, double margin = 0) const;
  // True when the corners, edge midpoints and centre of f are `corridor_margin` clear of
  // every corridor and f overlaps no footprint added so far.
  bool FootprintFree(const Footprint& f, double corridor_margin = 0) const;
  void AddFootprint(const Footprint& f);

 private:
  struct Corridor {
    Eigen::Vector2d a, b;
    double half_width;
  };
  static void Bounds(const Footprint& f, Eigen::Vector2d* lo, Eigen::Vector2d* hi);
  std::vector<Corridor> corridors_;
  Grid corridor_grid_;
  std::vector<Footprint> footprints_;
  Grid footprint_grid_;
};

}  // namespace janus::sim::worldgen

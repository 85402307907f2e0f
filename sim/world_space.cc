// The spatial index of the world builder (sim/world_space.h).
#include "sim/world_space.h"

#include <algorithm>

#include "sim/world_route.h"

namespace janus::sim::worldgen {

using Eigen::Vector2d;

std::array<Vector2d, 4> Footprint::Corners() const {
  const Vector2d ax = Dir(yaw) * half.x(), ay = LeftOf(yaw) * half.y();
  return {c + ax + ay, c - ax + ay, c - ax - ay, c + ax - ay};
}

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

void Grid::Insert(const Vector2d& lo, const Vector2d& hi, int item) {
  for (long x = Cell(lo.x()); x <= Cell(hi.x()); ++x)
    for (long y = Cell(lo.y()); y <= Cell(hi.y()); ++y) cells_[Key(x, y)].push_back(item);
}

void SpaceIndex::AddCorridor(const Vector2d& a, const Vector2d& b, double half_width) {
  corridors_.push_back({a, b, half_width});
  const Vector2d r = Vector2d::Constant(half_width);
  corridor_grid_.Insert(a.cwiseMin(b) - r, a.cwiseMax(b) + r,
                        static_cast<int>(corridors_.size()) - 1);
}

bool SpaceIndex::Clear(const Vector2d& p, double margin) const {
  bool clear = true;
  const Vector2d r = Vector2d::Constant(std::max(margin, 0.0) + 0.01);
  corridor_grid_.Visit(p - r, p + r, [&](int i) {
    const Corridor& c = corridors_[i];
    if (PointSegmentDistance(p, c.a, c.b) < c.half_width + margin) clear = false;
    return clear;
  });
  return clear;
}

bool SpaceIndex::FootprintFree(const Footprint& f, double corridor_margin) const {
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

void SpaceIndex::AddFootprint(const Footprint& f) {
  footprints_.push_back(f);
  Vector2d lo, hi;
  Bounds(f, &lo, &hi);
  footprint_grid_.Insert(lo, hi, static_cast<int>(footprints_.size()) - 1);
}

void SpaceIndex::Bounds(const Footprint& f, Vector2d* lo, Vector2d* hi) {
  const double r = f.half.norm();
  *lo = f.c - Vector2d::Constant(r);
  *hi = f.c + Vector2d::Constant(r);
}

}  // namespace janus::sim::worldgen

// Helpers of the world-builder tests (tests/sim/world_*_test.cc): tiny world options and
// the route coordinates of a point.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/scene.h"
#include "sim/world_options.h"

namespace janus::sim::testing {

// A tiny world: 200 m of drivable route (320 m built), everything else default.
inline WorldOptions TinyWorld(uint64_t seed) {
  WorldOptions o;
  o.seed = seed;
  o.route.length_m = 200;
  return o;
}

// The same with no street content but what a test turns back on.
inline WorldOptions BareWorld(uint64_t seed) {
  WorldOptions o = TinyWorld(seed);
  o.route.intersection_spacing_m = 0;
  DensityOptions& d = o.density;
  d.tree_spacing_m = d.lamp_spacing_m = d.pole_spacing_m = d.sign_spacing_m = 0;
  d.pedestrian_spacing_m = d.bicycle_spacing_m = 0;
  return o;
}

// Route distance s and signed lateral offset u (left positive) of p. The nearest chord
// of the route polyline (Scene::route, <= 1 m apart) gives a first s; between two route
// points the route is an arc (or a line) of the points' headings, and a few Newton steps
// on that arc make s exact where no segment boundary falls between the two points, and
// good to 2 cm where one does.
struct RouteCoords {
  double s = 0;
  double u = 0;
};
inline RouteCoords ToRoute(const Scene& scene, const Eigen::Vector2d& p) {
  const auto& r = scene.route;
  double s = 0, best_d = 1e18;
  for (size_t k = 0; k + 1 < r.size(); ++k) {
    const Eigen::Vector2d a = r[k].xy, d = r[k + 1].xy - a;
    const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double dist = (p - (a + t * d)).norm();
    if (dist < best_d) {
      best_d = dist;
      s = r[k].distance_m + t * (r[k + 1].distance_m - r[k].distance_m);
    }
  }
  // The route at s: point and heading on the arc between the neighbouring route points.
  const auto at = [&](double q, Eigen::Vector2d* c, double* h) {
    const double step = r[1].distance_m - r[0].distance_m;
    const size_t k = std::min(r.size() - 2, static_cast<size_t>(std::max(0.0, q / step)));
    const double ds = q - r[k].distance_m, h0 = r[k].heading;
    const double kappa = std::remainder(r[k + 1].heading - h0, 2 * M_PI) / step;
    *h = h0 + kappa * ds;
    if (std::abs(kappa) < 1e-12) {
      *c = r[k].xy + ds * Eigen::Vector2d(std::cos(h0), std::sin(h0));
    } else {
      *c = r[k].xy + (1 / kappa) * Eigen::Vector2d(std::sin(*h) - std::sin(h0),
                                                   -(std::cos(*h) - std::cos(h0)));
    }
  };
  Eigen::Vector2d c;
  double h = 0;
  for (int it = 0; it < 30; ++it) {
    at(s, &c, &h);
    s = std::clamp(s + (p - c).dot(Eigen::Vector2d(std::cos(h), std::sin(h))), 0.0,
                   r.back().distance_m);
  }
  at(s, &c, &h);
  return {s, (p - c).dot(Eigen::Vector2d(-std::sin(h), std::cos(h)))};
}

// The objects of one type.
inline std::vector<const SceneObject*> OfType(const Scene& scene, const std::string& type) {
  std::vector<const SceneObject*> out;
  for (const auto& o : scene.objects)
    if (o.type == type) out.push_back(&o);
  return out;
}

}  // namespace janus::sim::testing

// The world builders' tests live in janus::sim::worldgen and call these by their short names.
namespace janus::sim::worldgen {
using sim::testing::BareWorld;
using sim::testing::OfType;
using sim::testing::TinyWorld;
using sim::testing::ToRoute;
}  // namespace janus::sim::worldgen

// What every part of the world builder (sim/world.h) shares: the options, the two random
// streams, the street layout, the spatial index and the scene being built (WorldContext),
// and the object primitives the part builders place things with (PartBuilder).
//
// Every part builder draws from the one "world" stream, and every object takes the next
// draw of the "textures" stream, so the order of the calls is the world: GenerateWorld
// (sim/world.cc) fixes it.
//
//   WorldContext ctx(options);           // plans the street: route, crossings, corridors
//   VegetationBuilder vegetation(ctx);   // sim/world_vegetation.h
//   vegetation.Tree({10, 20}, 0, /*species=*/0, /*scale=*/1);
//   Scene scene = std::move(ctx.scene);
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/rng.h"
#include "sim/scene.h"
#include "sim/world_options.h"
#include "sim/world_route.h"
#include "sim/world_space.h"

namespace janus::sim::worldgen {

struct WorldContext {
  // Seeds the streams from options.seed, plans the street (the first draws of the
  // "world" stream), sets Scene::route, drive range, version, seed and lane width, and
  // adds the route's and the crossing arms' corridors to `space`. Does not check the
  // options (GenerateWorld does).
  explicit WorldContext(const WorldOptions& options);

  const WorldOptions& options;
  Rng rng;      // The "world" stream: every layout draw, in generation order.
  Rng tex_rng;  // The "textures" stream: one texture seed per object.
  StreetLayout street;
  SpaceIndex space;
  Scene scene;                              // The world being built.
  std::map<std::string, int> group_counts;  // Movable groups named so far, by kind.
};

// Base of the part builders: short names for the shared state and the primitives that
// append objects to the scene (each takes the next texture seed).
class PartBuilder {
 protected:
  explicit PartBuilder(WorldContext& ctx);

  // A new object with the next instance id and texture seed.
  SceneObject& Add(const std::string& type, int class_id, Shape shape, const std::string& material,
                   const Eigen::Vector3d& color, double texture_scale = 1.0);
  // Translation t, rotation yaw about z.
  static Pose Placement(const Eigen::Vector3d& t, double yaw);
  // A box standing on z = base (its centre at base + h/2).
  SceneObject& Box(const std::string& type, int cls, const Eigen::Vector2d& c, double base,
                   double yaw, const Eigen::Vector3d& size, const std::string& mat,
                   const Eigen::Vector3d& color, double tex_scale = 1.0);
  // An upright cylinder standing on `base`.
  SceneObject& Cylinder(const std::string& type, int cls, const Eigen::Vector3d& base,
                        double radius, double height, const std::string& mat,
                        const Eigen::Vector3d& color);
  // A flat polygon at height z (vertices in world xy; made counter-clockwise).
  SceneObject& Polygon(const std::string& type, int cls, std::vector<Eigen::Vector2d> pts, double z,
                       const std::string& mat, const Eigen::Vector3d& color, double tex_scale);
  // A strip along the route over [a, b] between lateral offsets u0 < u1, as pieces of at
  // most max_piece metres (params strip = 1).
  void RouteStrip(const std::string& type, int cls, double a, double b, double u0, double u1,
                  double z, const std::string& mat, const Eigen::Vector3d& color, double tex_scale,
                  double max_piece = 12);
  // A rectangle in the frame of the route at s (straight parts): s in [a, b], u in [u0, u1].
  void RouteRect(const std::string& type, int cls, double a, double b, double u0, double u1,
                 double z, const std::string& mat, const Eigen::Vector3d& color, double tex_scale);
  // Boxes of height h along the route over [a, b] between laterals u0 < u1 (kerbs).
  void RouteBoxes(const std::string& type, int cls, double a, double b, double u0, double u1,
                  double h, const std::string& mat, const Eigen::Vector3d& color);
  // The next group name of a kind of movable thing: "car_0001", "car_0002", ...
  std::string NextGroup(const std::string& kind);
  // Marks a part of a movable thing.
  static void MarkMovable(SceneObject& o, const std::string& group, bool present, int part);

  WorldContext& ctx_;
  const WorldOptions& o_;
  Rng& rng_;
  const RouteGeometry& route_;
  const StreetLayout& street_;
  SpaceIndex& space_;
  Scene& scene_;
  const double W_;       // StreetSection::lane_width.
  const double kerb_u_;  // StreetSection::kerb_u.
  const double side_u_;  // StreetSection::side_u.
  const double kerb_h_;  // StreetSection::kerb_height.
  const double S_;       // StreetSection::sidewalk_width.
  const double total_;   // StreetLayout::total_m.
};

// Colour helpers.
inline Eigen::Vector3d Rgb(double r, double g, double b) { return {r, g, b}; }
// Each channel scaled by 1 + U(-amount, amount) (three draws, r first), clamped to [0, 1].
Eigen::Vector3d Jitter(Rng& rng, const Eigen::Vector3d& c, double amount);
// Signed area (positive = counter-clockwise).
double PolygonArea(const std::vector<Eigen::Vector2d>& p);

}  // namespace janus::sim::worldgen

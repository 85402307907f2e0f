// The world model shared by the generator (sim/world.*) and every renderer
// (sim/render/vtk, sim/render/blender). Serialised as <dataset>/world/scene.json.
//
// Extended (additively) by the world generator: Scene::drive_begin_m / drive_end_m (the
// drivable range of the route; the street extends beyond it so end cameras see a street).
// The conventions of SceneObject::type / params the generator uses are listed in
// sim/world.h.
//
// A world is a flat list of primitive objects in world coordinates (x east, y north,
// z up, metres). Every renderer must be able to draw every primitive exactly from these
// fields alone, so the same scene.json gives the same geometry in VTK and Blender.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/geometry.h"

namespace janus::sim {

// Geometric primitive, in the object's own frame (then world_from_object applies):
enum class Shape {
  kBox,       // axis-aligned box centred at the origin, extents size (x, y, z)
  kCylinder,  // axis along z, base at z = 0, radius size.x, height size.z
  kCone,      // axis along z, base at z = 0, base radius size.x, height size.z
  kEllipsoid, // centred at the origin, semi-axes size (x, y, z)
  kPolygon,   // flat polygon in the object's z = 0 plane, vertices `polygon` (x, y), CCW,
              // facing +z; size unused. Roads, sidewalks, lane markings, grass.
};
const char* ShapeName(Shape s);
Shape ShapeFromName(const std::string& name);  // throws InputError on an unknown name

struct SceneObject {
  int instance_id = 0;             // Unique per object, >= 1.
  int class_id = 0;                // SYNTHIA class id (core/dataset.h LabelId).
  std::string type;                // Semantic type: "road", "building", "tree_trunk", ...
  Shape shape = Shape::kBox;
  Pose world_from_object;          // Placement.
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  // Shape extents (see Shape), metres.
  std::vector<Eigen::Vector2d> polygon;            // kPolygon only.
  std::string material;            // Procedural texture: "asphalt", "brick", "plaster",
                                   // "glass", "bark", "foliage", "grass", "concrete",
                                   // "metal", "car_paint", "paint", "snow", ...
  Eigen::Vector3d color = Eigen::Vector3d::Constant(0.5);  // Base albedo, linear RGB [0, 1].
  uint64_t texture_seed = 0;       // Seed of the object's procedural texture.
  double texture_scale_m = 1.0;    // Metres per texture tile.
  bool movable = false;            // Parked cars etc.: may differ between traverses.
  std::string group;               // Movable-object group key (e.g. "car_017"); traverses
                                   // select which groups are present.
  std::map<std::string, double> params;  // Shape/material extras (e.g. "window_rows",
                                          // "window_cols", "emissive_night" = 1, "season_dependent" = 1).
};

// A street lamp or other point light (night: lit).
struct SceneLight {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // World, metres.
  Eigen::Vector3d color = Eigen::Vector3d::Ones();     // Linear RGB.
  double intensity = 1.0;                              // Relative.
  double range_m = 20.0;                               // Attenuation range.
};

// The route the vehicle drives: a polyline along the centreline of the road.
struct RoutePoint {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // World position, metres.
  double distance_m = 0;                         // Arc length from the start.
  double heading = 0;                            // Yaw of the forward direction, radians.
};

struct Scene {
  std::string generator_version;   // janus version that generated it.
  uint64_t seed = 0;               // World seed.
  double lane_width_m = 3.5;       // Width of one lane.
  std::vector<RoutePoint> route;   // Dense centreline samples (<= 1 m apart).
  double drive_begin_m = 0;        // Drivable range of RoutePoint::distance_m: traverses
  double drive_end_m = 0;          // default to it (0, 0 = the whole route).
  std::vector<SceneObject> objects;
  std::vector<SceneLight> lights;
};

// Canonical JSON (sorted keys, fixed number formatting): the same Scene gives the same
// bytes. Written atomically.
std::string SceneToJson(const Scene& scene);
Scene SceneFromJson(const std::string& json, const std::string& source_name);
void WriteScene(const std::string& path, const Scene& scene);
Scene ReadScene(const std::string& path);

}  // namespace janus::sim

// The procedural street world.
//
// Usage:
//   WorldSpec spec = LoadWorldSpec("scenes/default.yaml");     // sim/world_options.h
//   Scene scene = GenerateWorld(spec.world);                   // deterministic in the seed
//   WriteScene(dir / "world/scene.json", scene);               // sim/scene.h
//   for (const TraverseOptions& t : spec.traverses) {
//     TraversePlan plan = PlanTraverse(scene, t, spec.rig);    // sim/traverse.h
//     // plan.poses, plan.cameras, plan.condition, plan.present_groups, plan.info
//   }
//
// Layout (world x east, y north, z up; the route starts at the origin heading east):
// a two-lane road (lateral |u| <= lane_width_m, u = left of the route's forward
// direction) with a parking lane each side up to the kerb at |u| = kerb_u, the kerb
// (0.2 m, class 4), a raised sidewalk (class 4) of sidewalk_width_m, then front yards,
// buildings and a second row of taller buildings. Crossing streets (perpendicular arms
// with their own sidewalks, zebra crossings, stop lines and traffic lights) sit on
// straight parts of the route. The ground everywhere else is grass (class 6).
//
// SceneObject conventions used by the generator (renderers read these):
//   materials: asphalt, paving (sidewalks), concrete, brick, plaster, glass, roof_tiles,
//     grass, foliage, bark, wood, metal, paint, car_paint, car_glass, rubber, cloth, skin.
//   z levels: ground "terrain" polygon at z = -0.02, road polygons at z = 0, lane markings
//     at z = 0.01, sidewalks at z = kerb_height_m. Boxes stand on their base unless noted
//     (world_from_object.translation.z = size.z / 2 for a box on the ground).
//   params["strip"] = 1: the polygon is a strip of 2n vertices where vertex i and vertex
//     2n-1-i form a cross-section; triangulate as quads (i, i+1, 2n-2-i, 2n-1-i). Strips
//     follow curves and may be slightly non-convex.
//   params["part_of"]: instance id of the first part of a multi-part object (a tree's
//     trunk, a car's body, a lamp's pole): all parts of one thing share it.
//   type "building" (class 2, kBox, size = (frontage width, depth, height)): the street
//     facade is the object's +y face. params: floors, floor_height_m, window_rows,
//     window_cols (street and back faces), window_cols_side (side faces),
//     window_width_frac / window_height_frac (window size as a fraction of its cell),
//     shop_front (1: the ground floor is a shop window band), emissive_night = 1
//     (windows may be lit at night), window_color_r/g/b. material brick | plaster | glass
//     | concrete. "roof" (class 2): a box rotated 45 degrees about its x axis sunk half
//     into the building top: a gabled roof (material roof_tiles). "rooftop", "balcony"
//     (boxes on the street facade) and "awning" (a tilted box over a shop front) are
//     class 2 parts of their building (params part_of).
//   type "tree_trunk" / "tree_branch" (class 6, kCylinder, material bark) and
//     "tree_canopy" (class 6, kEllipsoid or kCone, material foliage): params species
//     (0 oak, 1 poplar, 2 spruce, 3 plane, 4 birch), deciduous (1: canopy follows
//     Condition::foliage_density / bare_trees, season_dependent = 1).
//   "hedge" (class 6, box, foliage), "fence" (class 5, box, params fence_style 0 picket,
//     1 mesh, 2 rails), "kerb" (class 4), "sidewalk" (class 4), "road" (class 3),
//     "lane_marking" / "stop_line" / "zebra_stripe" (class 12, paint; params arrow = 1 on
//     the straight-ahead arrows before crossings), "manhole" / "drain_grate" (class 3,
//     metal, flat polygons at z = 0.006), "bollard" (class 7, cylinders at crossings).
//   "lamp_pole", "lamp_arm" (class 7, metal), "lamp_head" (class 7, emissive_night = 1,
//     a SceneLight just below it), "utility_pole", "crossarm" (class 7, wood),
//     "sign_pole" (class 7), "sign_plate" (class 9: params sign_kind 0 round, 1
//     rectangle, 2 triangle, 3 octagon; round plates are thin cylinders whose axis is
//     horizontal; polygon plates are vertical kPolygons facing the traffic),
//     "traffic_light_pole"/"traffic_light_arm" (class 7), "traffic_light" (class 15
//     housing), "traffic_light_lamp" (class 15, kEllipsoid, params light 0 red, 1
//     amber, 2 green, emissive_night = 1).
//   Movable objects (movable = true, group "car_0007", "bicycle_0003", "pedestrian_0012";
//     every part of the thing carries the group): "car_body", "car_cabin", "car_wheel"
//     (class 8; wheels are cylinders with a horizontal axis), "bicycle_wheel",
//     "bicycle_frame" (class 11), "pedestrian_legs", "pedestrian_torso",
//     "pedestrian_head" (class 10). params default_present: 1 if the group is present in
//     the world's default state (see PresentGroups in sim/traverse.h).
#pragma once

#include "sim/scene.h"
#include "sim/world_options.h"

namespace janus::sim {

// Builds the world. Checks the options (OptionViolation on a bad field); the same
// options give a byte-identical SceneToJson().
Scene GenerateWorld(const WorldOptions& options);

// Counts by class id, for reports and tests.
std::map<int, int> CountObjectsByClass(const Scene& scene);

}  // namespace janus::sim

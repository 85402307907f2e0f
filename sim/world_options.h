// Options of the procedural world, the camera rig and the traverses, and the loader of a
// world YAML (scenes/*.yaml; schema in docs/sim.md):
//
//   WorldSpec spec = LoadWorldSpec("scenes/tiny.yaml");   // InputError with file:line
//   Scene scene = GenerateWorld(spec.world);              // sim/world.h
//   for (const auto& t : spec.traverses) PlanTraverse(scene, t, spec.rig);  // sim/traverse.h
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/condition.h"

namespace janus::sim {

// The route: straight segments joined by curves, with crossing streets.
struct RouteOptions {
  double length_m = 800;       // Drivable route length, metres, in [100, 10000].
  double end_margin_m = 60;    // Street built beyond each end of the drivable route.
  double min_straight_m = 50;  // Straight segment length range, metres.
  double max_straight_m = 180;
  double curve_probability = 0.7;  // Probability that a straight is followed by a curve.
  double min_curve_radius_m = 30;  // Curve radius range (centreline), metres.
  double max_curve_radius_m = 90;
  double min_curve_angle_deg = 15;  // Curve turning angle range, degrees.
  double max_curve_angle_deg = 70;
  double max_heading_deg = 75;          // |heading| stays below this (the route never loops).
  double intersection_spacing_m = 150;  // Mean distance between crossing streets (0 = none).
  double cross_street_length_m = 45;    // Length of each crossing-street arm, metres.
  double lane_width_m = 3.5;            // One lane; the road has two.
  double parking_lane_width_m = 2.2;    // Parking lane between each lane and the kerb.
  double sidewalk_width_m = 3.0;        // Sidewalk width each side.
  double kerb_height_m = 0.15;          // Sidewalk height above the road.

  void Check() const;
};

// How much of everything lines the street.
struct DensityOptions {
  double building_frontage = 0.8;   // Fraction of the frontage with buildings, [0, 1].
  double min_building_width_m = 8;  // Frontage width range of one building.
  double max_building_width_m = 24;
  double min_building_height_m = 6;  // Height range.
  double max_building_height_m = 24;
  double max_setback_m = 8;            // Buildings stand 0..max_setback_m behind the sidewalk.
  double backdrop_buildings = 0.7;     // Probability of a second-row building behind each lot.
  double tree_spacing_m = 14;          // Mean distance between street trees per side (0 = none).
  double lamp_spacing_m = 32;          // Street lamps per side.
  double pole_spacing_m = 70;          // Utility poles per side.
  double sign_spacing_m = 60;          // Traffic signs per side.
  double parking_slot_m = 6.5;         // Length of a parking slot along the kerb.
  double parked_car_fraction = 0.5;    // Fraction of parking slots occupied by default, [0, 1].
  double fence_probability = 0.5;      // Probability of a fence in front of a set-back lot.
  double hedge_probability = 0.3;      // Probability of a hedge in front of a set-back lot.
  double pedestrian_spacing_m = 60;    // Pedestrians (movable) per side (0 = none).
  double bicycle_spacing_m = 90;       // Parked bicycles (movable) per side (0 = none).
  double neighbourhood_scale_m = 700;  // Wavelength of the urban-to-residential variation
                                       // along the route (0 = uniform street).
  // How distinct the buildings' colours are: each facade's colour is its material's base
  // colour (13 in all) jittered per channel by this times the material's jitter (glass 0.15,
  // concrete 0.2, brick 0.1, plaster 0.06). 1 = the default look; 0 = every building of a base
  // colour alike. It changes colours only: the world's geometry is the same for every value.
  double facade_colour_spread = 1;
  // Shop signs: the probability that a street-front building carries a sign board above its
  // ground floor (a band of one saturated colour with a block of another on it, both drawn
  // at random: local, place-specific content). 0 (the default) = none. The signs are added
  // after everything else from their own random stream, so every other object of the world
  // is the same for every value.
  double shop_sign_probability = 0;

  void Check() const;
};

struct WorldOptions {
  uint64_t seed = 1;  // World seed: everything procedural derives from it.
  RouteOptions route;
  DensityOptions density;

  void Check() const;
};

// The vehicle's cameras. Vehicle frame: x forward, y left, z up, origin on the ground.
struct RigOptions {
  int width = 640;                  // Image width, pixels.
  int height = 480;                 // Image height, pixels.
  double hfov_deg = 65;             // Horizontal field of view, degrees, in (0, 170).
  double camera_height_m = 1.6;     // Height of every camera above the ground.
  double front_x_m = 0;             // Front camera position along the vehicle x axis.
  double rear_x_m = 0;              // Rear camera position along the vehicle x axis.
  double pitch_deg = 0;             // Downward tilt of every camera, degrees.
  double stereo_baseline_m = 0.54;  // Distance to the right-hand stereo partner (KITTI).
  // Cameras to render: any of front, rear, front_right, rear_right.
  std::vector<std::string> cameras = {"front", "rear", "front_right", "rear_right"};

  void Check() const;
};

// One drive along the route.
struct TraverseOptions {
  std::string name = "traverse";      // Folder name, unique within the world.
  std::string direction = "forward";  // "forward" (increasing route distance) or "backward".
  ConditionSpec condition;            // Appearance (preset or interpolation).
  double frame_spacing_m = 2;         // Metres between frames, in [0.5, 10].
  double lane_offset_m = 1.75;        // Vehicle offset from the centreline into the right-hand
                                      // lane of its direction of travel, metres.
  double yaw_jitter_deg = 0.6;        // Bound of the smooth seeded yaw jitter, degrees.
  double pitch_jitter_deg = 0.3;      // Bound of the pitch jitter, degrees.
  double lateral_jitter_m = 0.25;     // Bound of the lateral jitter, metres.
  double gps_noise_m = 3;             // Std. dev. of the GPS-like position noise per axis.
  double scene_change_fraction = 0;   // Fraction of movable groups flipped (present <->
                                      // absent) relative to the world's default, [0, 1].
  double speed_mps = 10;              // Vehicle speed for the frame times.
  double start_m = -1;                // Route distance of the first frame (-1 = drivable
  double end_m = -1;                  // start / end, Scene::drive_begin_m / drive_end_m).
  uint64_t seed = 0;                  // Jitter / GPS / scene-change seed (0 = derived from
                                      // the world seed and the name).
  std::vector<std::string> cameras;   // Cameras of this traverse (any of the rig's camera
                                      // names; empty = RigOptions::cameras).

  void Check() const;
};

// Everything a world YAML holds.
struct WorldSpec {
  std::string source;  // File it was read from.
  WorldOptions world;
  RigOptions rig;
  std::vector<TraverseOptions> traverses;
};

// Reads a world YAML. Unknown keys, bad values, unknown presets, alpha outside [0, 1],
// spacing <= 0, or a traverse range shorter than its frames need: InputError "file:line:
// key 'traverses[1].frame_spacing_m': ...".
WorldSpec LoadWorldSpec(const std::filesystem::path& path);
// The same from YAML text (`name` is used in messages).
WorldSpec LoadWorldSpecFromString(const std::string& yaml, const std::string& name);

}  // namespace janus::sim

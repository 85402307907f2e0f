// Traverses: a vehicle driving the route with a camera rig under one condition.
//
//   TraversePlan plan = PlanTraverse(scene, traverse_options, rig_options);
//   DatasetWriter w(dir);
//   w.WriteTraverse(plan.info);  w.WritePoses(plan.info.name, plan.poses);
//   for (const MountedCamera& cam : plan.cameras) w.WriteCalib(plan.info.name, cam);
//   // render objects with (!o.movable || plan.present_groups.count(o.group)) under
//   // plan.condition from WorldFromCamera(pose.world_from_vehicle, cam.camera_from_vehicle).
#pragma once

#include <set>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/geometry.h"
#include "sim/condition.h"
#include "sim/scene.h"
#include "sim/world_options.h"

namespace janus::sim {

struct TraversePlan {
  TraverseInfo info;                     // traverse.yaml contents (condition params, ...).
  std::vector<FramePose> poses;          // One per frame; distance_m is the route distance.
  std::vector<MountedCamera> cameras;    // The rig, in RigOptions::cameras order.
  std::set<std::string> present_groups;  // Movable groups present in this traverse.
  Condition condition;                   // Resolved appearance.
};

// The rig's cameras. Camera frame is OpenCV's (x right, y down, z forward); front looks
// along vehicle +x, rear along -x (yaw 180 degrees); X_right is the partner of X at
// +stereo_baseline_m along X's own x (right) axis.
std::vector<MountedCamera> MakeRig(const RigOptions& rig);

// A point of the route at route distance s (clamped to the route): position and heading,
// interpolated between Scene::route samples.
RoutePoint RouteAt(const Scene& scene, double s);

// Movable groups present in a traverse: the world's default state (params
// default_present) with exactly round(change_fraction * number of groups) groups flipped,
// chosen by `seed`. change_fraction 0 gives the default state.
std::set<std::string> PresentGroups(const Scene& scene, double change_fraction, uint64_t seed);

// Plans a traverse. InputError (naming the traverse) when its range does not fit two
// frames, lies outside the route, or the lane offset is off the road.
TraversePlan PlanTraverse(const Scene& scene, const TraverseOptions& traverse,
                          const RigOptions& rig);

}  // namespace janus::sim

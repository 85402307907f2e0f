#include "sim/traverse.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/rng.h"

namespace janus::sim {

namespace {

double WrapAngle(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a <= -M_PI) a += 2 * M_PI;
  return a;
}

std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// A smooth seeded signal bounded by |amplitude|: a weighted sum of three sinusoids of
// random wavelength and phase (weights sum to 1), as a function of route distance.
class SmoothJitter {
 public:
  SmoothJitter(Rng* rng, double amplitude) : amplitude_(amplitude) {
    const double lo[3] = {15, 6, 2.5}, hi[3] = {40, 15, 6};
    for (int k = 0; k < 3; ++k) {
      wavelength_[k] = rng->Uniform(lo[k], hi[k]);
      phase_[k] = rng->Uniform(0, 2 * M_PI);
    }
  }
  double operator()(double s) const {
    double v = 0;
    for (int k = 0; k < 3; ++k)
      v += kWeights[k] * std::sin(2 * M_PI * s / wavelength_[k] + phase_[k]);
    return amplitude_ * v;
  }

 private:
  static constexpr double kWeights[3] = {0.5, 0.3, 0.2};
  double amplitude_;
  double wavelength_[3];
  double phase_[3];
};

}  // namespace

std::vector<MountedCamera> MakeRig(const RigOptions& rig) {
  rig.Check();
  const double pitch = rig.pitch_deg * M_PI / 180;
  // Camera axes in the vehicle frame for a forward-looking camera.
  Eigen::Matrix3d base;
  base.col(0) = Eigen::Vector3d(0, -1, 0);  // camera x (right) = vehicle -y
  base.col(1) = Eigen::Vector3d(0, 0, -1);  // camera y (down)  = vehicle -z
  base.col(2) = Eigen::Vector3d(1, 0, 0);   // camera z (fwd)   = vehicle +x
  std::vector<MountedCamera> cams;
  for (const std::string& name : rig.cameras) {
    const bool rear = name.rfind("rear", 0) == 0;
    const bool partner = name.size() > 6 && name.substr(name.size() - 6) == "_right";
    const Eigen::Matrix3d R = Eigen::AngleAxisd(rear ? M_PI : 0.0, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * base;
    Eigen::Vector3d position(rear ? rig.rear_x_m : rig.front_x_m, 0, rig.camera_height_m);
    if (partner) position += rig.stereo_baseline_m * R.col(0);
    Pose vehicle_from_camera;
    vehicle_from_camera.rotation = Eigen::Quaterniond(R).normalized();
    vehicle_from_camera.translation = position;
    MountedCamera cam;
    cam.name = name;
    cam.camera = Camera::FromHorizontalFov(rig.width, rig.height, rig.hfov_deg);
    cam.camera_from_vehicle = vehicle_from_camera.Inverse();
    cams.push_back(cam);
  }
  return cams;
}

RoutePoint RouteAt(const Scene& scene, double s) {
  JANUS_CHECK(!scene.route.empty());
  const auto& r = scene.route;
  if (s <= r.front().distance_m) return r.front();
  if (s >= r.back().distance_m) return r.back();
  auto it = std::upper_bound(r.begin(), r.end(), s,
                             [](double v, const RoutePoint& p) { return v < p.distance_m; });
  const RoutePoint& b = *it;
  const RoutePoint& a = *(it - 1);
  const double span = b.distance_m - a.distance_m;
  const double t = span > 0 ? (s - a.distance_m) / span : 0;
  RoutePoint p;
  p.distance_m = s;
  p.xy = a.xy + t * (b.xy - a.xy);
  p.heading = WrapAngle(a.heading + t * WrapAngle(b.heading - a.heading));
  return p;
}

std::set<std::string> PresentGroups(const Scene& scene, double change_fraction, uint64_t seed) {
  JANUS_CHECK(change_fraction >= 0 && change_fraction <= 1);
  std::map<std::string, bool> default_present;  // sorted by group
  for (const auto& o : scene.objects) {
    if (!o.movable || o.group.empty() || default_present.count(o.group)) continue;
    auto it = o.params.find("default_present");
    default_present[o.group] = it == o.params.end() || it->second != 0;
  }
  std::vector<std::string> groups;
  for (const auto& [g, p] : default_present) groups.push_back(g);
  const int n = static_cast<int>(groups.size());
  const int flips = static_cast<int>(std::lround(change_fraction * n));
  Rng rng(DeriveSeed(seed, "scene_change"));
  for (int i = 0; i < flips; ++i) std::swap(groups[i], groups[rng.UniformInt(i, n - 1)]);
  for (int i = 0; i < flips; ++i) default_present[groups[i]] = !default_present[groups[i]];
  std::set<std::string> present;
  for (const auto& [g, p] : default_present)
    if (p) present.insert(g);
  return present;
}

TraversePlan PlanTraverse(const Scene& scene, const TraverseOptions& t, const RigOptions& rig) {
  t.Check();
  rig.Check();
  if (scene.route.size() < 2)
    JANUS_INPUT_ERROR("traverse '" << t.name << "': the scene has no route");
  const std::string where = "traverse '" + t.name + "'";
  TraversePlan plan;
  try {
    plan.condition = t.condition.Resolve();
  } catch (const InputError& e) {
    JANUS_INPUT_ERROR(where << ": condition: " << e.what());
  }

  const double route_end = scene.route.back().distance_m;
  const bool has_drive = scene.drive_end_m > scene.drive_begin_m;
  const double begin = t.start_m >= 0 ? t.start_m : (has_drive ? scene.drive_begin_m : 0.0);
  const double end = t.end_m >= 0 ? t.end_m : (has_drive ? scene.drive_end_m : route_end);
  if (begin > route_end || end > route_end)
    JANUS_INPUT_ERROR(where << ": range [" << begin << ", " << end
                            << "] m lies beyond the end of the route (" << route_end << " m)");
  if (end - begin < t.frame_spacing_m)
    JANUS_INPUT_ERROR(where << ": the traverse covers " << end - begin
                            << " m of route but needs at least 2 frames at frame_spacing_m = "
                            << t.frame_spacing_m);
  if (t.lane_offset_m + t.lateral_jitter_m > scene.lane_width_m)
    JANUS_INPUT_ERROR(where << ": lane_offset_m + jitter lateral_m = "
                            << t.lane_offset_m + t.lateral_jitter_m
                            << " leaves the lane (lane_width_m = " << scene.lane_width_m << ")");

  const uint64_t seed = t.seed ? t.seed : DeriveSeed(scene.seed, "traverse/" + t.name);
  Rng jitter_rng(DeriveSeed(seed, "jitter"));
  const SmoothJitter yaw_j(&jitter_rng, t.yaw_jitter_deg * M_PI / 180);
  const SmoothJitter pitch_j(&jitter_rng, t.pitch_jitter_deg * M_PI / 180);
  const SmoothJitter lat_j(&jitter_rng, t.lateral_jitter_m);
  Rng gps_rng(DeriveSeed(seed, "gps"));

  const bool forward = t.direction == "forward";
  const int n = static_cast<int>(std::floor((end - begin) / t.frame_spacing_m + 1e-9)) + 1;
  for (int k = 0; k < n; ++k) {
    const double travelled = k * t.frame_spacing_m;
    const double s = forward ? begin + travelled : end - travelled;
    const RoutePoint rp = RouteAt(scene, s);
    const double travel_heading = forward ? rp.heading : WrapAngle(rp.heading + M_PI);
    const Eigen::Vector2d right(std::sin(travel_heading), -std::cos(travel_heading));
    const Eigen::Vector2d xy = rp.xy + (t.lane_offset_m + lat_j(travelled)) * right;
    FramePose f;
    f.frame = k;
    f.t = travelled / t.speed_mps;
    f.distance_m = s;
    f.world_from_vehicle =
        VehiclePose(Eigen::Vector3d(xy.x(), xy.y(), 0),
                    WrapAngle(travel_heading + yaw_j(travelled)), pitch_j(travelled));
    f.gps =
        xy + Eigen::Vector2d(gps_rng.Normal(0, t.gps_noise_m), gps_rng.Normal(0, t.gps_noise_m));
    plan.poses.push_back(f);
  }

  if (t.cameras.empty()) {
    plan.cameras = MakeRig(rig);
  } else {
    RigOptions subset = rig;
    subset.cameras = t.cameras;
    plan.cameras = MakeRig(subset);
  }
  plan.present_groups = PresentGroups(scene, t.scene_change_fraction, seed);

  TraverseInfo& info = plan.info;
  info.name = t.name;
  info.condition = plan.condition.name;
  info.condition_params = plan.condition.ToMap();
  if (!t.condition.from.empty()) {
    info.condition_from = t.condition.from;
    info.condition_to = t.condition.to;
    info.condition_alpha = t.condition.alpha;
  }
  info.direction = t.direction;
  info.frame_spacing_m = t.frame_spacing_m;
  info.num_frames = n;
  for (const auto& c : plan.cameras) info.cameras.push_back(c.name);
  info.extra["world_seed"] = std::to_string(scene.seed);
  info.extra["traverse_seed"] = std::to_string(seed);
  info.extra["start_m"] = Fmt(begin);
  info.extra["end_m"] = Fmt(end);
  info.extra["lane_offset_m"] = Fmt(t.lane_offset_m);
  info.extra["yaw_jitter_deg"] = Fmt(t.yaw_jitter_deg);
  info.extra["pitch_jitter_deg"] = Fmt(t.pitch_jitter_deg);
  info.extra["lateral_jitter_m"] = Fmt(t.lateral_jitter_m);
  info.extra["gps_noise_m"] = Fmt(t.gps_noise_m);
  info.extra["speed_mps"] = Fmt(t.speed_mps);
  info.extra["scene_change_fraction"] = Fmt(t.scene_change_fraction);
  std::set<std::string> all_groups;
  for (const auto& o : scene.objects)
    if (o.movable && !o.group.empty()) all_groups.insert(o.group);
  std::string absent;
  for (const auto& g : all_groups) {
    if (plan.present_groups.count(g)) continue;
    if (!absent.empty()) absent += ",";
    absent += g;
  }
  info.extra["movable_groups"] = std::to_string(all_groups.size());
  info.extra["absent_groups"] = absent;
  return plan;
}

}  // namespace janus::sim

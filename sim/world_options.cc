#include "sim/world_options.h"

#include <algorithm>
#include <set>

#include "core/error.h"
#include "core/options.h"
#include "core/safe_path.h"

namespace janus::sim {

namespace {
// Every name one of the rig's cameras, listed once.
void CheckCameraNames(const std::string& type, const std::vector<std::string>& cameras) {
  static const std::vector<std::string> known = {"front", "rear", "front_right", "rear_right"};
  std::set<std::string> seen;
  for (const auto& c : cameras) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      std::string msg = "unknown camera '" + c + "'";
      const std::string guess = DidYouMean(c, known);
      if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
      throw OptionViolation(type, "cameras", c,
                            "cameras in {front, rear, front_right, rear_right}; " + msg);
    }
    if (!seen.insert(c).second)
      throw OptionViolation(type, "cameras", c, "each camera listed once");
  }
}
}  // namespace

void RouteOptions::Check() const {
  JANUS_CHECK_OPTION(RouteOptions, length_m, length_m >= 100 && length_m <= 10000);
  JANUS_CHECK_OPTION(RouteOptions, end_margin_m, end_margin_m >= 0 && end_margin_m <= 500);
  JANUS_CHECK_OPTION(RouteOptions, min_straight_m, min_straight_m >= 20);
  JANUS_CHECK_OPTION(RouteOptions, max_straight_m, max_straight_m >= min_straight_m);
  JANUS_CHECK_OPTION(RouteOptions, curve_probability,
                     curve_probability >= 0 && curve_probability <= 1);
  JANUS_CHECK_OPTION(RouteOptions, lane_width_m, lane_width_m >= 2 && lane_width_m <= 6);
  JANUS_CHECK_OPTION(RouteOptions, parking_lane_width_m,
                     parking_lane_width_m >= 0 && parking_lane_width_m <= 5);
  JANUS_CHECK_OPTION(RouteOptions, sidewalk_width_m,
                     sidewalk_width_m >= 1 && sidewalk_width_m <= 10);
  JANUS_CHECK_OPTION(
      RouteOptions, min_curve_radius_m,
      min_curve_radius_m >= lane_width_m + parking_lane_width_m + sidewalk_width_m + 5);
  JANUS_CHECK_OPTION(RouteOptions, max_curve_radius_m, max_curve_radius_m >= min_curve_radius_m);
  JANUS_CHECK_OPTION(RouteOptions, min_curve_angle_deg, min_curve_angle_deg > 0);
  JANUS_CHECK_OPTION(RouteOptions, max_curve_angle_deg,
                     max_curve_angle_deg >= min_curve_angle_deg && max_curve_angle_deg <= 90);
  JANUS_CHECK_OPTION(RouteOptions, max_heading_deg, max_heading_deg >= 0 && max_heading_deg <= 85);
  JANUS_CHECK_OPTION(RouteOptions, intersection_spacing_m,
                     intersection_spacing_m == 0 || intersection_spacing_m >= 40);
  JANUS_CHECK_OPTION(RouteOptions, cross_street_length_m,
                     cross_street_length_m >= 10 && cross_street_length_m <= 200);
  JANUS_CHECK_OPTION(RouteOptions, kerb_height_m, kerb_height_m >= 0 && kerb_height_m <= 0.5);
}

void DensityOptions::Check() const {
  JANUS_CHECK_OPTION(DensityOptions, building_frontage,
                     building_frontage >= 0 && building_frontage <= 1);
  JANUS_CHECK_OPTION(DensityOptions, min_building_width_m, min_building_width_m >= 3);
  JANUS_CHECK_OPTION(DensityOptions, max_building_width_m,
                     max_building_width_m >= min_building_width_m);
  JANUS_CHECK_OPTION(DensityOptions, min_building_height_m, min_building_height_m >= 2);
  JANUS_CHECK_OPTION(
      DensityOptions, max_building_height_m,
      max_building_height_m >= min_building_height_m && max_building_height_m <= 300);
  JANUS_CHECK_OPTION(DensityOptions, max_setback_m, max_setback_m >= 0 && max_setback_m <= 50);
  JANUS_CHECK_OPTION(DensityOptions, backdrop_buildings,
                     backdrop_buildings >= 0 && backdrop_buildings <= 1);
  JANUS_CHECK_OPTION(DensityOptions, tree_spacing_m, tree_spacing_m == 0 || tree_spacing_m >= 3);
  JANUS_CHECK_OPTION(DensityOptions, lamp_spacing_m, lamp_spacing_m == 0 || lamp_spacing_m >= 5);
  JANUS_CHECK_OPTION(DensityOptions, pole_spacing_m, pole_spacing_m == 0 || pole_spacing_m >= 5);
  JANUS_CHECK_OPTION(DensityOptions, sign_spacing_m, sign_spacing_m == 0 || sign_spacing_m >= 5);
  JANUS_CHECK_OPTION(DensityOptions, parking_slot_m, parking_slot_m >= 5 && parking_slot_m <= 20);
  JANUS_CHECK_OPTION(DensityOptions, parked_car_fraction,
                     parked_car_fraction >= 0 && parked_car_fraction <= 1);
  JANUS_CHECK_OPTION(DensityOptions, fence_probability,
                     fence_probability >= 0 && fence_probability <= 1);
  JANUS_CHECK_OPTION(DensityOptions, hedge_probability,
                     hedge_probability >= 0 && hedge_probability <= 1);
  JANUS_CHECK_OPTION(DensityOptions, pedestrian_spacing_m,
                     pedestrian_spacing_m == 0 || pedestrian_spacing_m >= 3);
  JANUS_CHECK_OPTION(DensityOptions, bicycle_spacing_m,
                     bicycle_spacing_m == 0 || bicycle_spacing_m >= 3);
  JANUS_CHECK_OPTION(DensityOptions, facade_colour_spread, facade_colour_spread >= 0 && facade_colour_spread <= 8);
  JANUS_CHECK_OPTION(DensityOptions, shop_sign_probability, shop_sign_probability >= 0 && shop_sign_probability <= 1);
  JANUS_CHECK_OPTION(DensityOptions, neighbourhood_scale_m,
                     neighbourhood_scale_m == 0 || neighbourhood_scale_m >= 100);
}

void WorldOptions::Check() const {
  route.Check();
  density.Check();
}

void RigOptions::Check() const {
  JANUS_CHECK_OPTION(RigOptions, width, width >= 16 && width <= 8192);
  JANUS_CHECK_OPTION(RigOptions, height, height >= 16 && height <= 8192);
  JANUS_CHECK_OPTION(RigOptions, hfov_deg, hfov_deg > 0 && hfov_deg < 170);
  JANUS_CHECK_OPTION(RigOptions, camera_height_m, camera_height_m > 0 && camera_height_m <= 10);
  JANUS_CHECK_OPTION(RigOptions, pitch_deg, pitch_deg >= -45 && pitch_deg <= 45);
  JANUS_CHECK_OPTION(RigOptions, stereo_baseline_m,
                     stereo_baseline_m > 0 && stereo_baseline_m <= 5);
  if (cameras.empty()) throw OptionViolation("RigOptions", "cameras", "[]", "!cameras.empty()");
  CheckCameraNames("RigOptions", cameras);
}

void TraverseOptions::Check() const {
  // The name becomes a folder of the dataset: a plain safe name (never '..', '/x', 'a/b').
  JANUS_CHECK_OPTION(TraverseOptions, name, IsSafeName(name));
  JANUS_CHECK_OPTION(TraverseOptions, direction, direction == "forward" || direction == "backward");
  JANUS_CHECK_OPTION(TraverseOptions, frame_spacing_m, frame_spacing_m > 0);
  JANUS_CHECK_OPTION(TraverseOptions, frame_spacing_m,
                     frame_spacing_m >= 0.5 && frame_spacing_m <= 10);
  JANUS_CHECK_OPTION(TraverseOptions, lane_offset_m, lane_offset_m >= 0 && lane_offset_m <= 10);
  JANUS_CHECK_OPTION(TraverseOptions, yaw_jitter_deg, yaw_jitter_deg >= 0 && yaw_jitter_deg <= 10);
  JANUS_CHECK_OPTION(TraverseOptions, pitch_jitter_deg,
                     pitch_jitter_deg >= 0 && pitch_jitter_deg <= 10);
  JANUS_CHECK_OPTION(TraverseOptions, lateral_jitter_m,
                     lateral_jitter_m >= 0 && lateral_jitter_m <= 2);
  JANUS_CHECK_OPTION(TraverseOptions, gps_noise_m, gps_noise_m >= 0 && gps_noise_m <= 1000);
  JANUS_CHECK_OPTION(TraverseOptions, scene_change_fraction,
                     scene_change_fraction >= 0 && scene_change_fraction <= 1);
  JANUS_CHECK_OPTION(TraverseOptions, speed_mps, speed_mps >= 0.01 && speed_mps <= 1000);
  JANUS_CHECK_OPTION(TraverseOptions, start_m, start_m == -1 || start_m >= 0);
  JANUS_CHECK_OPTION(TraverseOptions, end_m, end_m == -1 || end_m >= 0);
  JANUS_CHECK_OPTION(TraverseOptions, end_m, start_m == -1 || end_m == -1 || end_m > start_m);
  CheckCameraNames("TraverseOptions", cameras);
}

namespace {

void LoadRoute(YamlMap map, RouteOptions* r) {
  map.Get("length_m", &r->length_m);
  map.Get("end_margin_m", &r->end_margin_m);
  map.Get("min_straight_m", &r->min_straight_m);
  map.Get("max_straight_m", &r->max_straight_m);
  map.Get("curve_probability", &r->curve_probability);
  map.Get("min_curve_radius_m", &r->min_curve_radius_m);
  map.Get("max_curve_radius_m", &r->max_curve_radius_m);
  map.Get("min_curve_angle_deg", &r->min_curve_angle_deg);
  map.Get("max_curve_angle_deg", &r->max_curve_angle_deg);
  map.Get("max_heading_deg", &r->max_heading_deg);
  map.Get("intersection_spacing_m", &r->intersection_spacing_m);
  map.Get("cross_street_length_m", &r->cross_street_length_m);
  map.Get("lane_width_m", &r->lane_width_m);
  map.Get("parking_lane_width_m", &r->parking_lane_width_m);
  map.Get("sidewalk_width_m", &r->sidewalk_width_m);
  map.Get("kerb_height_m", &r->kerb_height_m);
  map.Finish();
  CheckAt(map, [&] { r->Check(); });
}

void LoadDensity(YamlMap map, DensityOptions* d) {
  map.Get("building_frontage", &d->building_frontage);
  map.Get("min_building_width_m", &d->min_building_width_m);
  map.Get("max_building_width_m", &d->max_building_width_m);
  map.Get("min_building_height_m", &d->min_building_height_m);
  map.Get("max_building_height_m", &d->max_building_height_m);
  map.Get("max_setback_m", &d->max_setback_m);
  map.Get("backdrop_buildings", &d->backdrop_buildings);
  map.Get("tree_spacing_m", &d->tree_spacing_m);
  map.Get("lamp_spacing_m", &d->lamp_spacing_m);
  map.Get("pole_spacing_m", &d->pole_spacing_m);
  map.Get("sign_spacing_m", &d->sign_spacing_m);
  map.Get("parking_slot_m", &d->parking_slot_m);
  map.Get("parked_car_fraction", &d->parked_car_fraction);
  map.Get("fence_probability", &d->fence_probability);
  map.Get("hedge_probability", &d->hedge_probability);
  map.Get("pedestrian_spacing_m", &d->pedestrian_spacing_m);
  map.Get("bicycle_spacing_m", &d->bicycle_spacing_m);
  map.Get("neighbourhood_scale_m", &d->neighbourhood_scale_m);
  map.Get("facade_colour_spread", &d->facade_colour_spread);
  map.Get("shop_sign_probability", &d->shop_sign_probability);
  map.Finish();
  CheckAt(map, [&] { d->Check(); });
}

void LoadRig(YamlMap map, RigOptions* r) {
  map.Get("width", &r->width);
  map.Get("height", &r->height);
  map.Get("hfov_deg", &r->hfov_deg);
  map.Get("camera_height_m", &r->camera_height_m);
  map.Get("front_x_m", &r->front_x_m);
  map.Get("rear_x_m", &r->rear_x_m);
  map.Get("pitch_deg", &r->pitch_deg);
  map.Get("stereo_baseline_m", &r->stereo_baseline_m);
  map.Get("cameras", &r->cameras);
  map.Finish();
  CheckAt(map, [&] { r->Check(); });
}

// condition: <preset>  |  {preset: p, overrides: {...}}  |  {from: a, to: b, alpha: x}
void LoadCondition(YamlMap& parent, const std::string& key, ConditionSpec* spec) {
  const YAML::Node node = parent.Raw(key);
  if (!node || node.IsNull()) return;
  auto check_preset = [&](const YamlMap& m, const std::string& k, const std::string& name) {
    try {
      ConditionPreset(name);
    } catch (const InputError& e) {
      m.Fail(k, e.what());
    }
  };
  if (node.IsScalar()) {
    spec->preset = node.Scalar();
    spec->from.clear();
    check_preset(parent, key, spec->preset);
    return;
  }
  YamlMap m = parent.Child(key);
  if (m.Has("from") || m.Has("to") || m.Has("alpha")) {
    m.Require("from", &spec->from);
    m.Require("to", &spec->to);
    m.Require("alpha", &spec->alpha);
    check_preset(m, "from", spec->from);
    check_preset(m, "to", spec->to);
    if (!(spec->alpha >= 0 && spec->alpha <= 1))
      m.Fail("alpha", "alpha = " + internal::OptionValueString(spec->alpha) +
                          ". Violated constraint: 0 <= alpha <= 1");
  } else {
    m.Require("preset", &spec->preset);
    check_preset(m, "preset", spec->preset);
  }
  YamlMap ov = m.Child("overrides");
  for (const auto& k : ov.Keys()) {
    double v = 0;
    ov.Get(k, &v);
    const auto& names = ConditionParameterNames();
    if (std::find(names.begin(), names.end(), k) == names.end()) {
      std::string msg = "unknown condition parameter";
      const std::string guess = DidYouMean(k, names);
      if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
      ov.Fail(k, msg);
    }
    spec->overrides[k] = v;
  }
  m.Finish({"preset", "from", "to", "alpha", "overrides"});
  try {
    spec->Resolve();
  } catch (const OptionViolation& v) {
    m.Fail("overrides", v.what());
  }
}

void LoadTraverse(YamlMap map, TraverseOptions* t) {
  map.Require("name", &t->name);
  map.Get("direction", &t->direction);
  LoadCondition(map, "condition", &t->condition);
  map.Get("frame_spacing_m", &t->frame_spacing_m);
  map.Get("lane_offset_m", &t->lane_offset_m);
  YamlMap jitter = map.Child("jitter");
  jitter.Get("yaw_deg", &t->yaw_jitter_deg);
  jitter.Get("pitch_deg", &t->pitch_jitter_deg);
  jitter.Get("lateral_m", &t->lateral_jitter_m);
  jitter.Finish();
  map.Get("gps_noise_m", &t->gps_noise_m);
  map.Get("scene_change_fraction", &t->scene_change_fraction);
  map.Get("speed_mps", &t->speed_mps);
  map.Get("start_m", &t->start_m);
  map.Get("end_m", &t->end_m);
  map.Get("seed", &t->seed);
  map.Get("cameras", &t->cameras);
  map.Finish();
  try {
    t->Check();
  } catch (const OptionViolation& v) {
    // Jitter fields live in the jitter sub-map under shorter names.
    if (v.field() == "yaw_jitter_deg") jitter.Fail("yaw_deg", v.what());
    if (v.field() == "pitch_jitter_deg") jitter.Fail("pitch_deg", v.what());
    if (v.field() == "lateral_jitter_m") jitter.Fail("lateral_m", v.what());
    map.Fail(v.field(), v.what());
  }
}

WorldSpec LoadFromNode(const YAML::Node& root, const std::string& source) {
  WorldSpec spec;
  spec.source = source;
  YamlMap map(root, source);
  map.Get("seed", &spec.world.seed);
  LoadRoute(map.Child("route"), &spec.world.route);
  LoadDensity(map.Child("density"), &spec.world.density);
  LoadRig(map.Child("rig"), &spec.rig);
  const YAML::Node traverses = map.Raw("traverses");
  if (traverses && !traverses.IsNull()) {
    if (!traverses.IsSequence()) map.Fail("traverses", "expected a list of traverses");
    std::set<std::string> names;
    for (size_t i = 0; i < traverses.size(); ++i) {
      TraverseOptions t;
      YamlMap tm(traverses[i], source, "traverses[" + std::to_string(i) + "]");
      LoadTraverse(tm, &t);
      if (!names.insert(t.name).second) tm.Fail("name", "duplicate traverse name '" + t.name + "'");
      // A traverse must cover at least two frames.
      const double begin = spec.world.route.end_margin_m;
      const double end = begin + spec.world.route.length_m;
      const double s0 = t.start_m < 0 ? begin : t.start_m;
      const double s1 = t.end_m < 0 ? end : t.end_m;
      const double route_total = end + spec.world.route.end_margin_m;
      if (s0 > route_total)
        tm.Fail("start_m", "start_m beyond the end of the route (" +
                               internal::OptionValueString(route_total) + " m)");
      if (s1 > route_total)
        tm.Fail("end_m", "end_m beyond the end of the route (" +
                             internal::OptionValueString(route_total) + " m)");
      if (s1 - s0 < t.frame_spacing_m) {
        tm.Fail(t.end_m >= 0 ? "end_m" : "frame_spacing_m",
                "the traverse covers " + internal::OptionValueString(s1 - s0) +
                    " m of route but needs at least 2 frames at frame_spacing_m = " +
                    internal::OptionValueString(t.frame_spacing_m));
      }
      spec.traverses.push_back(std::move(t));
    }
  }
  map.Finish();
  CheckAt(map, [&] { spec.world.Check(); });
  return spec;
}

}  // namespace

WorldSpec LoadWorldSpec(const std::filesystem::path& path) {
  return LoadFromNode(LoadYamlFile(path), path.string());
}

WorldSpec LoadWorldSpecFromString(const std::string& yaml, const std::string& name) {
  return LoadFromNode(LoadYamlString(yaml, name), name);
}

}  // namespace janus::sim

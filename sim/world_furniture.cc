// Street furniture of the procedural world (sim/world_furniture.h).
#include "sim/world_furniture.h"

#include "core/dataset.h"
#include "sim/world_movables.h"
#include "sim/world_vegetation.h"

namespace janus::sim::worldgen {

using Eigen::Vector2d;
using Eigen::Vector3d;

void StreetFurnitureBuilder::BuildKerbside(VegetationBuilder& vegetation,
                                           MovablesBuilder& movables) {
  const DensityOptions& d = o_.density;
  const auto zones = street_.CrossingZones(W_ + kKerbWidth + S_, 2.0);
  for (int side : {+1, -1}) {
    std::vector<double> used = kerbside_taken_;  // kerbside positions taken
    auto free_at = [&](double s, double gap) {
      if (Intersects(s - gap / 2, s + gap / 2, zones)) return false;
      for (double u : used)
        if (std::abs(u - s) < gap) return false;
      return true;
    };
    // Lamps, staggered between sides.
    if (d.lamp_spacing_m > 0) {
      for (double s = (side > 0 ? 0.25 : 0.75) * d.lamp_spacing_m; s < total_;
           s += d.lamp_spacing_m) {
        const double ss = s + rng_.Uniform(-1.5, 1.5);
        if (!free_at(ss, 2.5)) continue;
        used.push_back(ss);
        Lamp(ss, side);
      }
    }
    if (d.tree_spacing_m > 0) {
      for (double s = rng_.Uniform(0, d.tree_spacing_m); s < total_;
           s += d.tree_spacing_m * rng_.Uniform(0.75, 1.25)) {
        if (!free_at(s, 3.0)) continue;
        used.push_back(s);
        const Vector2d p = route_.Offset(s, side * (kerb_u_ + kKerbWidth + 1.0));
        vegetation.Tree(p, kerb_h_, rng_.Bernoulli(0.5) ? species_street_[side > 0] : -1, 0.8);
      }
    }
    if (d.sign_spacing_m > 0) {
      for (double s = rng_.Uniform(0.2, 1.0) * d.sign_spacing_m; s < total_;
           s += d.sign_spacing_m * rng_.Uniform(0.7, 1.3)) {
        if (!free_at(s, 2.0)) continue;
        used.push_back(s);
        Sign(s, side);
      }
    }
    // Utility poles at the back of the sidewalk.
    if (d.pole_spacing_m > 0) {
      for (double s = rng_.Uniform(0, d.pole_spacing_m); s < total_;
           s += d.pole_spacing_m * rng_.Uniform(0.85, 1.15)) {
        if (Intersects(s - 1, s + 1, zones)) continue;
        UtilityPole(s, side);
      }
    }
    // Pedestrians and parked bicycles on the sidewalk (movable).
    if (d.pedestrian_spacing_m > 0) {
      for (double s = rng_.Uniform(0, d.pedestrian_spacing_m); s < total_;
           s += d.pedestrian_spacing_m * rng_.Uniform(0.5, 1.5)) {
        if (Intersects(s - 1, s + 1, zones)) continue;
        const Vector2d p =
            route_.Offset(s, side * rng_.Uniform(kerb_u_ + kKerbWidth + 0.8, side_u_ - 0.6));
        movables.Pedestrian(p, rng_.Uniform(-kPi, kPi));
      }
    }
    if (d.bicycle_spacing_m > 0) {
      for (double s = rng_.Uniform(0, d.bicycle_spacing_m); s < total_;
           s += d.bicycle_spacing_m * rng_.Uniform(0.6, 1.4)) {
        if (Intersects(s - 1.5, s + 1.5, zones)) continue;
        const Vector2d p = route_.Offset(s, side * (side_u_ - 0.8));
        movables.Bicycle(p, route_.At(s).h + (rng_.Bernoulli(0.5) ? 0 : kPi));
      }
    }
  }
}

void StreetFurnitureBuilder::Lamp(double s, int side) {
  const Frame2 f = route_.At(s);
  const Vector2d p = route_.Offset(s, side * (kerb_u_ + kKerbWidth + 0.5));
  const Vector2d inward = -side * LeftOf(f.h);
  const Vector3d metal = Rgb(0.3, 0.32, 0.33);
  const double h = 7.0;
  SceneObject& pole =
      Cylinder("lamp_pole", kPole, Vector3d(p.x(), p.y(), kerb_h_), 0.08, h, "metal", metal);
  const int part = pole.instance_id;
  pole.params["part_of"] = part;
  SceneObject& arm =
      Box("lamp_arm", kPole, p + inward * 0.9, kerb_h_ + h - 0.12,
          std::atan2(inward.y(), inward.x()), Vector3d(1.8, 0.08, 0.08), "metal", metal);
  arm.params["part_of"] = part;
  const Vector2d hp = p + inward * 1.75;
  SceneObject& head =
      Box("lamp_head", kPole, hp, kerb_h_ + h - 0.3, std::atan2(inward.y(), inward.x()),
          Vector3d(0.6, 0.28, 0.18), "metal", Rgb(0.85, 0.82, 0.7));
  head.params["part_of"] = part;
  head.params["emissive_night"] = 1;
  SceneLight light;
  light.position = Vector3d(hp.x(), hp.y(), kerb_h_ + h - 0.4);
  light.color = Rgb(1.0, 0.85, 0.62);
  light.intensity = 1.0;
  light.range_m = 22;
  scene_.lights.push_back(light);
}

void StreetFurnitureBuilder::Sign(double s, int side) {
  const Frame2 f = route_.At(s);
  const Vector2d p = route_.Offset(s, side * (kerb_u_ + kKerbWidth + 0.35));
  const Vector2d facing = side < 0 ? Vector2d(-Dir(f.h)) : Vector2d(Dir(f.h));
  SceneObject& pole = Cylinder("sign_pole", kPole, Vector3d(p.x(), p.y(), kerb_h_), 0.035, 2.7,
                               "metal", Rgb(0.55, 0.56, 0.57));
  const int part = pole.instance_id;
  pole.params["part_of"] = part;
  const int kind = rng_.UniformInt(0, 3);
  static const Vector3d kColors[] = {Rgb(0.8, 0.1, 0.1), Rgb(0.1, 0.25, 0.7), Rgb(0.95, 0.8, 0.1),
                                     Rgb(0.95, 0.95, 0.95)};
  const Vector3d color = kColors[rng_.UniformInt(0, 3)];
  const double yaw = std::atan2(facing.y(), facing.x()) - kPi / 2;  // local +y = facing
  const Vector2d c = p + facing * 0.06;
  const double zc = kerb_h_ + 2.35;
  // Rotation taking local z to `facing` (and local x horizontal, local y down).
  const Eigen::Quaterniond upright(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(-kPi / 2, Vector3d::UnitX()));
  SceneObject* plate = nullptr;
  if (kind == 1) {
    plate = &Box("sign_plate", kTrafficSign, c, zc - 0.35, yaw, Vector3d(0.6, 0.03, 0.7), "paint",
                 color);
  } else if (kind == 0) {
    plate = &Add("sign_plate", kTrafficSign, Shape::kCylinder, "paint", color);
    plate->world_from_object.rotation = upright;
    plate->world_from_object.translation = Vector3d(c.x(), c.y(), zc);
    plate->size = Vector3d(0.33, 0.33, 0.03);
  } else {
    std::vector<Vector2d> pts;
    const int n = kind == 2 ? 3 : 8;
    const double r = kind == 2 ? 0.45 : 0.36;
    for (int i = 0; i < n; ++i) {
      const double a =
          (kind == 2 ? -kPi / 2 : kPi / 8) + 2 * kPi * i / n;  // triangle apex up (local y down)
      pts.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    if (PolygonArea(pts) < 0) std::reverse(pts.begin(), pts.end());
    plate =
        &Add("sign_plate", kTrafficSign, Shape::kPolygon, "paint", kind == 3 ? kColors[0] : color);
    plate->world_from_object.rotation = upright;
    plate->world_from_object.translation = Vector3d(c.x(), c.y(), zc);
    plate->polygon = pts;
    plate->size = Vector3d::Zero();
  }
  plate->params["sign_kind"] = kind;
  plate->params["part_of"] = part;
}

void StreetFurnitureBuilder::UtilityPole(double s, int side) {
  const Vector2d p = route_.Offset(s, side * (side_u_ - 0.35));
  SceneObject& pole = Cylinder("utility_pole", kPole, Vector3d(p.x(), p.y(), kerb_h_), 0.14, 9.0,
                               "wood", Jitter(rng_, Rgb(0.35, 0.27, 0.2), 0.15));
  pole.params["part_of"] = pole.instance_id;
  const int part = pole.instance_id;
  const Vector3d wood = pole.color;
  const Frame2 f = route_.At(s);
  SceneObject& arm = Box("crossarm", kPole, p, kerb_h_ + 8.2, f.h + kPi / 2,
                         Vector3d(1.8, 0.12, 0.12), "wood", wood);
  arm.params["part_of"] = part;
}

void StreetFurnitureBuilder::Bollard(const Vector2d& b) {
  SceneObject& bo = Cylinder("bollard", kPole, Vector3d(b.x(), b.y(), kerb_h_), 0.08, 0.9, "metal",
                             Rgb(0.2, 0.2, 0.22));
  bo.params["part_of"] = bo.instance_id;
}

void StreetFurnitureBuilder::TrafficLight(double s, int side, int state) {
  const Frame2 f = route_.At(s);
  const Vector2d facing = side < 0 ? Vector2d(-Dir(f.h)) : Vector2d(Dir(f.h));  // toward drivers
  const Vector2d base = route_.Offset(s, side * (kerb_u_ + kKerbWidth + 0.5));
  const Vector3d metal = Rgb(0.25, 0.26, 0.27);
  SceneObject& pole = Cylinder("traffic_light_pole", kPole, Vector3d(base.x(), base.y(), kerb_h_),
                               0.1, 5.8, "metal", metal);
  const int part = pole.instance_id;
  pole.params["part_of"] = part;
  const double yaw = std::atan2(facing.y(), facing.x()) - kPi / 2;  // local +y = facing
  auto housing = [&](const Vector2d& p, double z) {
    SceneObject& h = Box("traffic_light", kTrafficLight, p, z, yaw, Vector3d(0.34, 0.28, 0.95),
                         "metal", Rgb(0.12, 0.12, 0.1));
    h.params["part_of"] = part;
    h.params["state"] = state;
    for (int k = 0; k < 3; ++k) {
      const Vector2d lp = p + facing * 0.15;
      SceneObject& l = Add("traffic_light_lamp", kTrafficLight, Shape::kEllipsoid, "glass",
                           k == 0   ? Rgb(0.8, 0.1, 0.05)
                           : k == 1 ? Rgb(0.9, 0.6, 0.05)
                                    : Rgb(0.1, 0.75, 0.3));
      l.world_from_object = Placement(Vector3d(lp.x(), lp.y(), z + 0.78 - 0.3 * k), yaw);
      l.size = Vector3d(0.11, 0.05, 0.11);
      l.params["light"] = k;
      l.params["on"] = (k == 0 && state == 0) || (k == 1 && state == 1) || (k == 2 && state == 2);
      l.params["emissive_night"] = 1;
      l.params["part_of"] = part;
    }
  };
  housing(base + facing * 0.2, kerb_h_ + 2.2);
  // Mast arm toward the centre line, a second light over the lane.
  const Vector2d inward = -side * LeftOf(f.h);
  const double arm_len = kerb_u_ + kKerbWidth + 0.5 - W_ * 0.5;
  SceneObject& arm =
      Box("traffic_light_arm", kPole, base + inward * (arm_len / 2), kerb_h_ + 5.6,
          std::atan2(inward.y(), inward.x()), Vector3d(arm_len, 0.12, 0.12), "metal", metal);
  arm.params["part_of"] = part;
  housing(base + inward * arm_len + facing * 0.2, kerb_h_ + 4.6);
  kerbside_taken_.push_back(s);
}

void StreetFurnitureBuilder::Fence(const Vector2d& c, double yaw, double w) {
  const int style = rng_.UniformInt(0, 2);
  SceneObject& f =
      Box("fence", kFence, c, 0.0, yaw, Vector3d(w - 0.4, 0.06, rng_.Uniform(0.9, 1.6)),
          style == 1 ? "metal" : "wood",
          style == 1 ? Rgb(0.3, 0.32, 0.3) : Jitter(rng_, Rgb(0.55, 0.45, 0.35), 0.2));
  f.params["fence_style"] = style;
}

}  // namespace janus::sim::worldgen

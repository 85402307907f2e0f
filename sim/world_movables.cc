// Vehicles and people of the procedural world (sim/world_movables.h).
#include "sim/world_movables.h"

#include <string>

#include "core/dataset.h"

namespace janus::sim::worldgen {

using Eigen::Vector2d;
using Eigen::Vector3d;

void MovablesBuilder::BuildParking() {
  const DensityOptions& d = o_.density;
  if (o_.route.parking_lane_width_m < 1.8) return;
  const auto zones = street_.CrossingZones(W_, 12.0);
  for (int side : {+1, -1}) {
    for (double s = rng_.Uniform(0, d.parking_slot_m); s + d.parking_slot_m < total_;
         s += d.parking_slot_m) {
      const double mid = s + d.parking_slot_m / 2;
      if (Intersects(s, s + d.parking_slot_m, zones)) continue;
      const Frame2 f = route_.At(mid);
      const Vector2d p =
          route_.Offset(mid, side * (kerb_u_ - o_.route.parking_lane_width_m / 2 + 0.1));
      const double yaw = (side < 0 ? f.h : f.h + kPi) + rng_.Uniform(-0.03, 0.03);
      Car(p, yaw, rng_.Bernoulli(d.parked_car_fraction));
    }
  }
}

void MovablesBuilder::Pedestrian(const Vector2d& p, double yaw) {
  const std::string g = NextGroup("pedestrian");
  const bool present = rng_.Bernoulli(0.6);
  const double h = rng_.Uniform(1.55, 1.9);
  static const Vector3d kClothes[] = {Rgb(0.1, 0.1, 0.12), Rgb(0.2, 0.25, 0.45),
                                      Rgb(0.55, 0.1, 0.1), Rgb(0.4, 0.4, 0.38),
                                      Rgb(0.7, 0.6, 0.4),  Rgb(0.15, 0.35, 0.2)};
  SceneObject& legs = Box("pedestrian_legs", kPedestrian, p, kerb_h_, yaw,
                          Vector3d(0.3, 0.22, 0.47 * h), "cloth", kClothes[rng_.UniformInt(0, 5)]);
  const int part = legs.instance_id;
  MarkMovable(legs, g, present, part);
  SceneObject& torso = Add("pedestrian_torso", kPedestrian, Shape::kEllipsoid, "cloth",
                           kClothes[rng_.UniformInt(0, 5)]);
  torso.world_from_object = Placement(Vector3d(p.x(), p.y(), kerb_h_ + 0.62 * h), yaw);
  torso.size = Vector3d(0.21, 0.14, 0.17 * h);
  MarkMovable(torso, g, present, part);
  SceneObject& head = Add("pedestrian_head", kPedestrian, Shape::kEllipsoid, "skin",
                          Jitter(rng_, Rgb(0.75, 0.58, 0.45), 0.3));
  head.world_from_object = Placement(Vector3d(p.x(), p.y(), kerb_h_ + 0.91 * h), yaw);
  head.size = Vector3d(0.1, 0.11, 0.12);
  MarkMovable(head, g, present, part);
}

void MovablesBuilder::Bicycle(const Vector2d& p, double yaw) {
  const std::string g = NextGroup("bicycle");
  const bool present = rng_.Bernoulli(0.6);
  static const Vector3d kFrame[] = {Rgb(0.1, 0.1, 0.1), Rgb(0.7, 0.1, 0.1), Rgb(0.1, 0.3, 0.6),
                                    Rgb(0.8, 0.8, 0.8)};
  const Vector3d color = kFrame[rng_.UniformInt(0, 3)];
  SceneObject& frame = Box("bicycle_frame", kBicycle, p, kerb_h_ + 0.45, yaw,
                           Vector3d(1.0, 0.05, 0.45), "metal", color);
  const int part = frame.instance_id;
  MarkMovable(frame, g, present, part);
  for (double e : {-0.55, 0.55}) {
    const Vector2d c = p + e * Dir(yaw);
    SceneObject& w =
        Add("bicycle_wheel", kBicycle, Shape::kCylinder, "rubber", Rgb(0.05, 0.05, 0.05));
    // Axis horizontal, across the bicycle (local y): rotate z -> y.
    w.world_from_object.rotation = Eigen::Quaterniond(
        Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(kPi / 2, Vector3d::UnitX()));
    const Vector2d off = LeftOf(yaw) * 0.02;  // cylinder base at -0.02 along the axis
    w.world_from_object.translation = Vector3d(c.x() + off.x(), c.y() + off.y(), kerb_h_ + 0.34);
    w.size = Vector3d(0.34, 0.34, 0.04);
    MarkMovable(w, g, present, part);
  }
}

void MovablesBuilder::Car(const Vector2d& p, double yaw, bool present) {
  const std::string g = NextGroup("car");
  static const Vector3d kPaint[] = {
      Rgb(0.8, 0.8, 0.82),   Rgb(0.08, 0.08, 0.09), Rgb(0.45, 0.46, 0.48), Rgb(0.6, 0.05, 0.05),
      Rgb(0.05, 0.15, 0.45), Rgb(0.9, 0.9, 0.88),   Rgb(0.15, 0.3, 0.15),  Rgb(0.75, 0.55, 0.1)};
  const Vector3d paint = Jitter(rng_, kPaint[rng_.UniformInt(0, 7)], 0.08);
  const double len = rng_.Uniform(3.9, 4.9), wid = rng_.Uniform(1.7, 1.9),
               body_h = rng_.Uniform(0.65, 0.85);
  const bool van = rng_.Bernoulli(0.12);
  SceneObject& body = Box("car_body", kCar, p, 0.28, yaw,
                          Vector3d(len, wid, van ? body_h + 0.9 : body_h), "car_paint", paint);
  const int part = body.instance_id;
  MarkMovable(body, g, present, part);
  if (!van) {
    const double cab_len = len * rng_.Uniform(0.45, 0.6);
    const Vector2d cp = p - Dir(yaw) * (len * rng_.Uniform(0.0, 0.08));
    SceneObject& cab =
        Box("car_cabin", kCar, cp, 0.28 + body_h, yaw,
            Vector3d(cab_len, wid * 0.9, rng_.Uniform(0.45, 0.6)), "car_glass", paint * 0.6);
    MarkMovable(cab, g, present, part);
  }
  for (double ex : {-0.36, 0.36})
    for (double ey : {-1.0, 1.0}) {
      const Vector2d c = p + Dir(yaw) * (ex * len) + LeftOf(yaw) * (ey * (wid / 2 - 0.12) - 0.11);
      SceneObject& w = Add("car_wheel", kCar, Shape::kCylinder, "rubber", Rgb(0.04, 0.04, 0.04));
      w.world_from_object.rotation =
          Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-kPi / 2, Vector3d::UnitX()));
      w.world_from_object.translation = Vector3d(c.x(), c.y(), 0.33);
      w.size = Vector3d(0.33, 0.33, 0.22);
      MarkMovable(w, g, present, part);
    }
}

}  // namespace janus::sim::worldgen

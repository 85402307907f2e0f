// The shared state and object primitives of the world builder (sim/world_context.h).
#include "sim/world_context.h"

#include <algorithm>
#include <cstdio>

#include "core/error.h"

#ifndef JANUS_VERSION_STRING
#define JANUS_VERSION_STRING "0.1.0"
#endif

namespace janus::sim::worldgen {

using Eigen::Vector2d;
using Eigen::Vector3d;

WorldContext::WorldContext(const WorldOptions& o)
    : options(o),
      rng(DeriveSeed(o.seed, "world")),
      tex_rng(DeriveSeed(o.seed, "textures")),
      street(PlanStreet(o.route, rng)) {
  const RouteOptions& r = o.route;
  scene.generator_version = JANUS_VERSION_STRING;
  scene.seed = o.seed;
  scene.lane_width_m = r.lane_width_m;
  scene.drive_begin_m = r.end_margin_m;
  scene.drive_end_m = r.end_margin_m + r.length_m;
  scene.route = SampleRoute(street);
  // Nothing stands on the street: the route's corridor up to the back of the sidewalks,
  // then each crossing arm's.
  const StreetSection& x = street.section;
  for (size_t i = 0; i + 1 < scene.route.size(); ++i)
    space.AddCorridor(scene.route[i].xy, scene.route[i + 1].xy, x.side_u);
  for (const auto& c : street.crossings) {
    const Frame2 f = street.route.At(c.s);
    for (int side : {+1, -1}) {
      if (!c.HasArm(side)) continue;
      const Vector2d a = f.p + side * x.kerb_u * LeftOf(f.h);
      const Vector2d b = f.p + side *
                                   (x.side_u + r.cross_street_length_m -
                                    (x.lane_width + kKerbWidth + x.sidewalk_width)) *
                                   LeftOf(f.h);
      space.AddCorridor(a, b, x.lane_width + kKerbWidth + x.sidewalk_width);
    }
  }
}

PartBuilder::PartBuilder(WorldContext& ctx)
    : ctx_(ctx),
      o_(ctx.options),
      rng_(ctx.rng),
      route_(ctx.street.route),
      street_(ctx.street),
      space_(ctx.space),
      scene_(ctx.scene),
      W_(ctx.street.section.lane_width),
      kerb_u_(ctx.street.section.kerb_u),
      side_u_(ctx.street.section.side_u),
      kerb_h_(ctx.street.section.kerb_height),
      S_(ctx.street.section.sidewalk_width),
      total_(ctx.street.total_m) {}

SceneObject& PartBuilder::Add(const std::string& type, int class_id, Shape shape,
                              const std::string& material, const Vector3d& color,
                              double texture_scale) {
  SceneObject o;
  o.instance_id = static_cast<int>(scene_.objects.size()) + 1;
  o.class_id = class_id;
  o.type = type;
  o.shape = shape;
  o.material = material;
  o.color = color;
  o.texture_seed = ctx_.tex_rng.Next();
  o.texture_scale_m = texture_scale;
  scene_.objects.push_back(std::move(o));
  return scene_.objects.back();
}

Pose PartBuilder::Placement(const Vector3d& t, double yaw) {
  Pose p;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
  p.translation = t;
  return p;
}

SceneObject& PartBuilder::Box(const std::string& type, int cls, const Vector2d& c, double base,
                              double yaw, const Vector3d& size, const std::string& mat,
                              const Vector3d& color, double tex_scale) {
  SceneObject& o = Add(type, cls, Shape::kBox, mat, color, tex_scale);
  o.world_from_object = Placement(Vector3d(c.x(), c.y(), base + size.z() / 2), yaw);
  o.size = size;
  return o;
}

SceneObject& PartBuilder::Cylinder(const std::string& type, int cls, const Vector3d& base,
                                   double radius, double height, const std::string& mat,
                                   const Vector3d& color) {
  SceneObject& o = Add(type, cls, Shape::kCylinder, mat, color, 1.0);
  o.world_from_object = Placement(base, 0);
  o.size = Vector3d(radius, radius, height);
  return o;
}

SceneObject& PartBuilder::Polygon(const std::string& type, int cls, std::vector<Vector2d> pts,
                                  double z, const std::string& mat, const Vector3d& color,
                                  double tex_scale) {
  JANUS_CHECK(pts.size() >= 3);
  if (PolygonArea(pts) < 0) std::reverse(pts.begin(), pts.end());
  SceneObject& o = Add(type, cls, Shape::kPolygon, mat, color, tex_scale);
  const Vector2d origin = pts.front();
  o.world_from_object = Placement(Vector3d(origin.x(), origin.y(), z), 0);
  for (const auto& p : pts) o.polygon.push_back(p - origin);
  o.size = Vector3d::Zero();
  return o;
}

void PartBuilder::RouteStrip(const std::string& type, int cls, double a, double b, double u0,
                             double u1, double z, const std::string& mat, const Vector3d& color,
                             double tex_scale, double max_piece) {
  for (const auto& [pa, pb] : route_.Pieces(a, b, max_piece, max_piece)) {
    const bool straight = route_.IsStraight(pa, pb);
    const int n = straight ? 1 : std::max(1, static_cast<int>(std::ceil(pb - pa)));
    std::vector<Vector2d> right, left;
    for (int i = 0; i <= n; ++i) {
      const double s = pa + (pb - pa) * i / n;
      right.push_back(route_.Offset(s, u0));
      left.push_back(route_.Offset(s, u1));
    }
    std::vector<Vector2d> pts = right;
    pts.insert(pts.end(), left.rbegin(), left.rend());
    SceneObject& o = Polygon(type, cls, pts, z, mat, color, tex_scale);
    o.params["strip"] = 1;
  }
}

void PartBuilder::RouteRect(const std::string& type, int cls, double a, double b, double u0,
                            double u1, double z, const std::string& mat, const Vector3d& color,
                            double tex_scale) {
  Polygon(type, cls,
          {route_.Offset(a, u0), route_.Offset(b, u0), route_.Offset(b, u1), route_.Offset(a, u1)},
          z, mat, color, tex_scale);
}

void PartBuilder::RouteBoxes(const std::string& type, int cls, double a, double b, double u0,
                             double u1, double h, const std::string& mat, const Vector3d& color) {
  for (const auto& [pa, pb] : route_.Pieces(a, b, 12, 1.5)) {
    const Vector2d p0 = route_.Offset(pa, 0.5 * (u0 + u1));
    const Vector2d p1 = route_.Offset(pb, 0.5 * (u0 + u1));
    const Vector2d d = p1 - p0;
    Box(type, cls, 0.5 * (p0 + p1), 0, std::atan2(d.y(), d.x()),
        Vector3d(d.norm() + 0.02, u1 - u0, h), mat, color, 1.0);
  }
}

std::string PartBuilder::NextGroup(const std::string& kind) {
  const int n = ++ctx_.group_counts[kind];
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s_%04d", kind.c_str(), n);
  return buf;
}

void PartBuilder::MarkMovable(SceneObject& o, const std::string& group, bool present, int part) {
  o.movable = true;
  o.group = group;
  o.params["default_present"] = present;
  o.params["part_of"] = part;
}

Vector3d Jitter(Rng& rng, const Vector3d& c, double amount) {
  Vector3d out;
  for (int i = 0; i < 3; ++i)
    out[i] = std::clamp(c[i] * (1 + rng.Uniform(-amount, amount)), 0.0, 1.0);
  return out;
}

double PolygonArea(const std::vector<Vector2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Vector2d& u = p[i];
    const Vector2d& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}

}  // namespace janus::sim::worldgen

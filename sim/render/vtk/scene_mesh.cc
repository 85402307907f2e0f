#include "sim/render/vtk/scene_mesh.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "core/error.h"
#include "core/rng.h"

namespace janus::sim {
namespace {

double Param(const SceneObject& o, const std::string& key, double def) {
  auto it = o.params.find(key);
  return it == o.params.end() ? def : it->second;
}

struct Emitter {
  const SceneObject& object;
  const Eigen::Matrix3d rotation;
  const Eigen::Vector3d translation;
  const Eigen::Vector3d albedo;
  const double inv_scale;
  const double u0, v0;  // UV offset from the texture seed.
  TriangleMesh* mesh;

  Emitter(const SceneObject& o, const Eigen::Vector3d& color, TriangleMesh* m)
      : object(o),
        rotation(o.world_from_object.rotation.toRotationMatrix()),
        translation(o.world_from_object.translation),
        albedo(color),
        inv_scale(1.0 / std::max(1e-3, o.texture_scale_m)),
        u0(static_cast<double>(o.texture_seed & 0xffff) / 65536.0),
        v0(static_cast<double>((o.texture_seed >> 16) & 0xffff) / 65536.0),
        mesh(m) {}

  // Adds a vertex given in the object frame; uv in metres (scaled here).
  int Vertex(const Eigen::Vector3d& p_obj, const Eigen::Vector3d& n_obj, double u_m, double v_m) {
    const Eigen::Vector3d p = rotation * p_obj + translation;
    const Eigen::Vector3d n = (rotation * n_obj).normalized();
    const int index = mesh->num_vertices();
    for (int i = 0; i < 3; ++i) mesh->points.push_back(static_cast<float>(p[i]));
    for (int i = 0; i < 3; ++i) mesh->normals.push_back(static_cast<float>(n[i]));
    mesh->tcoords.push_back(static_cast<float>(u_m * inv_scale + u0));
    mesh->tcoords.push_back(static_cast<float>(v_m * inv_scale + v0));
    for (int i = 0; i < 3; ++i) {
      const double c = std::pow(std::clamp(albedo[i], 0.0, 1.0), 1.0 / 2.2);
      mesh->albedo.push_back(static_cast<unsigned char>(std::lround(c * 255.0)));
    }
    JANUS_CHECK_MSG(object.class_id >= 0 && object.class_id <= 254,
                    "class id " << object.class_id << " of instance " << object.instance_id << " outside 0..254");
    mesh->labels.push_back(static_cast<unsigned char>(object.class_id));
    mesh->labels.push_back(0);
    mesh->labels.push_back(0);
    return index;
  }
  void Triangle(int a, int b, int c) {
    mesh->triangles.push_back(a);
    mesh->triangles.push_back(b);
    mesh->triangles.push_back(c);
  }
  void Quad(int a, int b, int c, int d) {
    Triangle(a, b, c);
    Triangle(a, c, d);
  }
};

// True when the object's z axis is (nearly) vertical and its base sits on the ground
// (z <= 0.2 m): its bottom face is never visible.
bool RestsOnGround(const Emitter& e, double base_z) {
  const Eigen::Vector3d z = e.rotation.col(2);
  return z.z() > 0.999 && (e.rotation * Eigen::Vector3d(0, 0, base_z) + e.translation).z() <= 0.2;
}

void EmitBox(Emitter& e, const Eigen::Vector3d& size) {
  const Eigen::Vector3d h = 0.5 * size;
  const bool grounded = RestsOnGround(e, -h.z());
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      if (axis == 2 && sign < 0 && grounded) continue;
      // Tangent axes: horizontal first, vertical (z) second for side faces.
      const int ta = axis == 0 ? 1 : 0;
      const int tb = axis == 2 ? 1 : 2;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      Eigen::Vector3d ua = Eigen::Vector3d::Zero(), ub = Eigen::Vector3d::Zero();
      ua[ta] = 1;
      ub[tb] = 1;
      // Counter-clockwise seen from outside: (ua x ub) . n > 0.
      if (ua.cross(ub).dot(n) < 0) ua = -ua;
      int idx[4];
      const double sa[4] = {-1, 1, 1, -1}, sb[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p = n.cwiseProduct(h) + sa[k] * h[ta] * ua + sb[k] * h[tb] * ub;
        const double u = ua.dot(p), v = axis == 2 ? p[1] : p[2];
        idx[k] = e.Vertex(p, n, u, v);
      }
      e.Quad(idx[0], idx[1], idx[2], idx[3]);
    }
  }
}

void EmitCylinderOrCone(Emitter& e, const Eigen::Vector3d& size, int segments, bool cone) {
  const double r = size.x(), height = size.z();
  const double circumference = 2 * M_PI * r;
  const double slope = cone ? r / std::max(1e-9, height) : 0.0;
  std::vector<int> bottom_ring, top_ring;
  for (int i = 0; i <= segments; ++i) {
    const double a = 2 * M_PI * i / segments;
    const double c = std::cos(a), s = std::sin(a);
    const Eigen::Vector3d n = Eigen::Vector3d(c, s, slope).normalized();
    const double u = circumference * i / segments;
    bottom_ring.push_back(e.Vertex({r * c, r * s, 0}, n, u, 0));
    top_ring.push_back(cone ? e.Vertex({0, 0, height}, n, u, height)
                            : e.Vertex({r * c, r * s, height}, n, u, height));
  }
  for (int i = 0; i < segments; ++i) {
    if (cone) {
      e.Triangle(bottom_ring[i], bottom_ring[i + 1], top_ring[i]);
    } else {
      e.Quad(bottom_ring[i], bottom_ring[i + 1], top_ring[i + 1], top_ring[i]);
    }
  }
  // Caps: top (cylinders) and bottom (unless on the ground).
  const bool grounded = RestsOnGround(e, 0.0);
  for (int cap = grounded ? 1 : 0; cap < (cone ? 1 : 2); ++cap) {
    const double z = cap == 0 ? 0.0 : height;
    const Eigen::Vector3d n(0, 0, cap == 0 ? -1 : 1);
    const int centre = e.Vertex({0, 0, z}, n, 0, 0);
    std::vector<int> ring;
    for (int i = 0; i < segments; ++i) {
      const double a = 2 * M_PI * i / segments;
      ring.push_back(e.Vertex({r * std::cos(a), r * std::sin(a), z}, n, r * std::cos(a), r * std::sin(a)));
    }
    for (int i = 0; i < segments; ++i) {
      const int a = ring[i], b = ring[(i + 1) % segments];
      if (cap == 0) e.Triangle(centre, b, a); else e.Triangle(centre, a, b);
    }
  }
}

void EmitEllipsoid(Emitter& e, const Eigen::Vector3d& semi, int segments) {
  const int rings = std::max(3, segments / 2);
  const double circumference = 2 * M_PI * std::max(semi.x(), semi.y());
  std::vector<std::vector<int>> grid(rings + 1);
  for (int j = 0; j <= rings; ++j) {
    const double phi = M_PI * j / rings - M_PI / 2;  // -90..90 degrees latitude.
    for (int i = 0; i <= segments; ++i) {
      const double th = 2 * M_PI * i / segments;
      const Eigen::Vector3d unit(std::cos(phi) * std::cos(th), std::cos(phi) * std::sin(th), std::sin(phi));
      const Eigen::Vector3d p = unit.cwiseProduct(semi);
      const Eigen::Vector3d n = Eigen::Vector3d(unit.x() / semi.x(), unit.y() / semi.y(), unit.z() / semi.z());
      grid[j].push_back(e.Vertex(p, n, circumference * i / segments, semi.z() * (phi + M_PI / 2)));
    }
  }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i)
      e.Quad(grid[j][i], grid[j][i + 1], grid[j + 1][i + 1], grid[j + 1][i]);
}

void EmitPolygon(Emitter& e, const std::vector<Eigen::Vector2d>& polygon, bool strip) {
  if (polygon.size() < 3) return;
  std::vector<int> idx;
  for (const auto& q : polygon) {
    // UVs in world x, y so that adjacent polygons continue their texture.
    const Eigen::Vector3d w = e.rotation * Eigen::Vector3d(q.x(), q.y(), 0) + e.translation;
    idx.push_back(e.Vertex({q.x(), q.y(), 0}, {0, 0, 1}, w.x(), w.y()));
  }
  const int n = static_cast<int>(polygon.size());
  if (strip && n % 2 == 0 && n >= 4) {
    // Vertex i and 2m-1-i form a cross-section: quads (i, i+1, 2m-2-i, 2m-1-i).
    for (int i = 0; i + 1 < n / 2; ++i) e.Quad(idx[i], idx[i + 1], idx[n - 2 - i], idx[n - 1 - i]);
    return;
  }
  const std::vector<int> tris = TriangulatePolygon(polygon);
  for (size_t t = 0; t + 2 < tris.size(); t += 3) e.Triangle(idx[tris[t]], idx[tris[t + 1]], idx[tris[t + 2]]);
}

// Window panes on the four side faces of a box building, 5 cm proud of the facade
// (sim/world.h: the street facade is +y; window_cols on the +-y faces, window_cols_side
// on the +-x faces; a shop_front building has a glass band on the ground floor of +y).
void EmitWindows(const SceneObject& o, double lit_fraction, const Eigen::Vector3d& glass,
                 const Eigen::Vector3d& lit_color, TriangleMesh* dark, TriangleMesh* lit) {
  const int rows = static_cast<int>(Param(o, "window_rows", 0));
  const int cols = static_cast<int>(Param(o, "window_cols", 0));
  const int cols_side = static_cast<int>(Param(o, "window_cols_side", 0));
  if (rows <= 0 || o.shape != Shape::kBox) return;
  const double wfrac = std::clamp(Param(o, "window_width_frac", 0.5), 0.05, 0.95);
  const double hfrac = std::clamp(Param(o, "window_height_frac", 0.55), 0.05, 0.95);
  const bool shop = Param(o, "shop_front", 0) > 0;
  SceneObject pane = o;
  pane.material = "glass";
  pane.texture_scale_m = 1.0;
  Emitter ed(pane, glass, dark), el(pane, lit_color, lit);
  Rng rng(DeriveSeed(o.texture_seed, "windows"));
  const Eigen::Vector3d h = 0.5 * o.size;
  for (int face = 0; face < 4; ++face) {
    const int axis = face < 2 ? 1 : 0;  // Faces 0, 1: +-y (street, back); 2, 3: +-x.
    const double sign = face % 2 == 0 ? 1.0 : -1.0;
    const int ncols = axis == 1 ? cols : cols_side;
    if (ncols <= 0 || face == 1) continue;  // Face 1 (-y) backs onto the lot: never seen.
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[axis] = sign;
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    t[1 - axis] = 1;
    const double width = 2 * h[1 - axis], height = o.size.z();
    const double cw = width / ncols, ch = height / rows;
    const double ww = wfrac * cw, wh = hfrac * ch;
    auto pane_quad = [&](Emitter& e, const Eigen::Vector3d& centre, double pw, double ph) {
      int idx[4];
      const double su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p = centre + t * (0.5 * pw * su[k]) + Eigen::Vector3d(0, 0, 0.5 * ph * sv[k]);
        idx[k] = e.Vertex(p, n, 0.5 + 0.5 * su[k], 0.5 + 0.5 * sv[k]);
      }
      if (t.cross(Eigen::Vector3d::UnitZ()).dot(n) > 0) e.Quad(idx[0], idx[1], idx[2], idx[3]);
      else e.Quad(idx[0], idx[3], idx[2], idx[1]);
    };
    const Eigen::Vector3d out = n.cwiseProduct(h) + 0.05 * n;
    for (int r = 0; r < rows; ++r) {
      const double z = -h.z() + (r + 0.55) * ch;
      if (shop && face == 0 && r == 0) {
        Emitter& e = rng.Uniform() < lit_fraction ? el : ed;
        pane_quad(e, out + Eigen::Vector3d(0, 0, -h.z() + 0.45 * ch), 0.9 * width, 0.65 * ch);
        continue;
      }
      for (int c = 0; c < ncols; ++c) {
        Emitter& e = rng.Uniform() < lit_fraction ? el : ed;
        pane_quad(e, out + t * (-0.5 * width + (c + 0.5) * cw) + Eigen::Vector3d(0, 0, z), ww, wh);
      }
    }
  }
}

void AppendMesh(const TriangleMesh& src, TriangleMesh* dst) {
  const int base = dst->num_vertices();
  dst->points.insert(dst->points.end(), src.points.begin(), src.points.end());
  dst->normals.insert(dst->normals.end(), src.normals.begin(), src.normals.end());
  dst->tcoords.insert(dst->tcoords.end(), src.tcoords.begin(), src.tcoords.end());
  dst->albedo.insert(dst->albedo.end(), src.albedo.begin(), src.albedo.end());
  dst->labels.insert(dst->labels.end(), src.labels.begin(), src.labels.end());
  for (int i : src.triangles) dst->triangles.push_back(base + i);
}

// Snow on upward-facing vertices, darkening by rain (display-space colours).
void Weather(const Appearance& a, double snow_cover, TriangleMesh* m) {
  const double wet = 1.0 - 0.35 * a.wetness;
  const double snow_rgb[3] = {255, 255, 255};
  for (int v = 0; v < m->num_vertices(); ++v) {
    const double nz = m->normals[3 * v + 2];
    const double s = nz > 0.55 ? a.snow_cover * snow_cover * std::min(1.0, (nz - 0.55) / 0.3) : 0.0;
    for (int i = 0; i < 3; ++i) {
      const double c = m->albedo[3 * v + i] * wet;
      m->albedo[3 * v + i] = static_cast<unsigned char>(std::lround(std::clamp(c + (snow_rgb[i] - c) * s, 0.0, 255.0)));
    }
  }
}

}  // namespace

std::vector<int> TriangulatePolygon(const std::vector<Eigen::Vector2d>& poly) {
  const int n = static_cast<int>(poly.size());
  std::vector<int> out;
  if (n < 3) return out;
  auto cross = [&](int a, int b, int c) {
    const Eigen::Vector2d u = poly[b] - poly[a], v = poly[c] - poly[a];
    return u.x() * v.y() - u.y() * v.x();
  };
  // Orientation: make the working order counter-clockwise.
  double area = 0;
  for (int i = 0; i < n; ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % n];
    area += p.x() * q.y() - q.x() * p.y();
  }
  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = area >= 0 ? i : n - 1 - i;
  // Convex: a fan.
  bool convex = true;
  for (int i = 0; i < n && convex; ++i) convex = cross(idx[i], idx[(i + 1) % n], idx[(i + 2) % n]) >= -1e-12;
  if (convex) {
    for (int i = 1; i + 1 < n; ++i) out.insert(out.end(), {idx[0], idx[i], idx[i + 1]});
    return out;
  }
  auto inside = [&](int p, int a, int b, int c) {
    return cross(a, b, p) > 0 && cross(b, c, p) > 0 && cross(c, a, p) > 0;
  };
  std::vector<int> prev(n), next(n);
  for (int i = 0; i < n; ++i) {
    prev[i] = (i + n - 1) % n;
    next[i] = (i + 1) % n;
  }
  int remaining = n, i = 0, since_clip = 0;
  while (remaining > 3) {
    const int a = idx[prev[i]], b = idx[i], c = idx[next[i]];
    bool ear = cross(a, b, c) > 0;
    if (ear) {
      for (int j = next[next[i]]; j != prev[i] && ear; j = next[j]) {
        const int p = idx[j];
        if (p == a || p == c) continue;
        if (cross(idx[prev[j]], p, idx[next[j]]) <= 0 && inside(p, a, b, c)) ear = false;
      }
    }
    if (ear || since_clip > remaining) {  // No ear in a whole pass: clip anyway.
      out.insert(out.end(), {a, b, c});
      next[prev[i]] = next[i];
      prev[next[i]] = prev[i];
      --remaining;
      since_clip = 0;
      i = next[i];
    } else {
      ++since_clip;
      i = next[i];
    }
  }
  out.insert(out.end(), {idx[prev[i]], idx[i], idx[next[i]]});
  return out;
}

void AppendObject(const SceneObject& object, const Eigen::Vector3d& albedo, int max_segments,
                  TriangleMesh* mesh) {
  Emitter e(object, albedo, mesh);
  const double r = std::max(object.size.x(), object.size.y());
  const int segments = std::min(max_segments, r < 0.4 ? 6 : (r < 0.8 ? 8 : max_segments));
  switch (object.shape) {
    case Shape::kBox: EmitBox(e, object.size); break;
    case Shape::kCylinder: EmitCylinderOrCone(e, object.size, segments, false); break;
    case Shape::kCone: EmitCylinderOrCone(e, object.size, segments, true); break;
    case Shape::kEllipsoid: EmitEllipsoid(e, object.size, segments); break;
    case Shape::kPolygon: EmitPolygon(e, object.polygon, Param(object, "strip", 0) > 0); break;
  }
}

SceneMeshes BuildSceneMeshes(const Scene& scene, const Appearance& a, const GroupPresence& present,
                             const RenderOptions& options) {
  options.Check();
  // (material bucket, emissive, detail, tile x, tile y) -> mesh.
  std::map<std::tuple<std::string, bool, bool, long, long>, TriangleMesh> batches;
  std::set<int> classes;
  auto tile_of = [&](const TriangleMesh& m) {
    double x = 0, y = 0;
    for (int v = 0; v < m.num_vertices(); ++v) {
      x += m.points[3 * v];
      y += m.points[3 * v + 1];
    }
    const double k = 1.0 / std::max(1, m.num_vertices());
    return std::make_pair(static_cast<long>(std::floor(x * k / options.tile_size_m)),
                          static_cast<long>(std::floor(y * k / options.tile_size_m)));
  };
  auto add = [&](const std::string& material, bool emissive, bool detail, const TriangleMesh& m) {
    if (m.triangles.empty()) return;
    const auto [tx, ty] = tile_of(m);
    AppendMesh(m, &batches[{material, emissive, detail, tx, ty}]);
  };
  const Eigen::Vector3d lit_warm(1.0, 0.82, 0.5);
  for (const SceneObject& o : scene.objects) {
    if (o.movable && present && !present->count(o.group)) continue;
    const bool foliage = o.material == "foliage";
    const bool seasonal = Param(o, "deciduous", 0) > 0 || Param(o, "season_dependent", 0) > 0;
    const bool deciduous = Param(o, "deciduous", 0) > 0;
    const int thing = static_cast<int>(Param(o, "part_of", o.instance_id));
    Eigen::Vector3d color = o.color;
    if (foliage && seasonal) {
      // Bare trees: a seeded share of deciduous trees loses every leaf.
      Rng tree(DeriveSeed(scene.seed, "bare/" + std::to_string(thing)));
      if (deciduous && (a.foliage_density < 0.05 || tree.Uniform() < a.bare_trees)) continue;
      // The season's leaf colour, keeping the object's relative brightness.
      const double rel = std::clamp(o.color.norm() / Eigen::Vector3d(0.2, 0.42, 0.12).norm(), 0.6, 1.5);
      color = (a.foliage_rgb() * rel).cwiseMin(1.0);
    }
    if (o.material == "grass") {
      const double rel = std::clamp(o.color.norm() / Eigen::Vector3d(0.25, 0.45, 0.15).norm(), 0.6, 1.5);
      color = (a.grass_rgb() * rel).cwiseMin(1.0);
    }
    const bool is_building = o.type == "building";
    const bool emissive = !is_building && Param(o, "emissive_night", 0) > 0;
    double glow = 0;
    if (emissive) {
      glow = a.night * (o.type == "lamp_head" ? a.street_lamps : 1.0);
      color = color + (Eigen::Vector3d(1.0, 0.92, 0.75) - color) * (o.type == "lamp_head" ? glow : 0.0);
    }
    TriangleMesh m;
    AppendObject(o, color, options.segments, &m);
    if (foliage && deciduous && a.foliage_density < 1.0) {
      // Sparse foliage: drop a seeded share of the canopy's facets.
      Rng rng(DeriveSeed(o.texture_seed, "foliage"));
      std::vector<int> kept;
      for (size_t t = 0; t < m.triangles.size(); t += 3)
        if (!rng.Bernoulli(0.75 * (1.0 - a.foliage_density)))
          kept.insert(kept.end(), m.triangles.begin() + t, m.triangles.begin() + t + 3);
      m.triangles = std::move(kept);
    }
    if (!emissive && o.material != "glass") {
      const double cover = o.type == "road" ? 0.8 : (foliage ? 0.6 : 1.0);
      Weather(a, cover, &m);
    }
    const bool small = o.shape == Shape::kPolygon ? false : o.size.maxCoeff() * (o.shape == Shape::kBox ? 1.0 : 2.0) < 1.0;
    add(o.material.empty() ? "default" : o.material, emissive && glow > 0, small, m);
    if (!m.triangles.empty()) classes.insert(o.class_id);
    if (is_building) {
      const Eigen::Vector3d glass(Param(o, "window_color_r", 0.32), Param(o, "window_color_g", 0.38),
                                  Param(o, "window_color_b", 0.45));
      const bool can_light = Param(o, "emissive_night", 0) > 0 && a.night > 0;
      const Eigen::Vector3d lit_color = glass + (lit_warm - glass) * a.night;
      TriangleMesh dark, lit;
      EmitWindows(o, can_light ? a.lit_windows_fraction : 0.0, glass, lit_color, &dark, &lit);
      add("glass", false, true, dark);
      add("glass", true, true, lit);
    }
  }
  SceneMeshes out;
  for (auto& [key, mesh] : batches) {
    MeshBatch b;
    b.material = std::get<0>(key);
    b.emissive = std::get<1>(key);
    b.detail = std::get<2>(key);
    b.tile_x = std::get<3>(key);
    b.tile_y = std::get<4>(key);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const Eigen::Vector3d p(mesh.points[3 * v], mesh.points[3 * v + 1], mesh.points[3 * v + 2]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    b.centre = 0.5 * (lo + hi);
    b.radius = 0.5 * (hi - lo).norm();
    out.num_triangles += mesh.num_triangles();
    b.mesh = std::move(mesh);
    out.batches.push_back(std::move(b));
  }
  out.class_ids.assign(classes.begin(), classes.end());
  return out;
}

}  // namespace janus::sim

// Buildings of the procedural world (sim/world_buildings.h).
#include "sim/world_buildings.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/dataset.h"
#include "sim/world_furniture.h"
#include "sim/world_vegetation.h"

namespace janus::sim::worldgen {

using Eigen::Vector2d;
using Eigen::Vector3d;

BuildingsBuilder::BuildingsBuilder(WorldContext& ctx) : PartBuilder(ctx) {
  Rng phase_rng(DeriveSeed(o_.seed, "neighbourhoods"));
  urban_phase_[0] = phase_rng.Uniform(0, 2 * kPi);
  urban_phase_[1] = phase_rng.Uniform(0, 2 * kPi);
}

double BuildingsBuilder::Urbanity(double s) const {
  const double L = o_.density.neighbourhood_scale_m;
  if (L <= 0) return 0.5;
  const double v = 0.65 * std::sin(2 * kPi * s / L + urban_phase_[0]) +
                   0.35 * std::sin(2 * kPi * s / (0.4 * L) + urban_phase_[1]);
  return std::clamp(0.5 + 0.5 * v, 0.0, 1.0);
}

bool BuildingsBuilder::Building(const Vector2d& front_mid, const Vector2d& out, double width,
                                double depth, double height, double setback, bool backdrop) {
  const double yaw = std::atan2(out.x(), -out.y());  // local +y = -out (toward the street)
  Vector2d c;
  bool placed = false;
  for (int attempt = 0; attempt < 4 && !placed; ++attempt) {
    if (attempt > 0) {
      width *= 0.8;
      depth *= 0.75;
    }
    if (width < 4 || depth < 5) break;
    c = front_mid + out * (setback + depth / 2);
    Footprint fp{c, Vector2d(width / 2, depth / 2), yaw};
    if (space_.FootprintFree(fp, -0.05)) {
      space_.AddFootprint(fp);
      placed = true;
    }
  }
  if (!placed) return false;
  // Material and colour.
  std::string mat;
  Vector3d color;
  const double spread = o_.density.facade_colour_spread;
  const double u = rng_.Uniform();
  if (height > 18 ? u < 0.45 : u < 0.08) {
    mat = "glass";
    color = Jitter(rng_, rng_.Bernoulli(0.5) ? Rgb(0.35, 0.45, 0.5) : Rgb(0.25, 0.3, 0.35), 0.15 * spread);
  } else if (u < (height > 18 ? 0.75 : 0.4)) {
    mat = "concrete";
    color = Jitter(rng_, Rgb(0.6, 0.6, 0.58), 0.2 * spread);
  } else if (u < (height > 18 ? 0.85 : 0.72)) {
    mat = "brick";
    static const Vector3d kBrick[] = {Rgb(0.55, 0.25, 0.18), Rgb(0.45, 0.2, 0.15),
                                      Rgb(0.62, 0.42, 0.3), Rgb(0.35, 0.18, 0.14)};
    color = Jitter(rng_, kBrick[rng_.UniformInt(0, 3)], 0.1 * spread);
  } else {
    mat = "plaster";
    static const Vector3d kPlaster[] = {Rgb(0.9, 0.86, 0.75),  Rgb(0.85, 0.78, 0.62),
                                        Rgb(0.78, 0.82, 0.85), Rgb(0.92, 0.9, 0.88),
                                        Rgb(0.8, 0.65, 0.55),  Rgb(0.7, 0.78, 0.65)};
    color = Jitter(rng_, kPlaster[rng_.UniformInt(0, 5)], 0.06 * spread);
  }
  SceneObject& b = Box("building", kBuilding, c, 0, yaw, Vector3d(width, depth, height), mat, color,
                       mat == "brick" ? 1.0 : 2.0);
  const int part = b.instance_id;
  const double floor_h = mat == "glass" ? rng_.Uniform(3.4, 4.0) : rng_.Uniform(2.9, 3.5);
  const int floors = std::max(1, static_cast<int>(std::round(height / floor_h)));
  const double cell_w = mat == "glass" ? rng_.Uniform(1.5, 2.2) : rng_.Uniform(2.4, 3.6);
  b.params["part_of"] = part;
  b.params["floors"] = floors;
  b.params["floor_height_m"] = height / floors;
  b.params["window_rows"] = floors;
  b.params["window_cols"] = std::max(1, static_cast<int>(std::round(width / cell_w)));
  b.params["window_cols_side"] = std::max(1, static_cast<int>(std::round(depth / cell_w)));
  b.params["window_width_frac"] =
      mat == "glass" ? rng_.Uniform(0.8, 0.95) : rng_.Uniform(0.35, 0.6);
  b.params["window_height_frac"] =
      mat == "glass" ? rng_.Uniform(0.75, 0.9) : rng_.Uniform(0.4, 0.62);
  const bool b_shop = rng_.Bernoulli(0.35);
  b.params["shop_front"] = !backdrop && floors >= 2 && b_shop;
  b.params["emissive_night"] = 1;
  const Vector3d wc = Jitter(rng_, Rgb(0.15, 0.18, 0.22), 0.3);
  b.params["window_color_r"] = wc.x();
  b.params["window_color_g"] = wc.y();
  b.params["window_color_b"] = wc.z();
  if (backdrop) b.params["backdrop"] = 1;
  // Gabled roof on low brick / plaster houses; rooftop boxes on tall flat ones.
  if ((mat == "brick" || mat == "plaster") && height < 14 && rng_.Bernoulli(roof_probability_)) {
    const double a = depth / std::sqrt(2.0);
    SceneObject& roof = Add(
        "roof", kBuilding, Shape::kBox, "roof_tiles",
        Jitter(rng_, rng_.Bernoulli(0.6) ? Rgb(0.45, 0.2, 0.15) : Rgb(0.25, 0.25, 0.28), 0.1), 1.0);
    roof.world_from_object.rotation = Eigen::Quaterniond(
        Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) * Eigen::AngleAxisd(kPi / 4, Vector3d::UnitX()));
    roof.world_from_object.translation = Vector3d(c.x(), c.y(), height);
    roof.size = Vector3d(width + 0.3, a, a);
    roof.params["part_of"] = part;
  } else if (height > 10 && rng_.Bernoulli(0.5)) {
    const Vector3d rs(rng_.Uniform(2, 5), rng_.Uniform(2, 4), rng_.Uniform(1.5, 3));
    const Vector2d rc = c + Dir(yaw) * rng_.Uniform(-0.25, 0.25) * width +
                        LeftOf(yaw) * rng_.Uniform(-0.2, 0.2) * depth;
    SceneObject& box = Box("rooftop", kBuilding, rc, height, yaw, rs, "concrete",
                           Jitter(rng_, Rgb(0.5, 0.5, 0.5), 0.1));
    box.params["part_of"] = part;
  }
  // Relief on street-front facades: balconies on residential blocks, an awning over a
  // shop front.
  const bool shop = !backdrop && floors >= 2 && b_shop;
  const Vector2d fwd = Dir(yaw), toward = LeftOf(yaw);  // local x, local +y (street side)
  const Vector2d facade = c + toward * (depth / 2);
  if (!backdrop && mat != "glass" && floors >= 3 && rng_.Bernoulli(0.35)) {
    const int cols = std::max(1, static_cast<int>(std::round(width / cell_w)));
    const Vector3d bc = Jitter(rng_, color * 0.85, 0.05);
    const int step = rng_.UniformInt(1, 2);
    for (int col = step > 1 ? 1 : 0; col < cols; col += step) {
      const double x = -width / 2 + (col + 0.5) * width / cols;
      for (int f = 1; f < floors; ++f) {
        const Vector2d bp = facade + fwd * x + toward * 0.5;
        SceneObject& bal = Box("balcony", kBuilding, bp, f * (height / floors), yaw,
                               Vector3d(std::min(cell_w * 0.8, 2.4), 1.0, 1.0), mat, bc, 1.0);
        bal.params["part_of"] = part;
      }
    }
  }
  if (shop) {
    static const Vector3d kAwning[] = {Rgb(0.6, 0.1, 0.1), Rgb(0.1, 0.35, 0.2), Rgb(0.15, 0.2, 0.5),
                                       Rgb(0.8, 0.6, 0.15)};
    const Vector2d ap = facade + toward * 0.6;
    SceneObject& aw =
        Add("awning", kBuilding, Shape::kBox, "cloth", kAwning[rng_.UniformInt(0, 3)], 1.0);
    aw.world_from_object.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()) *
                                                       Eigen::AngleAxisd(-0.3, Vector3d::UnitX()));
    aw.world_from_object.translation = Vector3d(ap.x(), ap.y(), 2.9);
    aw.size = Vector3d(width * rng_.Uniform(0.5, 0.85), 1.3, 0.06);
    aw.params["part_of"] = part;
  }
  if (!backdrop) sign_sites_.push_back({facade, yaw, width, part});
  return true;
}

namespace {

// A saturated colour of hue h in [0, 1) (HSV with saturation s and value v).
Vector3d HueColour(double h, double s, double v) {
  const double k[3] = {5, 3, 1};
  Vector3d c;
  for (int i = 0; i < 3; ++i) {
    const double x = std::fmod(k[i] + 6 * h, 6.0);
    c[i] = v - v * s * std::clamp(std::min(x, 4 - x), 0.0, 1.0);
  }
  return c;
}

}  // namespace

void BuildingsBuilder::BuildShopSigns() {
  const double p = o_.density.shop_sign_probability;
  if (p <= 0) return;  // No draws at all: worlds without signs are as they always were.
  Rng rng(DeriveSeed(o_.seed, "shop_signs"));
  for (const SignSite& site : sign_sites_) {
    if (!rng.Bernoulli(p)) continue;
    const Vector2d fwd = Dir(site.yaw), toward = LeftOf(site.yaw);
    const double w = std::min(10.0, site.width * rng.Uniform(0.4, 0.8));
    const double h = rng.Uniform(0.6, 1.0);
    const double base = rng.Uniform(3.2, 3.6);  // Above the awnings (2.9 m).
    const double x = rng.Uniform(-0.5, 0.5) * (site.width - w);
    const double hue = rng.Uniform();
    const Vector2d band_c = site.facade + fwd * x + toward * 0.08;
    SceneObject& band = Box("shop_sign", kBuilding, band_c, base, site.yaw, Vector3d(w, 0.12, h), "paint",
                            HueColour(hue, rng.Uniform(0.6, 1.0), rng.Uniform(0.55, 0.95)));
    band.params["part_of"] = site.part;
    band.params["emissive_night"] = 1;  // Lit at night, as shop signs are.
    // A block of another hue on it, somewhere along the band.
    const double lw = w * rng.Uniform(0.25, 0.45);
    const double lx = x + rng.Uniform(-0.5, 0.5) * (w - lw);
    const Vector2d logo_c = site.facade + fwd * lx + toward * 0.17;
    SceneObject& logo = Box("shop_sign", kBuilding, logo_c, base + 0.1 * h, site.yaw,
                            Vector3d(lw, 0.06, 0.8 * h), "paint",
                            HueColour(std::fmod(hue + rng.Uniform(0.25, 0.75), 1.0), rng.Uniform(0.5, 1.0),
                                      rng.Uniform(0.6, 1.0)));
    logo.params["part_of"] = site.part;
    logo.params["emissive_night"] = 1;
  }
}

void BuildingsBuilder::BuildLotsAlong(const StreetLine& line, VegetationBuilder& vegetation,
                                      StreetFurnitureBuilder& furniture) {
  const DensityOptions& d = o_.density;
  double l = line.l0;
  while (l < line.l1 - d.min_building_width_m) {
    const double urban = Urbanity(line.route_s(l));
    const bool build = rng_.Bernoulli(std::pow(d.building_frontage, 1.5 - urban));
    const double w =
        build ? rng_.Uniform(d.min_building_width_m, d.max_building_width_m) : rng_.Uniform(4, 14);
    double skip = 0;
    if (l + w > line.l1) break;
    if (Intersects(l, l + w, line.blocked, &skip)) {
      l = skip;
      continue;
    }
    Vector2d p, t, out;
    line.at(l + w / 2, &p, &t, &out);
    if (build) {
      const double setback = rng_.Bernoulli(0.1 + 0.75 * urban)
                                 ? 0.0
                                 : rng_.Uniform(1.5, std::max(1.5, d.max_setback_m));
      const double depth = rng_.Uniform(8, 18);
      const double height =
          d.min_building_height_m + (d.max_building_height_m - d.min_building_height_m) *
                                        std::pow(rng_.Uniform(), 2.6 - 2.0 * urban);
      roof_probability_ = 0.9 - 0.8 * urban;
      if (w > 12 && rng_.Bernoulli(0.3)) {
        // A main block and a lower wing set further back: an L-shaped frontage.
        const double main_w = w * rng_.Uniform(0.55, 0.72), wing_w = w - main_w;
        const double dir = rng_.Bernoulli(0.5) ? 1 : -1;  // wing after or before the block
        Vector2d pm, tm, om, pw, tw, ow;
        line.at(l + (dir > 0 ? main_w / 2 : wing_w + main_w / 2), &pm, &tm, &om);
        line.at(l + (dir > 0 ? main_w + wing_w / 2 : wing_w / 2), &pw, &tw, &ow);
        Building(pm, om, main_w - 0.05, depth, height, setback, false);
        Building(pw, ow, wing_w - 0.05, depth * rng_.Uniform(0.5, 0.8),
                 std::max(d.min_building_height_m, height * rng_.Uniform(0.35, 0.7)),
                 setback + rng_.Uniform(2, 5), false);
      } else {
        Building(p, out, w - 0.05, depth, height, setback, false);
      }
      if (setback > 1.0) FrontYard(line, l, w, setback, vegetation, furniture);
      if (rng_.Bernoulli(d.backdrop_buildings)) {
        const double d2 = rng_.Uniform(10, 22);
        const double h2 = std::max(height + rng_.Uniform(2, 12), rng_.Uniform(12, 35));
        Building(p, out, w * rng_.Uniform(0.8, 1.3), d2,
                 std::min(h2, d.max_building_height_m * 1.6), setback + depth + rng_.Uniform(2, 8),
                 true);
      }
    } else {
      // A gap: a yard with a tree or two behind a fence or hedge.
      FrontYard(line, l, w, 6.0, vegetation, furniture);
      const int trees = rng_.UniformInt(1, 2);
      for (int k = 0; k < trees; ++k) {
        Vector2d tp, tt, to;
        line.at(l + w * (k + 1) / (trees + 1), &tp, &tt, &to);
        const Vector2d pos = tp + to * rng_.Uniform(3, 9);
        Footprint fp{pos, Vector2d(0.5, 0.5), 0};
        if (!space_.FootprintFree(fp, 0.5)) continue;
        space_.AddFootprint(fp);
        vegetation.Tree(pos, 0, -1, rng_.Uniform(0.9, 1.3));
      }
      if (rng_.Bernoulli(d.backdrop_buildings)) {
        Building(p, out, w * rng_.Uniform(1.0, 1.6), rng_.Uniform(10, 20), rng_.Uniform(12, 30),
                 rng_.Uniform(12, 20), true);
      }
    }
    l += w;
  }
}

void BuildingsBuilder::FrontYard(const StreetLine& line, double l, double w, double depth,
                                 VegetationBuilder& vegetation, StreetFurnitureBuilder& furniture) {
  const DensityOptions& d = o_.density;
  const double u = rng_.Uniform();
  Vector2d p, t, out;
  line.at(l + w / 2, &p, &t, &out);
  const double yaw = std::atan2(t.y(), t.x());
  const Vector2d c = p + out * 0.3;
  if (u < d.fence_probability) {
    furniture.Fence(c, yaw, w);
  } else if (u < d.fence_probability + d.hedge_probability) {
    vegetation.Hedge(p, out, yaw, w, depth);
  }
}

void BuildingsBuilder::BuildLots(VegetationBuilder& vegetation, StreetFurnitureBuilder& furniture) {
  const double L = o_.route.cross_street_length_m;
  // Along the route, both sides.
  for (int side : {+1, -1}) {
    StreetLine line;
    line.at = [this, side](double l, Vector2d* p, Vector2d* t, Vector2d* out) {
      const Frame2 f = route_.At(l);
      *p = f.p + side * side_u_ * LeftOf(f.h);
      *t = Dir(f.h);
      *out = side * LeftOf(f.h);
    };
    line.l0 = 0;
    line.l1 = total_;
    line.route_s = [](double l) { return l; };
    line.blocked = street_.ArmZones(side, W_ + kKerbWidth + S_, 0.5);
    BuildLotsAlong(line, vegetation, furniture);
  }
  // Along both sides of every crossing-street arm, and a building closing its end.
  for (const auto& c : street_.crossings) {
    const Frame2 f = route_.At(c.s);
    for (int side : {+1, -1}) {
      if (!c.HasArm(side)) continue;
      const Vector2d axis = side * LeftOf(f.h);  // along the arm, away from the route
      for (int e : {-1, 1}) {
        StreetLine line;
        const Vector2d origin = f.p + Dir(f.h) * (e * (W_ + kKerbWidth + S_));
        line.at = [origin, axis, e, f](double l, Vector2d* p, Vector2d* t, Vector2d* out) {
          *p = origin + axis * l;
          *t = axis;
          *out = e * Dir(f.h);
        };
        line.l0 = side_u_ + 0.5;
        line.l1 = side_u_ + L;
        const double cs = c.s;
        line.route_s = [cs](double) { return cs; };
        BuildLotsAlong(line, vegetation, furniture);
      }
      const Vector2d end = f.p + axis * (side_u_ + L + 0.3);
      Building(end, axis, 2 * (W_ + kKerbWidth + S_) + rng_.Uniform(6, 14), rng_.Uniform(10, 16),
               rng_.Uniform(10, 22), 0, true);
    }
  }
}

void BuildingsBuilder::BuildEnds() {
  for (int e : {-1, 1}) {
    const double s = e < 0 ? 0 : total_;
    const Frame2 f = route_.At(s);
    const Vector2d out = e * Dir(f.h);
    const Vector2d p = f.p + out * (side_u_ + 0.3);
    Building(p, out, 2 * side_u_ + rng_.Uniform(8, 20), rng_.Uniform(10, 16), rng_.Uniform(12, 24),
             0, true);
  }
}

}  // namespace janus::sim::worldgen

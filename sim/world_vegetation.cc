// Vegetation of the procedural world (sim/world_vegetation.h).
#include "sim/world_vegetation.h"

#include <algorithm>

#include "core/dataset.h"

namespace janus::sim::worldgen {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// The tree species, by index (VegetationBuilder::Tree's `species`); lengths are multiples of
// the tree's size. The crown's centre lies crown_centre above the trunk's top, or above the
// ground where crown_on_trunk is false (the spruce's cone starts near the ground).
struct TreeSpecies {
  const char* name;
  double trunk_height, trunk_radius;
  double crown[3];  // Crown extents x, y, z.
  bool crown_on_trunk;
  double crown_centre;
  double bark[3];  // Bark colour, RGB.
};
constexpr TreeSpecies kTreeSpecies[] = {
    {"oak: round crown", 3.0, 0.2, {3.0, 3.0, 2.6}, true, 1.6, {0.3, 0.22, 0.16}},
    {"poplar: columnar", 2.0, 0.14, {1.3, 1.3, 5.0}, true, 4.0, {0.3, 0.22, 0.16}},
    {"spruce: cone", 1.6, 0.16, {2.0, 2.0, 8.5}, false, 1.0, {0.3, 0.22, 0.16}},
    {"plane: broad crown", 3.8, 0.25, {4.2, 4.2, 3.0}, true, 1.8, {0.45, 0.42, 0.33}},
    {"birch: light trunk, small crown", 3.2, 0.11, {1.9, 1.9, 2.6}, true, 1.4, {0.85, 0.84, 0.8}},
};

}  // namespace

void VegetationBuilder::Tree(const Vector2d& p, double base_z, int species, double scale) {
  if (species < 0) species = rng_.UniformInt(0, 4);
  const bool deciduous = species != 2;
  const double size = scale * rng_.Uniform(0.8, 1.25);
  const TreeSpecies& s = kTreeSpecies[std::min(species, 4)];
  const double trunk_h = s.trunk_height * size;
  const double trunk_r = s.trunk_radius * size;
  const Vector3d canopy = Vector3d(s.crown[0], s.crown[1], s.crown[2]) * size;
  const double cz = (s.crown_on_trunk ? trunk_h : 0.0) + s.crown_centre * size;
  const Vector3d bark = Rgb(s.bark[0], s.bark[1], s.bark[2]);
  // Trunks of deciduous trees reach into the crown so bare trees keep their shape.
  const double trunk_total = deciduous ? cz + 0.4 * canopy.z() : trunk_h;
  SceneObject& trunk = Cylinder("tree_trunk", kVegetation, Vector3d(p.x(), p.y(), base_z), trunk_r,
                                trunk_total, "bark", Jitter(rng_, bark, 0.1));
  const int part = trunk.instance_id;
  trunk.params["part_of"] = part;
  trunk.params["species"] = species;
  const Vector3d bark_color = trunk.color;  // (references die when objects grow)
  static const Vector3d kLeaf[] = {Rgb(0.2, 0.42, 0.12), Rgb(0.25, 0.45, 0.15),
                                   Rgb(0.1, 0.28, 0.12), Rgb(0.22, 0.4, 0.14), Rgb(0.3, 0.5, 0.18)};
  if (deciduous) {
    for (int k = 0; k < 3; ++k) {  // branches, visible when the tree is bare
      const double az = rng_.Uniform(0, 2 * kPi) + k * 2 * kPi / 3;
      const double tilt = rng_.Uniform(0.5, 0.9);
      SceneObject& b = Add("tree_branch", kVegetation, Shape::kCylinder, "bark", bark_color);
      b.world_from_object.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(az, Vector3d::UnitZ()) *
                                                        Eigen::AngleAxisd(tilt, Vector3d::UnitY()));
      b.world_from_object.translation =
          Vector3d(p.x(), p.y(), base_z + trunk_h * rng_.Uniform(0.75, 1.0));
      b.size = Vector3d(trunk_r * 0.45, trunk_r * 0.45, 0.8 * std::max(canopy.x(), 1.2));
      b.params["part_of"] = part;
      b.params["species"] = species;
    }
  }
  SceneObject& crown =
      Add("tree_canopy", kVegetation, species == 2 ? Shape::kCone : Shape::kEllipsoid, "foliage",
          Jitter(rng_, kLeaf[species], 0.12), 2.0);
  crown.world_from_object =
      Placement(Vector3d(p.x(), p.y(), base_z + cz), rng_.Uniform(0, 2 * kPi));
  crown.size = Vector3d(canopy.x() * rng_.Uniform(0.9, 1.1), canopy.y() * rng_.Uniform(0.9, 1.1),
                        canopy.z());
  crown.params["part_of"] = part;
  crown.params["species"] = species;
  crown.params["deciduous"] = deciduous;
  crown.params["season_dependent"] = deciduous;
  // Broad crowns (oak, plane) are clusters: two or three smaller lobes around the main one.
  if (species == 0 || species == 3) {
    const Vector3d main_size = crown.size, leaf = crown.color;
    const int lobes = rng_.UniformInt(2, 3);
    for (int k = 0; k < lobes; ++k) {
      const double az = rng_.Uniform(0, 2 * kPi);
      const double r = main_size.x() * rng_.Uniform(0.45, 0.65);
      SceneObject& lobe = Add("tree_canopy", kVegetation, Shape::kEllipsoid, "foliage",
                              Jitter(rng_, leaf, 0.08), 2.0);
      lobe.world_from_object =
          Placement(Vector3d(p.x() + r * std::cos(az), p.y() + r * std::sin(az),
                             base_z + cz + main_size.z() * rng_.Uniform(-0.35, 0.2)),
                    rng_.Uniform(0, 2 * kPi));
      lobe.size = main_size * rng_.Uniform(0.5, 0.7);
      lobe.params["part_of"] = part;
      lobe.params["species"] = species;
      lobe.params["deciduous"] = deciduous;
      lobe.params["season_dependent"] = deciduous;
    }
  }
}

bool VegetationBuilder::Hedge(const Vector2d& p, const Vector2d& out, double yaw, double w,
                              double depth) {
  const double hd = std::min(0.9, depth * 0.5);
  Footprint fp{p + out * (0.2 + hd / 2), Vector2d((w - 0.6) / 2, hd / 2), yaw};
  if (!space_.FootprintFree(fp, 0.1)) return false;
  SceneObject& h =
      Box("hedge", kVegetation, fp.c, 0, yaw, Vector3d(w - 0.6, hd, rng_.Uniform(0.9, 1.8)),
          "foliage", Jitter(rng_, Rgb(0.16, 0.33, 0.12), 0.15), 1.0);
  h.params["season_dependent"] = 1;
  return true;
}

}  // namespace janus::sim::worldgen

// Vegetation of the procedural world (sim/world.h): trees of five species (trunk,
// branches, crown and lobes, all parts of the trunk) and front-yard hedges. The grass
// ground is RoadBuilder::BuildTerrain; where trees stand is decided by the kerbside row
// (StreetFurnitureBuilder) and the lots (BuildingsBuilder).
#pragma once

#include "sim/world_context.h"

namespace janus::sim::worldgen {

class VegetationBuilder : public PartBuilder {
 public:
  explicit VegetationBuilder(WorldContext& ctx) : PartBuilder(ctx) {}

  // A tree standing at p on z = base_z. Species 0 oak, 1 poplar, 2 spruce, 3 plane,
  // 4 birch; species < 0: drawn uniformly. `scale` multiplies the species' size (itself
  // drawn in [0.8, 1.25]).
  void Tree(const Eigen::Vector2d& p, double base_z, int species, double scale);
  // A hedge along a front yard: `front` the middle of the property line, `out` its outward
  // normal, yaw its direction, w the yard's width, depth the yard's depth. Placed only
  // where its footprint is 0.1 m clear of the street and of every placed footprint
  // (returns false otherwise, drawing nothing).
  bool Hedge(const Eigen::Vector2d& front, const Eigen::Vector2d& out, double yaw, double w,
             double depth);
};

}  // namespace janus::sim::worldgen

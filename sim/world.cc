// The procedural street world (conventions in sim/world.h).
//
// Generation order is fixed and every random draw comes from a stream derived from the
// world seed, so the same options give the same scene byte for byte. The parts:
//   sim/world_route.h       the route, the street's cross-section, the crossing streets
//   sim/world_space.h       corridors and footprints: what may stand where
//   sim/world_context.h     the shared state and the object primitives of the parts
//   sim/world_road.h        terrain, road surface, markings, kerbs, sidewalks, crossings
//   sim/world_furniture.h   lamps, signs, poles, bollards, traffic lights, fences; the
//                           kerbside row
//   sim/world_vegetation.h  trees and hedges
//   sim/world_movables.h    parked cars, pedestrians, bicycles
//   sim/world_buildings.h   lots, buildings and their parts, front yards
#include "sim/world.h"

#include "sim/world_buildings.h"
#include "sim/world_context.h"
#include "sim/world_furniture.h"
#include "sim/world_movables.h"
#include "sim/world_road.h"
#include "sim/world_vegetation.h"

namespace janus::sim {

Scene GenerateWorld(const WorldOptions& options) {
  options.Check();
  // The order of these calls is the order of the draws: changing it changes every world.
  worldgen::WorldContext ctx(options);  // route, crossings, corridors
  worldgen::RoadBuilder road(ctx);
  worldgen::StreetFurnitureBuilder furniture(ctx);
  worldgen::VegetationBuilder vegetation(ctx);
  worldgen::MovablesBuilder movables(ctx);
  worldgen::BuildingsBuilder buildings(ctx);
  road.BuildTerrain();
  road.BuildRoad();
  road.BuildIntersections(furniture);
  furniture.BuildKerbside(vegetation, movables);
  movables.BuildParking();
  buildings.BuildLots(vegetation, furniture);
  buildings.BuildEnds();
  buildings.BuildShopSigns();  // Last, from its own stream (DensityOptions::shop_sign_probability).
  return std::move(ctx.scene);
}

std::map<int, int> CountObjectsByClass(const Scene& scene) {
  std::map<int, int> counts;
  for (const auto& o : scene.objects) ++counts[o.class_id];
  return counts;
}

}  // namespace janus::sim

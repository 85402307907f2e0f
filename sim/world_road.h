// The ground and the road surface of the procedural world (sim/world.h): the grass
// terrain, the road with its lane markings, manholes and drain grates, kerbs and
// sidewalks, and the crossing streets (arm roads, kerbs, sidewalks, zebra crossings, stop
// lines, lane arrows; their bollards and traffic lights come from StreetFurnitureBuilder).
#pragma once

#include "sim/world_context.h"
#include "sim/world_furniture.h"

namespace janus::sim::worldgen {

class RoadBuilder : public PartBuilder {
 public:
  explicit RoadBuilder(WorldContext& ctx) : PartBuilder(ctx) {}

  // The grass ground: a rectangle 250 m beyond the route's bounding box (class 6).
  void BuildTerrain();
  // Road, centre and edge lines, manholes and drain grates, kerbs and sidewalks.
  void BuildRoad();
  // Every crossing street; bollards and traffic lights through `furniture`.
  void BuildIntersections(StreetFurnitureBuilder& furniture);

 private:
  // A straight-ahead arrow painted in the lane of `side` (-1: the forward lane, pointing
  // along the route; +1: the backward lane, pointing against it), tip at route distance s.
  void LaneArrow(double s, int side);
};

}  // namespace janus::sim::worldgen

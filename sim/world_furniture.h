// Street furniture of the procedural world (sim/world.h): lamps, traffic signs, utility
// poles, bollards, traffic lights and fences, and the kerbside row that places lamps,
// street trees, signs, utility poles, pedestrians and parked bicycles along both sides.
#pragma once

#include <vector>

#include "sim/world_context.h"

namespace janus::sim::worldgen {

class VegetationBuilder;
class MovablesBuilder;

class StreetFurnitureBuilder : public PartBuilder {
 public:
  explicit StreetFurnitureBuilder(WorldContext& ctx) : PartBuilder(ctx) {}

  // Both sides of the route, left (+1) first; per side in this order: lamps every
  // lamp_spacing_m (staggered between the sides, +-1.5 m), street trees about every
  // tree_spacing_m (x U(0.75, 1.25)), signs (x U(0.7, 1.3)), utility poles (x U(0.85,
  // 1.15)), pedestrians (x U(0.5, 1.5)), parked bicycles (x U(0.6, 1.4)); nothing within
  // the crossings' zones, and lamps, trees and signs at least 2.5 / 3 / 2 m from each other
  // and from the traffic lights.
  void BuildKerbside(VegetationBuilder& vegetation, MovablesBuilder& movables);

  // A street lamp at the kerb of `side` at route distance s, its arm over the road and a
  // SceneLight under its head.
  void Lamp(double s, int side);
  // A traffic sign at the kerb of `side` facing the traffic on that side.
  void Sign(double s, int side);
  // A wooden utility pole with a crossarm at the back of the sidewalk.
  void UtilityPole(double s, int side);
  // A bollard on the sidewalk at xy.
  void Bollard(const Eigen::Vector2d& xy);
  // A traffic light on `side` at route distance s facing the traffic approaching on that
  // side, with a mast arm over the lane; state 0 red, 1 amber, 2 green. Kerbside position
  // s is taken for BuildKerbside.
  void TrafficLight(double s, int side, int state);
  // A fence of front-yard width w (minus 0.4 m) centred at c along yaw; style 0 picket,
  // 1 mesh, 2 rails, drawn here.
  void Fence(const Eigen::Vector2d& c, double yaw, double w);

 private:
  std::vector<double> kerbside_taken_;    // Route distances of the traffic lights.
  const int species_street_[2] = {3, 0};  // Street trees: plane on the right, oak on
                                          // the left.
};

}  // namespace janus::sim::worldgen

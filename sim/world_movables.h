// Vehicles and people of the procedural world (sim/world.h): parked cars (body, cabin,
// four wheels), pedestrians (legs, torso, head) and parked bicycles (frame, two wheels).
// Each is a movable group ("car_0007", ...) present or absent in the world's default
// state (params default_present; traverses flip groups, sim/traverse.h).
#pragma once

#include "sim/world_context.h"

namespace janus::sim::worldgen {

class MovablesBuilder : public PartBuilder {
 public:
  explicit MovablesBuilder(WorldContext& ctx) : PartBuilder(ctx) {}

  // Cars in the parking lanes, both sides (left first), one per parking_slot_m slot
  // outside the crossings' zones, present with probability parked_car_fraction. Nothing
  // when the parking lane is narrower than 1.8 m.
  void BuildParking();

  // A car centred at p heading yaw (12% are vans: a taller body, no cabin).
  void Car(const Eigen::Vector2d& p, double yaw, bool present);
  // A pedestrian standing on the sidewalk at p facing yaw (present with probability 0.6).
  void Pedestrian(const Eigen::Vector2d& p, double yaw);
  // A bicycle standing on the sidewalk at p along yaw (present with probability 0.6).
  void Bicycle(const Eigen::Vector2d& p, double yaw);
};

}  // namespace janus::sim::worldgen

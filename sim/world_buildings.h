// Buildings of the procedural world (sim/world.h): the lots along both sides of the
// route and of every crossing-street arm (buildings, L-shaped frontages, second-row
// backdrop buildings, front yards with a fence or a hedge, gaps with trees), the
// buildings closing each arm and both ends of the route, and each building's roof,
// rooftop box, balconies and awning.
#pragma once

#include <functional>
#include <vector>

#include "sim/world_context.h"

namespace janus::sim::worldgen {

class VegetationBuilder;
class StreetFurnitureBuilder;

class BuildingsBuilder : public PartBuilder {
 public:
  // Draws the phases of the urban wave from the world's "neighbourhoods" stream.
  explicit BuildingsBuilder(WorldContext& ctx);

  // Lots along the route (left side first), then along both sides of every crossing arm
  // and a building closing the arm's end. Gap trees through `vegetation`, hedges through
  // `vegetation`, fences through `furniture`.
  void BuildLots(VegetationBuilder& vegetation, StreetFurnitureBuilder& furniture);
  // Buildings closing the street at both ends of the route.
  void BuildEnds();
  // The shop signs (DensityOptions::shop_sign_probability) of the street-front buildings
  // placed so far, from their own random stream: called last, so that no other object of
  // the world depends on them.
  void BuildShopSigns();

  // How urban the street is at route distance s, in [0, 1]: a slow seeded wave (two
  // sinusoids of wavelength ~neighbourhood_scale_m and ~0.4 of it), so the route passes
  // through a dense, tall centre and low, green residential stretches.
  double Urbanity(double s) const;

  // Places a building whose street facade is centred at front_mid + out * setback; where
  // it does not fit (inside of curves, corners) it shrinks, narrower and shallower, up to
  // three times before giving up. Returns whether it was placed. Gabled roofs on low brick
  // and plaster houses come with the probability of the lot being built (0.6 before the
  // first lot).
  bool Building(const Eigen::Vector2d& front_mid, const Eigen::Vector2d& out, double width,
                double depth, double height, double setback, bool backdrop);

 private:
  // A property line: the back of a sidewalk, parametrised by l.
  struct StreetLine {
    // Point on the property line at parameter l, the line's tangent and the outward
    // normal (away from the street).
    std::function<void(double l, Eigen::Vector2d* p, Eigen::Vector2d* t, Eigen::Vector2d* out)> at;
    double l0, l1;
    std::vector<Interval> blocked;
    std::function<double(double l)> route_s;  // Route distance of parameter l.
  };
  void BuildLotsAlong(const StreetLine& line, VegetationBuilder& vegetation,
                      StreetFurnitureBuilder& furniture);
  // A fence or a hedge (or nothing) in front of the lot [l, l + w] of a given depth.
  void FrontYard(const StreetLine& line, double l, double w, double depth,
                 VegetationBuilder& vegetation, StreetFurnitureBuilder& furniture);

  double urban_phase_[2] = {0, 0};
  double roof_probability_ = 0.6;  // Of a gabled roof on the building being placed.
  // A street facade that may carry a shop sign: its centre at ground level, the building's
  // yaw, its width and its part id.
  struct SignSite {
    Eigen::Vector2d facade;
    double yaw, width;
    int part;
  };
  std::vector<SignSite> sign_sites_;
};

}  // namespace janus::sim::worldgen

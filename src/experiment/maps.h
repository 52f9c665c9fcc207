#pragma once
// Rate maps: each place cell's settled rate and each scale's reward rate with the
// robot held at every point of a grid, computed by model::evaluate, the same
// function the agent uses online.
#include <memory>
#include <string>
#include <vector>

#include "model/params.h"
#include "model/scale.h"
#include "sim/rangefinder.h"

namespace msnav {

struct ScaleMap {
  std::string scale;
  double sigma_r = 0.0;
  int n_cells = 0;
  std::vector<float> place_rates;  // n_cells x ny x nx
  std::vector<float> reward;       // ny x nx
};

struct MapSet {
  std::string path;  // group path under /maps
  std::vector<double> x, y;
  std::vector<ScaleMap> scales;
};

struct MapScale {
  const model::ScaleSpec* spec;
  std::shared_ptr<const model::ScaleWeights> weights;
};

// Grid cell centres every `resolution` m over the arena; points inside a wall hold NaN.
MapSet compute_maps(const sim::WorldSpec& world, const sim::RangefinderParams& rangefinder,
                    const std::vector<MapScale>& scales, double resolution, const std::string& path);

}  // namespace msnav

#include "experiment/maps.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>

#include "model/boundary_vector_cells.h"

namespace msnav {

MapSet compute_maps(const sim::WorldSpec& world, const sim::RangefinderParams& rf_params,
                    const std::vector<MapScale>& scales, double resolution, const std::string& path) {
  MapSet m;
  m.path = path;
  const int nx = std::max(1, static_cast<int>(std::floor(world.size_x / resolution + 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::floor(world.size_y / resolution + 1e-9)));
  for (int i = 0; i < nx; ++i) m.x.push_back(-0.5 * world.size_x + (i + 0.5) * world.size_x / nx);
  for (int i = 0; i < ny; ++i) m.y.push_back(-0.5 * world.size_y + (i + 0.5) * world.size_y / ny);
  const sim::Rangefinder rangefinder(world, rf_params);
  std::vector<model::BoundaryVectorCells> bvcs;
  for (const auto& s : scales) {
    bvcs.emplace_back(s.spec->params, rf_params.beams);
    ScaleMap sm;
    sm.scale = s.spec->name;
    sm.sigma_r = s.spec->params.sigma_r;
    sm.n_cells = s.spec->params.place_cells;
    sm.place_rates.assign(static_cast<std::size_t>(sm.n_cells) * nx * ny, 0.0f);
    sm.reward.assign(static_cast<std::size_t>(nx) * ny, 0.0f);
    m.scales.push_back(std::move(sm));
  }
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  // Each grid row is independent: the result does not depend on the thread count.
  tbb::parallel_for(0, ny, [&](int iy) {
    std::vector<double> ranges(rangefinder.beams());
    for (int ix = 0; ix < nx; ++ix) {
      const std::size_t cell = static_cast<std::size_t>(iy) * nx + ix;
      const bool blocked = sim::point_blocked(world, m.x[ix], m.y[iy]);
      if (!blocked) rangefinder.scan(m.x[ix], m.y[iy], ranges);
      for (std::size_t s = 0; s < scales.size(); ++s) {
        ScaleMap& sm = m.scales[s];
        const std::size_t plane = static_cast<std::size_t>(nx) * ny;
        if (blocked) {
          sm.reward[cell] = nan;
          for (int c = 0; c < sm.n_cells; ++c) sm.place_rates[c * plane + cell] = nan;
          continue;
        }
        const auto& p = scales[s].spec->params;
        model::ScaleActivity a(p.place_cells, bvcs[s].size());
        model::evaluate(p, bvcs[s], *scales[s].weights, ranges, p.map_settle_steps, a);
        sm.reward[cell] = static_cast<float>(a.reward_rate);
        for (int c : a.active) sm.place_rates[c * plane + cell] = a.v[c];
      }
    }
  });
  return m;
}

}  // namespace msnav

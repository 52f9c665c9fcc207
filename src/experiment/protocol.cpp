#include "experiment/protocol.h"

#include "experiment/trial.h"

namespace msnav {

void fill_row(TrialRow& row, EpisodeResult&& e, double wall_seconds) {
  row.steps = e.steps;
  row.reached_goal = e.reached_goal;
  row.timed_out = e.timed_out;
  row.sim_time_s = e.sim_time_s;
  row.exploring_steps = e.exploring_steps;
  row.wall_time_s = wall_seconds;
  row.trajectory = std::move(e.trajectory);
  row.dominant = std::move(e.dominant);
  row.decisions = std::move(e.decisions);
  row.decision_width = e.decision_width;
}

MapSet draw_maps(const ExperimentConfig& c, const WorldEntry& world,
                 const std::vector<std::shared_ptr<const model::ScaleWeights>>& weights, const std::vector<int>& scales,
                 const std::string& path) {
  std::vector<MapScale> list;
  for (std::size_t i = 0; i < scales.size(); ++i) list.push_back({&c.scales[scales[i]], weights[i]});
  return compute_maps(world.spec, c.robot.rangefinder, list, c.map_resolution, path);
}

}  // namespace msnav

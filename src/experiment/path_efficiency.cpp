#include "experiment/path_efficiency.h"

#include <chrono>

#include "experiment/finite_state.h"

namespace msnav {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

std::shared_ptr<const MappedWorld> map_network(const Experiment& e, const Mapping& m, const std::atomic<bool>* cancel,
                                               ProgressSlot* progress) {
  const ExperimentConfig& c = e.variants[m.variant].config;
  const WorldEntry& w = c.worlds[m.world];
  return std::make_shared<MappedWorld>(naming_variant(e.variants[m.variant], [&] {
    return map_world(c, w, mapping_seed(e.root_seeds[m.seed_index], e.name, w.spec.name), cancel, progress);
  }));
}

std::shared_ptr<const MappedWorld> map_for_trials(const Experiment& e, const Task& t, const TaskOutput& out,
                                                  const NetworkLibrary* networks) {
  const ExperimentConfig& c = e.variants[t.variant].config;
  const WorldEntry& w = c.worlds[t.world];
  const Mapping m = mapping_of(e, t);
  std::shared_ptr<const MappedWorld> mapped = networks ? networks->load(e, m) : map_network(e, m, out.cancel, out.progress);
  const std::string path = mapping_map_path(e, t.variant, t.seed_index, t.world);
  if (c.maps && out.want_map(path)) {
    std::vector<int> all;
    for (std::size_t i = 0; i < c.scales.size(); ++i) all.push_back(static_cast<int>(i));
    out.map(draw_maps(c, w, mapped->weights, all, path));
  }
  return mapped;
}

std::string run_path_trial(const Experiment& e, const Task& t, const MappedWorld& mapped, const TaskOutput& out) {
  const ExperimentConfig& c = e.variants[t.variant].config;
  const WorldEntry& w = c.worlds[t.world];
  const int cap = c.params.trial_protocol == model::TrialProtocol::replace_timeouts ? c.params.replacement_cap : 0;
  for (int attempt = 0;; ++attempt) {
    const auto start = std::chrono::steady_clock::now();
    TrialRow row = make_row(e, t, t.trial, attempt);
    model::Agent agent = trial_agent(c, c.strategies[t.strategy], mapped, row.seed);
    sim::Simulation sim = make_simulation(c, w, row.seed);
    if (out.progress) out.progress->begin_phase(Phase::trial);
    EpisodeResult result = naming_variant(e.variants[t.variant], [&] {
      return run_episode(sim, agent, w.spec.start,
                         {c.time_limit_minutes * 60.0, true, c.trajectories, out.cancel, out.progress, c.decisions});
    });
    fill_row(row, std::move(result), seconds_since(start));
    // replace_timeouts: a timed-out trial is run again from a fresh seed, up to the cap.
    row.replaced = row.timed_out && attempt < cap;
    const bool again = row.replaced;
    std::string summary = std::to_string(row.steps) + " steps" + (row.timed_out ? " (timed out)" : "") +
                          (attempt > 0 ? " at attempt " + std::to_string(attempt) : "");
    out.row(std::move(row));
    if (!again) return summary;
  }
}

}  // namespace msnav

#include "experiment/policy_learning.h"

#include <algorithm>
#include <chrono>
#include <optional>

#include "experiment/finite_state.h"
#include "experiment/trial.h"

namespace msnav {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void set_phase(const model::ModelParams& p, int episode, model::Agent& agent) {
  if (episode == 0) {
    agent.mode = model::Mode::explore;
    agent.learning = {true, true, false, true};
  } else {
    agent.mode = model::Mode::exploit;
    agent.learning = {p.exploit_oja, p.exploit_adjacency, true, true};
  }
}

}  // namespace

static std::string run_policy_run(const Experiment& e, const Task& t, const TaskOutput& out);

std::string run_policy_task(const Experiment& e, const Task& t, const TaskOutput& out) {
  return naming_variant(e.variants[t.variant], [&] { return run_policy_run(e, t, out); });
}

// One run: optional pre-mapping, then its episodes.
static std::string run_policy_run(const Experiment& e, const Task& t, const TaskOutput& out) {
  const ExperimentConfig& c = e.variants[t.variant].config;
  const WorldEntry& w = c.worlds[t.world];
  const model::StrategySpec& strategy = c.strategies[t.strategy];
  model::Agent agent = fresh_agent(c, strategy, t.seed);
  sim::Simulation sim = make_simulation(c, w, t.seed);
  if (c.oja_hours > 0 || c.adjacency_hours > 0) {
    // Optional pre-mapping, as in Experiment 1's phases A and B.
    agent.mode = model::Mode::explore;
    agent.learning = {true, false, false, false};
    if (out.progress) out.progress->begin_phase(Phase::oja);
    run_episode(sim, agent, w.spec.start, {c.oja_hours * 3600.0, false, false, out.cancel, out.progress});
    agent.learning = {false, true, false, false};
    if (out.progress) out.progress->begin_phase(Phase::adjacency);
    run_episode(sim, agent, sim.pose(), {c.adjacency_hours * 3600.0, false, false, out.cancel, out.progress});
  }
  const model::ModelParams& p = c.params;
  const int cap = p.trial_protocol == model::TrialProtocol::replace_timeouts ? p.replacement_cap : 0;
  std::int64_t total = 0;
  int replacements = 0;
  for (int episode = 0; episode < c.episodes; ++episode) {
    set_phase(p, episode, agent);
    if (out.progress) out.progress->begin_phase(Phase::episode, episode);
    const double limit = (episode == 0 ? c.discovery_limit_minutes : c.time_limit_minutes) * 60.0;
    for (int attempt = 0;; ++attempt) {
      const auto start = std::chrono::steady_clock::now();
      // timeout_learning discarded: a timed-out episode leaves the networks as it found them.
      std::optional<model::Agent::Snapshot> before;
      if (p.timeout_learning == model::TimeoutLearning::discarded) before = agent.snapshot();
      TrialRow row = make_row(e, t, episode, attempt);
      EpisodeResult result =
          run_episode(sim, agent, w.spec.start, {limit, true, c.trajectories, out.cancel, out.progress, c.decisions});
      fill_row(row, std::move(result), seconds_since(start));
      if (row.timed_out && before) agent.restore(*before);
      row.replaced = row.timed_out && attempt < cap;
      const bool again = row.replaced;
      total += row.steps;
      replacements += again;
      out.row(std::move(row));
      if (!again) break;
    }
    if (c.maps && std::find(c.map_episodes.begin(), c.map_episodes.end(), episode) != c.map_episodes.end()) {
      const std::string path = e.variants[t.variant].name + "/seed_" + std::to_string(e.root_seeds[t.seed_index]) + "/" +
                               w.spec.name + "/" + strategy.name + "/run_" + std::to_string(t.run) + "/episode_" +
                               std::to_string(episode);
      if (out.want_map(path)) {
        std::vector<std::shared_ptr<const model::ScaleWeights>> weights;
        std::vector<int> indices;
        for (const auto& sc : agent.scales()) {
          weights.push_back(sc.weights);
          indices.push_back(sc.global_index);
        }
        out.map(draw_maps(c, w, weights, indices, path));
      }
    }
  }
  return std::to_string(c.episodes) + " episodes, " + std::to_string(total) + " steps" +
         (replacements ? ", " + std::to_string(replacements) + " replaced" : "");
}

}  // namespace msnav

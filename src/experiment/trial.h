#pragma once
// Where the model meets the simulation: one agent driving one simulated robot,
// for the phases of the paper's protocols (docs/model.md, Protocols).
#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "experiment/experiment_config.h"
#include "experiment/progress.h"
#include "model/agent.h"
#include "sim/simulation.h"

namespace msnav {

struct EpisodeResult {
  std::int64_t steps = 0;
  bool reached_goal = false;
  bool timed_out = false;
  double sim_time_s = 0.0;
  std::int64_t exploring_steps = 0;  // counted steps with no scale leading (dominant -1)
  std::vector<float> trajectory;    // x, y, heading per counted step
  std::vector<std::int8_t> dominant;  // per counted step
  std::vector<float> decisions;       // rows of decision_width (model::DecisionLog), when kept
  int decision_width = 0;
};

struct RunLimits {
  double sim_seconds = 0.0;  // stop after this much simulated time
  bool stop_at_goal = true;
  bool record = true;        // keep the trajectory (exploring_steps is counted either way)
  const std::atomic<bool>* cancel = nullptr;  // checked every few hundred steps
  ProgressSlot* progress = nullptr;           // told the simulated time every few hundred steps
  bool decisions = false;    // keep the decisions too (with record)
};

// Thrown out of a run when its cancel flag is raised (Ctrl-C).
struct Cancelled : std::exception {
  const char* what() const noexcept override { return "cancelled"; }
};

// Drives the agent from `start` until the goal (when stop_at_goal) or the time
// limit. On arrival the agent perceives the goal and runs arrive_at_goal(). The
// agent's params choose the goal test (disc or square, and its size),
// the sensing-only steps at the start and how the compass is read.
EpisodeResult run_episode(sim::Simulation& sim, model::Agent& agent, const sim::Pose2& start, const RunLimits& limits);

// Whether the robot at `p` is at the goal, by the params' goal shape and radius.
bool at_goal(const model::ModelParams& params, const sim::WorldSpec& world, const sim::Pose2& p);

// The heading the agent is given for the true heading `heading`, and the rotation of
// the scan that goes with it (compass exact: the heading, 0).
struct HeadingReading {
  double heading = 0.0;
  double scan_rotation = 0.0;
};
HeadingReading read_compass(const model::ModelParams& params, double heading);

// The frozen network of one mapped world (Experiment 1): all scales, read-only.
struct MappedWorld {
  std::vector<std::shared_ptr<const model::ScaleWeights>> weights;  // per experiment scale
  std::vector<model::ScaleActivity> activity;  // at the goal, for episode_activity carried
  EpisodeResult discovery;  // the goal-discovery exploration
};

// Mapping phase A (Oja only), phase B (adjacency only), then goal discovery with
// both on, goal visit and replay; every scale learns on one sensory stream.
MappedWorld map_world(const ExperimentConfig& config, const WorldEntry& world, std::uint64_t seed,
                      const std::atomic<bool>* cancel = nullptr, ProgressSlot* progress = nullptr);

// An agent for `strategy` over the weights of a mapped world: frozen, or with
// trial_learning oja_and_adjacency learning on a copy of them.
model::Agent trial_agent(const ExperimentConfig& config, const model::StrategySpec& strategy, const MappedWorld& mapped,
                         std::uint64_t seed);

// An agent for `strategy` with fresh weights (Experiment 2).
model::Agent fresh_agent(const ExperimentConfig& config, const model::StrategySpec& strategy, std::uint64_t seed);

sim::Simulation make_simulation(const ExperimentConfig& config, const WorldEntry& world, std::uint64_t seed);

}  // namespace msnav

#include "experiment/trial.h"

#include <cmath>
#include <stdexcept>

#include "common/angles.h"
#include "common/rng.h"
#include "experiment/finite_state.h"

namespace msnav {

bool at_goal(const model::ModelParams& params, const sim::WorldSpec& w, const sim::Pose2& p) {
  const double r = params.goal_radius > 0 ? params.goal_radius : w.goal.radius;
  const double dx = p.x - w.goal.x, dy = p.y - w.goal.y;
  if (params.goal_shape == model::GoalShape::square) return std::abs(dx) <= r && std::abs(dy) <= r;
  return std::hypot(dx, dy) <= r;
}

HeadingReading read_compass(const model::ModelParams& params, double heading) {
  if (params.compass == model::CompassReading::exact) return {heading, 0.0};
  // whole_degrees: the authors' bearing runs clockwise (bearing = -heading), in [0, 360),
  // floored to whole degrees. The scan is turned into the world frame by that reading, so
  // beam j measures the direction 2*pi*j/720 + (heading - reading).
  double bearing = -rad_to_deg(heading);
  bearing -= 360.0 * std::floor(bearing / 360.0);
  const double reading = wrap_angle(-deg_to_rad(std::floor(bearing)));
  return {reading, wrap_angle(heading - reading)};
}

sim::Simulation make_simulation(const ExperimentConfig& config, const WorldEntry& world, std::uint64_t seed) {
  return sim::Simulation(world.spec, config.robot, hash_combine(seed, 0x5e5505ULL));
}

std::string variant_parameters(const Variant& variant) {
  const model::ModelParams defaults;
  std::string changed;
  for (const auto& n : model::param_names()) {
    if (model::is_scale_param(n)) continue;
    const std::string v = model::get_param(variant.config.params, n);
    if (v != model::get_param(defaults, n)) changed += (changed.empty() ? "" : ", ") + n + "=" + v;
  }
  return "variant " + variant.name + "; parameters not at their defaults: " + (changed.empty() ? "none" : changed);
}

void check_finite(const model::Agent& agent, std::int64_t steps) {
  for (const auto& sc : agent.scales()) {
    // The potentials too: a NaN potential can leave the rates at 0 (max(NaN, 0)).
    const char* what = !sc.activity.s.allFinite()       ? "place-cell potentials"
                       : !sc.activity.v.allFinite()     ? "place-cell rates"
                       : !sc.weights->reward.allFinite() ? "reward weights"
                                                         : nullptr;
    if (what)
      throw NonFiniteState(std::string("the model's ") + what + " of scale " + sc.spec.name + " are not finite after " +
                           std::to_string(steps) + " steps of an episode");
  }
}

EpisodeResult run_episode(sim::Simulation& sim, model::Agent& agent, const sim::Pose2& start, const RunLimits& limits) {
  EpisodeResult r;
  sim.place(start);
  agent.reset_episode();
  const double t0 = sim.sim_time();
  std::vector<double> ranges(sim.rangefinder().beams());
  double speed = 0.0;
  const model::ModelParams& params = agent.params();
  auto sense = [&](bool goal) {
    const HeadingReading compass = read_compass(params, sim.compass());
    sim.scan(ranges, compass.scan_rotation);
    model::Sensation s;
    s.ranges = ranges;
    s.heading = compass.heading;
    s.speed = speed;
    s.bumper = sim.take_bumper();
    s.at_goal = goal;
    return s;
  };
  auto record = [&](int dominant) {
    if (dominant < 0) ++r.exploring_steps;
    if (!limits.record) return;
    const sim::Pose2 p = sim.pose();
    r.trajectory.insert(r.trajectory.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.heading)});
    r.dominant.push_back(static_cast<std::int8_t>(dominant));
  };
  // Sensing-only steps: the robot stands still for one control tick while the model
  // senses and learns; each is a counted step.
  for (int i = 0; i < params.sensing_steps && sim.sim_time() - t0 < limits.sim_seconds; ++i) {
    agent.perceive(sense(false));
    for (int k = 0; k < sim.params().ticks_per_control; ++k) sim.physics_step(0.0, 0.0);
    ++r.steps;
    record(-1);
  }
  // The agent logs its decisions while this episode runs, and never past it.
  model::DecisionLog log;
  struct Detach {
    model::Agent& agent;
    ~Detach() { agent.decision_log = nullptr; }
  } detach{agent};
  if (limits.record && limits.decisions) {
    agent.decision_log = &log;
    r.decision_width = model::decision_width(agent.scales().size());
  }
  std::int64_t reported = 0;  // steps already told to the progress slot
  auto report = [&] {
    if (!limits.progress) return;
    limits.progress->advance(sim.sim_time() - t0, r.steps - reported);
    reported = r.steps;
  };
  while (sim.sim_time() - t0 < limits.sim_seconds) {
    if ((r.steps & 255) == 0) {
      if (limits.cancel && limits.cancel->load(std::memory_order_relaxed)) throw Cancelled();
      check_finite(agent, r.steps);
      report();
    }
    const model::Sensation s = sense(false);
    agent.perceive(s);
    log.step = r.steps;
    const model::Command cmd = agent.act(s);
    if (cmd.turn) sim.turn_to(cmd.heading, cmd.turn_speed);
    const sim::Pose2 before = sim.pose();
    sim.drive_step(cmd.wheel_speed);
    const sim::Pose2 after = sim.pose();
    speed = std::hypot(after.x - before.x, after.y - before.y) / sim.step_seconds();
    ++r.steps;
    record(cmd.dominant);
    if (limits.stop_at_goal && at_goal(params, sim.world(), after)) {
      agent.perceive(sense(true));
      agent.arrive_at_goal();
      r.reached_goal = true;
      break;
    }
  }
  check_finite(agent, r.steps);
  r.timed_out = !r.reached_goal && limits.stop_at_goal;
  r.sim_time_s = sim.sim_time() - t0;
  r.decisions = std::move(log.rows);
  report();
  return r;
}

MappedWorld map_world(const ExperimentConfig& config, const WorldEntry& world, std::uint64_t seed,
                      const std::atomic<bool>* cancel, ProgressSlot* progress) {
  sim::Simulation sim = make_simulation(config, world, seed);
  model::Agent agent(config.params, sim.rangefinder().beams(), hash_combine(seed, 1));
  for (std::size_t i = 0; i < config.scales.size(); ++i)
    agent.add_scale(config.scales[i], static_cast<int>(i), hash_combine(seed, 100 + i));
  agent.mode = model::Mode::explore;

  // Phase A: Oja only. Phase B: adjacency only. The robot carries on from where it is.
  RunLimits explore{0.0, false, false, cancel, progress};
  auto begin = [&](Phase p) {
    if (progress) progress->begin_phase(p);
  };
  sim.place(world.spec.start);
  agent.learning = {true, false, false, false};
  explore.sim_seconds = config.oja_hours * 3600.0;
  begin(Phase::oja);
  if (explore.sim_seconds > 0) run_episode(sim, agent, world.spec.start, explore);
  agent.learning = {false, true, false, false};
  explore.sim_seconds = config.adjacency_hours * 3600.0;
  const sim::Pose2 resume = sim.pose();
  begin(Phase::adjacency);
  if (explore.sim_seconds > 0) run_episode(sim, agent, resume, explore);

  // Goal discovery: explore with both rules on until the goal; goal visit and replay.
  agent.learning = {true, true, false, true};
  MappedWorld mapped;
  begin(Phase::discovery);
  mapped.discovery = run_episode(sim, agent, world.spec.goal_discovery_start,
                                 {config.discovery_limit_minutes * 60.0, true, true, cancel, progress});
  if (!mapped.discovery.reached_goal)
    throw std::runtime_error("goal discovery in " + world.spec.name + " did not reach the goal within " +
                             std::to_string(config.discovery_limit_minutes) + " simulated minutes");
  for (auto& sc : agent.scales()) {
    mapped.weights.push_back(sc.weights);
    mapped.activity.push_back(sc.activity);
  }
  return mapped;
}

model::Agent trial_agent(const ExperimentConfig& config, const model::StrategySpec& strategy, const MappedWorld& mapped,
                          std::uint64_t seed) {
  model::Agent agent(config.params, config.robot.rangefinder.beams, seed);
  // trial_learning oja_and_adjacency: the trial learns on a copy, so the next trial starts
  // from the mapped weights again.
  const bool learns = config.params.trial_learning == model::TrialLearning::oja_and_adjacency;
  for (const auto& name : strategy.scales) {
    const int i = config.scale_index(name);
    if (learns)
      agent.add_scale_copy(config.scales[i], i, *mapped.weights[i]);
    else
      agent.add_frozen_scale(config.scales[i], i, mapped.weights[i]);
    // episode_activity carried: every trial starts from the activity the network was saved with.
    if (config.params.episode_activity == model::EpisodeActivity::carried) agent.scales().back().activity = mapped.activity[i];
  }
  agent.mode = model::Mode::exploit;
  agent.learning = {learns, learns, false, false};
  return agent;
}

model::Agent fresh_agent(const ExperimentConfig& config, const model::StrategySpec& strategy, std::uint64_t seed) {
  model::Agent agent(config.params, config.robot.rangefinder.beams, hash_combine(seed, 1));
  for (const auto& name : strategy.scales) {
    const int i = config.scale_index(name);
    agent.add_scale(config.scales[i], i, hash_combine(seed, 100 + i));
  }
  return agent;
}

}  // namespace msnav

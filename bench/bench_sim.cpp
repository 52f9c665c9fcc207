// Benchmarks of the simulation and of whole counted steps: one 720-beam scan, one
// physics step, and counted steps per second of a trial and of mapping per strategy.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "experiment/experiment_config.h"
#include "experiment/trial.h"
#include "experiment/world_file.h"
#include "model/place_cells.h"
#include "sim/simulation.h"

namespace msnav {
namespace {

const ExperimentConfig& bench_config() {
  static const ExperimentConfig c =
      load_experiment(std::string(MSNAV_SOURCE_DIR) + "/experiments/exp1_path_efficiency.yaml",
                      {"mapping.oja_hours=0.25", "mapping.adjacency_hours=0.25"})
          .base();
  return c;
}

void BM_Scan720(benchmark::State& state) {
  const auto& w = bench_config().worlds[1];  // env2: three rotated obstacle walls
  sim::Simulation s(w.spec, {});
  s.place({-5.0, 3.0, 0.3});
  std::vector<double> ranges(720);
  for (auto _ : state) {
    s.scan(ranges);
    benchmark::DoNotOptimize(ranges.data());
  }
}
BENCHMARK(BM_Scan720);

void BM_PhysicsStep(benchmark::State& state) {
  const auto& w = bench_config().worlds[0];
  sim::Simulation s(w.spec, {});
  s.place({-8.0, 0.0, 0.0});
  int n = 0;
  for (auto _ : state) {
    s.physics_step(16.0, 15.0);  // a gentle curve that stays clear of the walls for a while
    if (++n == 2000) {
      state.PauseTiming();
      s.place({-8.0, 0.0, 0.0});
      n = 0;
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_PhysicsStep);

const MappedWorld& mapped_env1() {
  static const MappedWorld m = map_world(bench_config(), bench_config().worlds[0], 42);
  return m;
}

// Counted steps per second of a frozen exploitation trial from the start (env1).
void BM_TrialSteps(benchmark::State& state) {
  const auto& c = bench_config();
  const auto& strategy = c.strategies[state.range(0)];
  const MappedWorld& mapped = mapped_env1();
  std::int64_t steps = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    model::Agent agent = trial_agent(c, strategy, mapped, seed);
    sim::Simulation s = make_simulation(c, c.worlds[0], seed++);
    steps += run_episode(s, agent, c.worlds[0].spec.start, {400.0, true, false}).steps;
  }
  state.SetLabel(strategy.name);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrialSteps)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->Iterations(3);

// Counted steps per second of exploration with Oja and adjacency learning on, the
// strategy's scales only (the policy-learning and mapping workload).
void BM_MappingSteps(benchmark::State& state) {
  const auto& c = bench_config();
  const auto& strategy = c.strategies[state.range(0)];
  std::int64_t steps = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    model::Agent agent = fresh_agent(c, strategy, seed);
    agent.mode = model::Mode::explore;
    agent.learning = {true, true, false, false};
    sim::Simulation s = make_simulation(c, c.worlds[0], seed++);
    steps += run_episode(s, agent, c.worlds[0].spec.start, {300.0, false, false}).steps;
  }
  state.SetLabel(strategy.name);
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MappingSteps)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace msnav

namespace msnav {
namespace {

// A multiscale agent that has explored with both rules on, so that its active and
// traced sets have their real size; and one scan from where it stands.
struct LearningAgent {
  model::Agent agent;
  std::vector<double> ranges;
  double heading = 0.0;
};

LearningAgent& learning_agent() {
  static LearningAgent la = [] {
    const auto& c = bench_config();
    LearningAgent out{fresh_agent(c, c.strategies[3], 9), std::vector<double>(720), 0.0};
    out.agent.mode = model::Mode::explore;
    out.agent.learning = {true, true, false, false};
    sim::Simulation s = make_simulation(c, c.worlds[0], 9);
    run_episode(s, out.agent, c.worlds[0].spec.start, {1200.0, false, false});
    // Carry on until every scale has active cells (the small scale is silent on some steps).
    for (int i = 0; i < 2000; ++i) {
      s.scan(out.ranges);
      model::Sensation sense;
      sense.ranges = out.ranges;
      sense.heading = s.compass();
      sense.bumper = s.take_bumper();
      out.agent.perceive(sense);
      bool all_active = true;
      for (const auto& sc : out.agent.scales()) all_active = all_active && !sc.activity.active.empty();
      if (all_active) break;
      const model::Command cmd = out.agent.act(sense);
      if (cmd.turn) s.turn_to(cmd.heading, 8.0);
      s.drive_step(cmd.wheel_speed);
    }
    out.heading = s.compass();
    return out;
  }();
  return la;
}

void BM_ComponentBvc(benchmark::State& state) {
  auto& la = learning_agent();
  for (auto _ : state)
    for (auto& sc : la.agent.scales()) sc.bvcs.rates(la.ranges, sc.activity.bvc);
  state.SetLabel("3 scales");
}
BENCHMARK(BM_ComponentBvc);

void BM_ComponentPlaceCells(benchmark::State& state) {
  auto& la = learning_agent();
  for (auto& sc : la.agent.scales()) sc.bvcs.rates(la.ranges, sc.activity.bvc);
  for (auto _ : state) {
    for (auto& sc : la.agent.scales()) {
      auto& a = sc.activity;
      model::place_input(sc.weights->w_pb, a.bvc, a.input);
      model::place_dynamics(sc.spec.params, a.input, a.bvc.sum(), a.s, a.v);
      model::active_indices(a.v, a.active);
    }
  }
  state.SetLabel("3 scales, input and one Euler step");
}
BENCHMARK(BM_ComponentPlaceCells);

void BM_ComponentAdjacency(benchmark::State& state) {
  auto& la = learning_agent();
  const auto gate = la.agent.scales()[0].activity.hd_trace;
  // Every iteration starts from the same traces: repeating one step would decay them away.
  std::vector<Eigen::VectorXf> u0;
  std::vector<std::vector<int>> traced0;
  for (auto& sc : la.agent.scales()) {
    u0.push_back(sc.activity.u);
    traced0.push_back(sc.activity.traced);
  }
  std::size_t traced = 0, active = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (std::size_t i = 0; i < u0.size(); ++i) {
      la.agent.scales()[i].activity.u = u0[i];
      la.agent.scales()[i].activity.traced = traced0[i];
    }
    state.ResumeTiming();
    for (auto& sc : la.agent.scales()) {
      auto& a = sc.activity;
      model::update_place_traces(sc.spec.params, a.v, a.active, a.u, a.traced);
      model::adjacency_update(sc.spec.params, sc.learnable->adjacency, a.v, a.active, a.u, a.traced, gate);
      traced += a.traced.size();
      active += a.active.size();
    }
  }
  state.counters["active"] = static_cast<double>(active) / state.iterations();
  state.counters["traced"] = static_cast<double>(traced) / state.iterations();
  state.SetLabel("3 scales, traces and STDP update");
}
BENCHMARK(BM_ComponentAdjacency);

void BM_ComponentPreplay(benchmark::State& state) {
  auto& la = learning_agent();
  std::array<Eigen::VectorXf, model::kHeadings> out;
  for (auto _ : state) {
    for (auto& sc : la.agent.scales()) {
      model::preplay_all(sc.weights->adjacency, sc.activity.v, sc.activity.active, out);
      benchmark::DoNotOptimize(out[0].data());
    }
  }
  state.SetLabel("3 scales x 8 headings");
}
BENCHMARK(BM_ComponentPreplay);

void BM_ComponentDecision(benchmark::State& state) {
  auto& la = learning_agent();
  for (auto _ : state) benchmark::DoNotOptimize(la.agent.evaluate_decision(la.ranges).fusion.heading);
  state.SetLabel("3 scales: preplay, Q, mask, fusion");
}
BENCHMARK(BM_ComponentDecision);

}  // namespace
}  // namespace msnav

// Benchmarks of the neural model on a realistic state: one counted exploration step
// with Oja and adjacency learning (what Agent::perceive does), and one exploitation
// decision (Agent::evaluate_decision), per scale and for the three paper scales
// together; the same for the dense reference (tests/cpp/dense_reference.h); and the
// resident memory of one multiscale agent.
//
// The state comes from an agent exploring the open 20 x 20 m arena (env1) for
// kWarmupSteps counted steps with learning on, followed by one goal visit and replay,
// so that active sets, traces, weights and the reward map have their real sizes. The
// timed exploration steps replay a recorded continuation of that walk, each run from
// the same saved state; the decisions are made on activity saved along it.
//
// Run: build/bench/msnav_bench --benchmark_filter=Model --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "../tests/cpp/dense_reference.h"
#include "common/angles.h"
#include "common/rng.h"
#include "experiment/world_file.h"
#include "model/agent.h"
#include "model/place_cells.h"
#include "model/reward_cells.h"
#include "sim/rangefinder.h"
#include "sim/world_spec.h"

namespace msnav {
namespace {

using model::Agent;
using model::AgentScale;
using model::ModelParams;

constexpr int kBeams = 720;
constexpr int kWarmupSteps = 5000;
constexpr int kRecordedSteps = 4000;
constexpr double kStepSeconds = 0.192;
constexpr double kWheelRadius = 0.031;
constexpr double kBodyRadius = 0.1675;

// VmRSS or VmHWM of this process, in MiB.
double proc_status_mib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(line.find(':') + 1)) / 1024.0;  // kB
  }
  return -1.0;
}

struct Sensed {
  std::vector<double> ranges;
  double heading;
  double speed;
  bool bumper;
};

// A point robot driven by commands through the arena: straight moves of one counted
// step, stopped (bumper pressed) where the body would touch a wall.
class Walker {
 public:
  Walker(const sim::WorldSpec& world, double x, double y, double heading)
      : world_(world), rangefinder_(world, {}), x_(x), y_(y), heading_(heading) {}

  Sensed sense() const {
    Sensed s{std::vector<double>(kBeams), heading_, speed_, bumper_};
    rangefinder_.scan(x_, y_, s.ranges);
    return s;
  }
  void drive(double heading, double wheel_speed) {
    heading_ = heading;
    const double d = wheel_speed * kWheelRadius * kStepSeconds;
    const double nx = x_ + d * std::cos(heading_), ny = y_ + d * std::sin(heading_);
    bumper_ = sim::point_blocked(world_, nx, ny, kBodyRadius);
    speed_ = bumper_ ? 0.0 : d / kStepSeconds;
    if (!bumper_) x_ = nx, y_ = ny;
  }
  void place(double x, double y) { x_ = x, y_ = y; }
  double heading() const { return heading_; }

 private:
  sim::WorldSpec world_;
  sim::Rangefinder rangefinder_;
  double x_, y_, heading_, speed_ = 0.0;
  bool bumper_ = false;
};

model::Sensation sensation(const Sensed& s) { return {s.ranges, s.heading, s.speed, s.bumper, false}; }

// The paper's multiscale agent (2000 / 500 / 250 place cells) with fresh weights.
std::unique_ptr<Agent> multiscale_agent() {
  const ModelParams base;
  auto agent = std::make_unique<Agent>(base, kBeams, 1);
  const auto scales = model::default_scales(base);
  for (std::size_t i = 0; i < scales.size(); ++i) agent->add_scale(scales[i], static_cast<int>(i), 1000 + i);
  return agent;
}

// Peak resident memory of one multiscale agent: VmHWM before and after constructing
// it and running a few learning steps, measured before anything else is allocated.
struct MemoryUse {
  double hwm_before = 0, hwm_after = 0, rss_before = 0, rss_after = 0;
};
MemoryUse& memory_use() {
  static MemoryUse m;
  return m;
}
void measure_agent_memory() {
  const sim::WorldSpec world = load_world(std::string(MSNAV_SOURCE_DIR) + "/worlds/env1_open.yaml");
  Walker walker(world, -8.0, 8.0, -kPi / 4);
  MemoryUse& m = memory_use();
  m.hwm_before = proc_status_mib("VmHWM");
  m.rss_before = proc_status_mib("VmRSS");
  {
    auto agent = multiscale_agent();
    agent->learning.oja = agent->learning.adjacency = true;
    for (int t = 0; t < 20; ++t) {
      const Sensed s = walker.sense();
      agent->perceive(sensation(s));
      const model::Command c = agent->act(sensation(s));
      walker.drive(c.turn ? c.heading : s.heading, c.wheel_speed);
    }
    m.hwm_after = proc_status_mib("VmHWM");
    m.rss_after = proc_status_mib("VmRSS");
  }
}

// The realistic state: the warmed-up agent, the recorded walk that follows, dense
// copies of the agent's scales, and snapshots of activity for the decisions.
struct Bench {
  ModelParams behaviour;
  std::unique_ptr<Agent> agent;
  std::vector<Sensed> walk;
  std::vector<dense::Scale> dense_scales;
  dense::Headings dense_hd_trace{};
  std::vector<std::unique_ptr<Agent>> single;  // one frozen agent per scale over the same weights
  std::vector<std::vector<model::ScaleActivity>> snapshots;  // per scale: activity at points of the walk
  std::vector<model::ScaleWeights> pristine_weights;          // the state every exploration run starts from
  std::vector<model::ScaleActivity> pristine_activity;
  double mean_active[3] = {}, mean_traced[3] = {};
};

Bench& bench() {
  static Bench b = [] {
    Bench b;
    const sim::WorldSpec world = load_world(std::string(MSNAV_SOURCE_DIR) + "/worlds/env1_open.yaml");
    b.agent = multiscale_agent();
    Agent& agent = *b.agent;
    agent.learning.oja = agent.learning.adjacency = true;
    Walker walker(world, world.start.x, world.start.y, world.start.heading);
    for (int t = 0; t < kWarmupSteps; ++t) {
      const Sensed s = walker.sense();
      agent.perceive(sensation(s));
      const model::Command c = agent.act(sensation(s));
      walker.drive(c.turn ? c.heading : s.heading, c.wheel_speed);
    }
    // One goal visit and replay at the goal, so that the decisions see a reward map.
    walker.place(world.goal.x, world.goal.y);
    agent.learning = {};
    for (int t = 0; t < 5; ++t) agent.perceive(sensation(walker.sense()));
    agent.learning.reward = true;
    agent.arrive_at_goal();
    agent.learning = {};
    agent.learning.oja = agent.learning.adjacency = true;
    // The state every exploration run starts from, and its dense copy.
    for (const AgentScale& sc : agent.scales()) {
      b.pristine_weights.push_back(*sc.weights);
      b.pristine_activity.push_back(sc.activity);
      dense::Scale d(sc.spec.params, sc.bvcs.size());
      d.w_pb = sc.weights->w_pb.cast<double>();
      for (int k = 0; k < model::kHeadings; ++k) d.w_pp[k] = sc.weights->adjacency.slice(k).cast<double>();
      d.reward = sc.weights->reward.cast<double>();
      d.s = sc.activity.s.cast<double>();
      d.v = sc.activity.v.cast<double>();
      d.u = sc.activity.u.cast<double>();
      b.dense_scales.push_back(std::move(d));
    }
    std::copy(agent.scales()[0].activity.hd_trace.begin(), agent.scales()[0].activity.hd_trace.end(), b.dense_hd_trace.begin());
    // The continuation of the walk, recorded (the agent explores on, learning): the
    // timed steps replay it from that state.
    for (int t = 0; t < kRecordedSteps; ++t) {
      Sensed s = walker.sense();
      agent.perceive(sensation(s));
      const model::Command c = agent.act(sensation(s));
      walker.drive(c.turn ? c.heading : s.heading, c.wheel_speed);
      for (std::size_t i = 0; i < agent.scales().size(); ++i) {
        b.mean_active[i] += agent.scales()[i].activity.active.size() / double(kRecordedSteps);
        b.mean_traced[i] += agent.scales()[i].activity.traced.size() / double(kRecordedSteps);
      }
      if (t % 200 == 0) {
        b.snapshots.resize(agent.scales().size());
        for (std::size_t i = 0; i < agent.scales().size(); ++i) b.snapshots[i].push_back(agent.scales()[i].activity);
      }
      b.walk.push_back(std::move(s));
    }
    for (std::size_t i = 0; i < agent.scales().size(); ++i) {
      std::fprintf(stderr, "state of %s: %.1f active, %.1f traced place cells per step (of %d)\n",
                   agent.scales()[i].spec.name.c_str(), b.mean_active[i], b.mean_traced[i],
                   agent.scales()[i].spec.params.place_cells);
    }
    // Frozen single-scale agents over the same weights, for the per-scale decisions.
    for (std::size_t i = 0; i < agent.scales().size(); ++i) {
      const AgentScale& sc = agent.scales()[i];
      auto one = std::make_unique<Agent>(b.behaviour, kBeams, 2);
      one->add_frozen_scale(sc.spec, static_cast<int>(i), sc.weights);
      one->scales()[0].activity = sc.activity;
      b.single.push_back(std::move(one));
    }
    return b;
  }();
  return b;
}

// ---------------------------------------------------------------- exploration step

// Every exploration run (each call of a benchmark function) starts from the same state
// at the start of the recorded walk: the steps learn, and would otherwise drift it.
void restore(Bench& b) {
  for (std::size_t i = 0; i < b.agent->scales().size(); ++i) {
    AgentScale& sc = b.agent->scales()[i];
    *sc.learnable = b.pristine_weights[i];  // same sizes: copied in place
    sc.activity = b.pristine_activity[i];
  }
}

// One scale's part of Agent::perceive with Oja and adjacency learning on.
void fast_step(AgentScale& sc, const model::Sensation& s, const model::HeadingArray& gate) {
  const ModelParams& p = sc.spec.params;
  model::ScaleActivity& a = sc.activity;
  model::evaluate(p, sc.bvcs, *sc.weights, s.ranges, 1, a);
  model::oja_update(p, sc.learnable->w_pb, a.v, a.active, a.bvc);
  model::update_place_traces(p, a.v, a.active, a.u, a.traced);
  if (!s.bumper) model::adjacency_update(p, sc.learnable->adjacency, a.v, a.active, a.u, a.traced, gate);
}

void BM_ModelExploreStep(benchmark::State& state) {
  Bench& b = bench();
  restore(b);
  const int scale = static_cast<int>(state.range(0));  // -1: the multiscale agent
  const model::Learning learning = b.agent->learning;
  model::HeadingArray hd_trace = b.agent->scales()[0].activity.hd_trace;  // equal at every scale (traces every step)
  std::size_t t = 0;
  double active = 0, traced = 0;
  for (auto _ : state) {
    const model::Sensation s = sensation(b.walk[t++ % b.walk.size()]);
    if (scale < 0) {
      b.agent->perceive(s);
    } else {
      const model::HeadingArray hd = model::head_direction_rates(b.behaviour, s.heading, s.speed);
      for (int k = 0; k < model::kHeadings; ++k) hd_trace[k] += b.behaviour.r_m * (hd[k] - hd_trace[k]);
      fast_step(b.agent->scales()[scale], s, hd_trace);
    }
    const auto& a = b.agent->scales()[scale < 0 ? 0 : scale].activity;
    active += a.active.size();
    traced += a.traced.size();
  }
  b.agent->learning = learning;
  state.counters["active"] = benchmark::Counter(active, benchmark::Counter::kAvgIterations);
  state.counters["traced"] = benchmark::Counter(traced, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ModelExploreStep)->ArgName("scale")->Arg(0)->Arg(1)->Arg(2)->Arg(-1)->Unit(benchmark::kMicrosecond);

void BM_DenseExploreStep(benchmark::State& state) {
  Bench& b = bench();
  const int scale = static_cast<int>(state.range(0));
  const dense::Learning learning{.oja = true, .adjacency = true, .td = false};
  std::size_t t = 0;
  for (auto _ : state) {
    const Sensed& s = b.walk[t++ % b.walk.size()];
    dense::update_hd_trace(b.behaviour, dense::hd_rates(b.behaviour, s.heading, s.speed), b.dense_hd_trace);
    for (int i = 0; i < static_cast<int>(b.dense_scales.size()); ++i) {
      if (scale >= 0 && i != scale) continue;
      dense::perceive(b.dense_scales[i], s.ranges, learning, b.dense_hd_trace, s.bumper, false);
    }
    benchmark::DoNotOptimize(b.dense_scales[0].v.data());
  }
}
BENCHMARK(BM_DenseExploreStep)->ArgName("scale")->Arg(0)->Iterations(15)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseExploreStep)->ArgName("scale")->Arg(1)->Iterations(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseExploreStep)->ArgName("scale")->Arg(2)->Iterations(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseExploreStep)->ArgName("scale")->Arg(-1)->Iterations(15)->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------- exploitation decision

// Agent::evaluate_decision on states taken along the walk (swapped in, O(1)).
void BM_ModelDecision(benchmark::State& state) {
  Bench& b = bench();
  const int scale = static_cast<int>(state.range(0));
  Agent& agent = scale < 0 ? *b.agent : *b.single[scale];
  std::size_t t = 0;
  int valid = 0;
  for (auto _ : state) {
    const std::size_t n = t++;
    for (std::size_t i = 0; i < agent.scales().size(); ++i) {
      auto& snaps = b.snapshots[scale < 0 ? i : scale];
      std::swap(agent.scales()[i].activity, snaps[n % snaps.size()]);
    }
    const Agent::Decision d = agent.evaluate_decision(b.walk[(n * 200) % b.walk.size()].ranges);
    valid += d.fusion.valid;
    benchmark::DoNotOptimize(d.fusion.heading);
  }
  state.counters["valid"] = benchmark::Counter(valid, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ModelDecision)->ArgName("scale")->Arg(0)->Arg(1)->Arg(2)->Arg(-1)->Unit(benchmark::kMicrosecond);

void BM_DenseDecision(benchmark::State& state) {
  Bench& b = bench();
  const int scale = static_cast<int>(state.range(0));
  std::vector<const dense::Scale*> scales;
  for (int i = 0; i < static_cast<int>(b.dense_scales.size()); ++i)
    if (scale < 0 || i == scale) scales.push_back(&b.dense_scales[i]);
  std::size_t t = 0;
  for (auto _ : state) {
    const dense::Decision d = dense::decide(b.behaviour, scales, b.walk[(t++ * 200) % b.walk.size()].ranges);
    benchmark::DoNotOptimize(d.fusion.heading);
  }
}
BENCHMARK(BM_DenseDecision)->ArgName("scale")->Arg(0)->Iterations(20)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseDecision)->ArgName("scale")->Arg(1)->Iterations(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseDecision)->ArgName("scale")->Arg(2)->Iterations(500)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseDecision)->ArgName("scale")->Arg(-1)->Iterations(20)->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------- memory

// Resident memory of one multiscale agent (measured once, before any other state):
// the rise of the process's peak (VmHWM) and of its resident set (VmRSS).
void BM_ModelAgentMemory(benchmark::State& state) {
  const MemoryUse& m = memory_use();
  for (auto _ : state) benchmark::DoNotOptimize(m.hwm_after);
  state.counters["peak_MiB"] = m.hwm_after - m.hwm_before;
  state.counters["rss_MiB"] = m.rss_after - m.rss_before;
  state.counters["process_peak_MiB"] = m.hwm_after;
}
BENCHMARK(BM_ModelAgentMemory)->Iterations(1);

}  // namespace
}  // namespace msnav

// The benchmark binary's one main: the agent's memory is measured before anything else.
int main(int argc, char** argv) {
  msnav::measure_agent_memory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

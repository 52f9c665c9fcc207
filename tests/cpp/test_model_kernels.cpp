// The fast kernels of src/model (float, active sets, windows) against the dense,
// double-precision reference (dense_reference.h), driven in lockstep over thousands
// of steps at every paper scale. Each implementation keeps its own state (rates,
// traces, weights) and the two are compared every step or periodically.
//
// "Equal to 1e-5 relative" means, per compared vector or matrix x (fast) and r
// (reference):  max_i |x_i - r_i| <= 1e-5 * max(max_i |r_i|, 1e-3),
// i.e. relative to the largest entry of the reference, with an absolute floor of
// 1e-8 for references whose entries are all below 1e-3 (a silent vector).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "common/angles.h"
#include "common/rng.h"
#include "dense_reference.h"
#include "model/adjacency.h"
#include "model/agent.h"
#include "model/boundary_vector_cells.h"
#include "model/head_direction.h"
#include "model/params.h"
#include "model/place_cells.h"
#include "model/reward_cells.h"

namespace msnav::model {
namespace {

constexpr int kBeams = 720;
constexpr double kTolerance = 1e-5;
constexpr double kFloor = 1e-3;

struct PaperScale {
  const char* name;
  int cells;
  double sigma_r;
};
constexpr PaperScale kSmall{"small", 2000, 0.5}, kMedium{"medium", 500, 2.0}, kLarge{"large", 250, 4.0};

ModelParams scale_params(const PaperScale& s) {
  ModelParams p;
  p.place_cells = s.cells;
  p.sigma_r = s.sigma_r;
  return p;
}

template <typename F, typename R>
double rel_error(const F& fast, const R& ref) {
  const Eigen::ArrayXXd f = fast.template cast<double>().array();
  const Eigen::ArrayXXd r = ref.template cast<double>().array();
  if (f.size() != r.size()) return INFINITY;
  if (r.size() == 0) return 0.0;
  return (f - r).abs().maxCoeff() / std::max(r.abs().maxCoeff(), kFloor);
}

#define EXPECT_CLOSE(fast, ref, what)                                           \
  do {                                                                          \
    const double err_ = rel_error(fast, ref);                                   \
    EXPECT_LE(err_, kTolerance) << what;                                        \
    if (err_ > kTolerance) return ::testing::AssertionFailure() << what;        \
  } while (0)

// Scans whose ranges (in [0.2, 28]) vary smoothly with angle and from step to step:
// a drifting level, four drifting angular harmonics and a near wall over a drifting
// arc (a discontinuity in angle, as the edge of an obstacle makes).
class SmoothScans {
 public:
  explicit SmoothScans(std::uint64_t seed) : rng_(seed), ranges_(kBeams) {
    level_ = rng_.uniform(5, 20);
    for (int m = 0; m < 4; ++m) amp_[m] = rng_.uniform(0, 4), phase_[m] = rng_.uniform(0, kTwoPi);
    wall_from_ = rng_.uniform(0, kTwoPi);
    wall_width_ = 0.6;
    wall_range_ = 1.5;
    fill();
  }
  const std::vector<double>& ranges() const { return ranges_; }
  void next() {
    level_ = std::clamp(level_ + rng_.normal(0, 0.3), 1.0, 26.0);
    for (int m = 0; m < 4; ++m) {
      amp_[m] = std::clamp(amp_[m] + rng_.normal(0, 0.1), 0.0, 8.0);
      phase_[m] += rng_.normal(0, 0.05);
    }
    wall_from_ += rng_.normal(0, 0.03);
    wall_width_ = std::clamp(wall_width_ + rng_.normal(0, 0.02), 0.1, 1.5);
    wall_range_ = std::clamp(wall_range_ + rng_.normal(0, 0.05), 0.2, 6.0);
    fill();
  }

 private:
  void fill() {
    for (int j = 0; j < kBeams; ++j) {
      const double a = kTwoPi * j / kBeams;
      double r = level_;
      for (int m = 0; m < 4; ++m) r += amp_[m] * std::cos((m + 1) * a + phase_[m]);
      if (wrap_angle(a - wall_from_) >= 0 && wrap_angle(a - wall_from_) < wall_width_) r = std::min(r, wall_range_);
      ranges_[j] = std::clamp(r, 0.2, 28.0);
    }
  }
  Rng rng_;
  std::vector<double> ranges_;
  double level_, amp_[4], phase_[4], wall_from_, wall_width_, wall_range_;
};

// Sparse place-cell-like rates: each cell has a field centre in the 20 x 20 m box and
// fires tanh(max(0, 1.6 exp(-d^2 / 2 w^2) - 0.6)) as a point walks through it.
class SparseRates {
 public:
  SparseRates(int n, double width, std::uint64_t seed) : rng_(seed), cx_(n), cy_(n), rates_(n), width_(width) {
    for (int i = 0; i < n; ++i) cx_[i] = rng_.uniform(-10, 10), cy_[i] = rng_.uniform(-10, 10);
    next();
  }
  const Eigen::VectorXf& rates() const { return rates_; }
  double heading() const { return heading_; }
  void next() {
    heading_ = wrap_angle(heading_ + rng_.normal(0, 0.3));
    double nx = x_ + 0.095 * std::cos(heading_), ny = y_ + 0.095 * std::sin(heading_);
    if (std::abs(nx) > 9.8 || std::abs(ny) > 9.8) {
      heading_ = wrap_angle(heading_ + kPi);
      nx = x_, ny = y_;
    }
    x_ = nx, y_ = ny;
    for (int i = 0; i < rates_.size(); ++i) {
      const double d2 = (x_ - cx_[i]) * (x_ - cx_[i]) + (y_ - cy_[i]) * (y_ - cy_[i]);
      rates_[i] = static_cast<float>(std::tanh(std::max(0.0, 1.6 * std::exp(-d2 / (2 * width_ * width_)) - 0.6)));
    }
  }

 private:
  Rng rng_;
  std::vector<double> cx_, cy_;
  Eigen::VectorXf rates_;
  double width_, x_ = 0, y_ = 0, heading_ = 0;
};

dense::Vec to_dense(const Eigen::VectorXf& v) { return v.cast<double>(); }
dense::Headings to_dense(const HeadingArray& h) {
  dense::Headings d{};
  std::copy(h.begin(), h.end(), d.begin());
  return d;
}

// ---------------------------------------------------------------- BVCs

::testing::AssertionResult bvc_lockstep(const PaperScale& s, int steps) {
  const ModelParams p = scale_params(s);
  BoundaryVectorCells bvcs(p, kBeams);
  SmoothScans scans(11);
  Eigen::VectorXf fast;
  for (int t = 0; t < steps; ++t, scans.next()) {
    bvcs.rates(scans.ranges(), fast);
    const dense::Vec ref = dense::bvc_rates(p, scans.ranges());
    EXPECT_CLOSE(fast, ref, s.name << " BVC rates, step " << t);
  }
  return ::testing::AssertionSuccess();
}

TEST(KernelEquivalence, BvcRatesSmall) { EXPECT_TRUE(bvc_lockstep(kSmall, 2000)); }
TEST(KernelEquivalence, BvcRatesMedium) { EXPECT_TRUE(bvc_lockstep(kMedium, 2000)); }
TEST(KernelEquivalence, BvcRatesLarge) { EXPECT_TRUE(bvc_lockstep(kLarge, 2000)); }

TEST(KernelEquivalence, BvcRatesOffGridSettings) {
  // Other grids than the paper's: fewer/more distances, a wider angular tuning.
  for (auto [n_d, max_d, sigma_theta, sigma_r] : {std::tuple{4, 6.0, 1.0, 0.5}, std::tuple{80, 30.0, 3.0, 1.0},
                                                  std::tuple{10, 12.0, 10.0, 8.0}}) {
    ModelParams p;
    p.bvc_distances = n_d;
    p.bvc_max_distance = max_d;
    p.sigma_theta_deg = sigma_theta;
    p.sigma_r = sigma_r;
    BoundaryVectorCells bvcs(p, kBeams);
    SmoothScans scans(5);
    Eigen::VectorXf fast;
    for (int t = 0; t < 200; ++t, scans.next()) {
      bvcs.rates(scans.ranges(), fast);
      const double err = rel_error(fast, dense::bvc_rates(p, scans.ranges()));
      ASSERT_LE(err, kTolerance) << n_d << " distances, sigma_theta " << sigma_theta << ", step " << t;
    }
  }
}

// ---------------------------------------------------------------- place cells and Oja

::testing::AssertionResult place_lockstep(const PaperScale& s, int steps, int weight_every) {
  const ModelParams p = scale_params(s);
  BoundaryVectorCells bvcs(p, kBeams);
  Rng rng(21);
  Eigen::MatrixXf w_pb = initial_bvc_weights(p, bvcs.size(), rng);
  Eigen::VectorXf bvc, input, sf = Eigen::VectorXf::Zero(s.cells), vf = Eigen::VectorXf::Zero(s.cells);
  std::vector<int> active;
  dense::Mat w_ref = w_pb.cast<double>();
  dense::Vec sr = dense::Vec::Zero(s.cells), vr = dense::Vec::Zero(s.cells);
  SmoothScans scans(31);
  long active_total = 0;
  for (int t = 0; t < steps; ++t, scans.next()) {
    bvcs.rates(scans.ranges(), bvc);
    place_input(w_pb, bvc, input);
    place_dynamics(p, input, bvc.cast<double>().sum(), sf, vf);
    active_indices(vf, active);
    oja_update(p, w_pb, vf, active, bvc);

    const dense::Vec bvc_ref = dense::bvc_rates(p, scans.ranges());
    const dense::Vec input_ref = dense::place_input(w_ref, bvc_ref);
    dense::place_dynamics(p, input_ref, bvc_ref, sr, vr);
    dense::oja_update(p, w_ref, vr, bvc_ref);

    EXPECT_CLOSE(input, input_ref, s.name << " place input, step " << t);
    EXPECT_CLOSE(sf, sr, s.name << " potential, step " << t);
    EXPECT_CLOSE(vf, vr, s.name << " rates, step " << t);
    if (t % weight_every == 0 || t == steps - 1) EXPECT_CLOSE(w_pb, w_ref, s.name << " W^pb, step " << t);
    active_total += static_cast<long>(active.size());
  }
  // The run must exercise the kernels: cells fire, and Oja moved the binary weights.
  EXPECT_GT(active_total, steps) << s.name;
  EXPECT_GT(((w_pb.array() != 0.0f) && (w_pb.array() != 1.0f)).count(), s.cells) << s.name;
  return ::testing::AssertionSuccess();
}

TEST(KernelEquivalence, PlaceCellsAndOjaSmall) { EXPECT_TRUE(place_lockstep(kSmall, 2000, 100)); }
TEST(KernelEquivalence, PlaceCellsAndOjaMedium) { EXPECT_TRUE(place_lockstep(kMedium, 3000, 100)); }
TEST(KernelEquivalence, PlaceCellsAndOjaLarge) { EXPECT_TRUE(place_lockstep(kLarge, 3000, 100)); }

// ---------------------------------------------------------------- traces, adjacency, preplay, replay

struct AdjacencyRun {
  int steps;
  int compare_every;
  StdpGate gate = StdpGate::trace;
  double trace_floor = 1e-6;
};

::testing::AssertionResult adjacency_lockstep(const PaperScale& s, const AdjacencyRun& run) {
  ModelParams p = scale_params(s);
  p.stdp_gate = run.gate;
  p.trace_floor = run.trace_floor;
  SparseRates rates(s.cells, s.sigma_r + 0.3, 41);
  Adjacency adj(s.cells);
  Eigen::VectorXf uf = Eigen::VectorXf::Zero(s.cells), out;
  std::vector<int> active, traced;
  HeadingArray hd_trace{};
  dense::Tensor w_ref;
  for (auto& m : w_ref) m = dense::Mat::Zero(s.cells, s.cells);
  dense::Vec ur = dense::Vec::Zero(s.cells);
  dense::Headings hd_trace_ref{};
  Rng bumps(43);
  long traced_total = 0, active_total = 0;
  for (int t = 0; t < run.steps; ++t, rates.next()) {
    const Eigen::VectorXf& v = rates.rates();
    const bool bumper = bumps.bernoulli(0.02);
    // Fast: as Agent::perceive does it.
    const HeadingArray hd = head_direction_rates(p, rates.heading(), 0.5);
    for (int k = 0; k < kHeadings; ++k) hd_trace[k] += p.r_m * (hd[k] - hd_trace[k]);
    active_indices(v, active);
    update_place_traces(p, v, active, uf, traced);
    if (!bumper) adjacency_update(p, adj, v, active, uf, traced, p.stdp_gate == StdpGate::trace ? hd_trace : hd);
    // Dense.
    const dense::Vec vr = to_dense(v);
    const dense::Headings hd_ref = dense::hd_rates(p, rates.heading(), 0.5);
    dense::update_hd_trace(p, hd_ref, hd_trace_ref);
    dense::update_place_traces(p, vr, ur);
    if (!bumper) dense::adjacency_update(p, w_ref, vr, ur, p.stdp_gate == StdpGate::trace ? hd_trace_ref : hd_ref);

    EXPECT_CLOSE(uf, ur, s.name << " traces, step " << t);
    // The traced list is exactly the cells with a non-zero trace.
    std::vector<int> nonzero;
    for (int i = 0; i < s.cells; ++i)
      if (uf[i] != 0.0f) nonzero.push_back(i);
    EXPECT_EQ(traced, nonzero) << s.name << " step " << t;
    if (traced != nonzero) return ::testing::AssertionFailure();
    traced_total += static_cast<long>(traced.size());
    active_total += static_cast<long>(active.size());

    if (t % run.compare_every == 0 || t == run.steps - 1) {
      for (int k = 0; k < kHeadings; ++k) {
        EXPECT_CLOSE(adj.w[k], w_ref[k], s.name << " W^pp[" << k << "], step " << t);
        preplay(adj, k, v, active, out);
        EXPECT_CLOSE(out, dense::preplay(w_ref, k, vr), s.name << " preplay " << k << ", step " << t);
      }
    }
  }
  // Realistic sizes: a few cells active, many more traced.
  EXPECT_GT(active_total, run.steps) << s.name;
  EXPECT_GT(traced_total, 5 * active_total) << s.name;

  // Replay from the last state through the learned graph, both norms.
  const Eigen::VectorXf& v_goal = rates.rates();
  const auto replayed = replay_through_graph(p, adj, v_goal);
  const auto replayed_ref = dense::replay_through_graph(p, w_ref, to_dense(v_goal));
  EXPECT_CLOSE(max_over_headings(adj), dense::max_over_headings(w_ref), s.name << " M");
  if (replayed.size() != replayed_ref.size()) return ::testing::AssertionFailure() << "replay length";
  for (std::size_t t = 0; t < replayed.size(); ++t) EXPECT_CLOSE(replayed[t], replayed_ref[t], s.name << " vbar(" << t << ")");
  EXPECT_GT(static_cast<int>((replayed.back().array() > 0).count()), static_cast<int>((v_goal.array() > 0).count()))
      << s.name << ": the replay must spread";
  for (ReplayNorm norm : {ReplayNorm::linf, ReplayNorm::l2}) {
    p.replay_norm = norm;
    const Eigen::VectorXf d = replay_accumulator(p, replayed);
    const dense::Vec d_ref = dense::replay_accumulator(p, replayed_ref);
    EXPECT_CLOSE(d, d_ref, s.name << " accumulator");
    Rng rng(5);
    Eigen::VectorXf w = initial_reward_weights(p, rng);
    dense::Vec w_ref_r = to_dense(w);
    apply_replay(w, d);
    dense::apply_replay(w_ref_r, d_ref);
    EXPECT_CLOSE(w, w_ref_r, s.name << " reward weights after replay");
  }
  return ::testing::AssertionSuccess();
}

TEST(KernelEquivalence, AdjacencySmall) { EXPECT_TRUE(adjacency_lockstep(kSmall, {300, 50})); }
TEST(KernelEquivalence, AdjacencyMedium) { EXPECT_TRUE(adjacency_lockstep(kMedium, {2500, 250})); }
TEST(KernelEquivalence, AdjacencyLarge) { EXPECT_TRUE(adjacency_lockstep(kLarge, {3000, 250})); }
TEST(KernelEquivalence, AdjacencyInstantGateNoFloor) {
  EXPECT_TRUE(adjacency_lockstep(kLarge, {2000, 250, StdpGate::instant, 0.0}));
}

// ---------------------------------------------------------------- the agent against the dense model

// An Agent (fast kernels, its own orchestration) and the dense model driven by the same
// sensations: mapping with Oja and adjacency, goal arrival (goal visit and graph replay),
// then TD, with decisions compared every 10 steps.
::testing::AssertionResult agent_lockstep(const std::vector<PaperScale>& scales, int steps) {
  const ModelParams behaviour;
  Agent agent(behaviour, kBeams, 3);
  std::vector<dense::Scale> ref;
  for (std::size_t i = 0; i < scales.size(); ++i) {
    const ModelParams p = scale_params(scales[i]);
    agent.add_scale({scales[i].name, p}, static_cast<int>(i), 100 + i);
    const AgentScale& sc = agent.scales().back();
    dense::Scale d(p, sc.bvcs.size());
    d.w_pb = sc.weights->w_pb.cast<double>();
    d.reward = sc.weights->reward.cast<double>();
    ref.push_back(std::move(d));
  }
  SmoothScans scans(51);
  Rng rng(53);
  dense::Headings hd_trace_ref{};
  double heading = 0.3;
  const int goal_step = steps / 2;
  int valid_decisions = 0;
  for (int t = 0; t < steps; ++t, scans.next()) {
    heading = wrap_angle(heading + rng.normal(0, 0.2));
    Sensation sense{scans.ranges(), heading, 0.49, rng.bernoulli(0.02), false};
    agent.learning = {.oja = true, .adjacency = true, .td = t > goal_step, .reward = true};
    const dense::Learning learning{.oja = true, .adjacency = true, .td = t > goal_step};
    agent.perceive(sense);
    dense::update_hd_trace(behaviour, dense::hd_rates(behaviour, heading, 0.49), hd_trace_ref);
    for (auto& d : ref) dense::perceive(d, scans.ranges(), learning, hd_trace_ref, sense.bumper, false);
    if (t == goal_step) {
      agent.arrive_at_goal();
      for (auto& d : ref) dense::arrive_at_goal(d);
    }
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const AgentScale& sc = agent.scales()[i];
      EXPECT_CLOSE(sc.activity.bvc, ref[i].bvc, sc.spec.name << " BVC, step " << t);
      EXPECT_CLOSE(sc.activity.v, ref[i].v, sc.spec.name << " rates, step " << t);
      EXPECT_CLOSE(sc.activity.u, ref[i].u, sc.spec.name << " traces, step " << t);
      EXPECT_CLOSE(sc.weights->reward, ref[i].reward, sc.spec.name << " reward weights, step " << t);
      EXPECT_NEAR(sc.activity.reward_rate, ref[i].rate, kTolerance * std::max(std::abs(ref[i].rate), kFloor))
          << sc.spec.name << " reward rate, step " << t;
      if (t % 100 == 0 || t == steps - 1) {
        EXPECT_CLOSE(sc.weights->w_pb, ref[i].w_pb, sc.spec.name << " W^pb, step " << t);
        for (int k = 0; k < kHeadings; ++k)
          EXPECT_CLOSE(sc.weights->adjacency.w[k], ref[i].w_pp[k], sc.spec.name << " W^pp[" << k << "], step " << t);
      }
    }
    if (t % 10 == 0) {
      const Agent::Decision d = agent.evaluate_decision(scans.ranges());
      std::vector<const dense::Scale*> ptrs;
      for (const auto& r : ref) ptrs.push_back(&r);
      const dense::Decision dr = dense::decide(behaviour, ptrs, scans.ranges());
      EXPECT_EQ(d.safe, dr.safe) << "step " << t;
      for (std::size_t i = 0; i < ref.size(); ++i) {
        Eigen::Map<const Eigen::VectorXd> qf(d.q[i].data(), kHeadings), qr(dr.q[i].data(), kHeadings);
        EXPECT_CLOSE(qf, qr, "Q of scale " << i << ", step " << t);
      }
      // Away from the validity threshold the decisions agree.
      bool near_threshold = false;
      for (const auto& q : dr.q)
        near_threshold |= std::abs(*std::max_element(q.begin(), q.end()) - behaviour.validity_threshold) < 1e-4;
      if (!near_threshold) {
        EXPECT_EQ(d.fusion.scale_valid, dr.fusion.valid) << "step " << t;
        if (d.fusion.valid) {
          ++valid_decisions;
          EXPECT_EQ(d.fusion.dominant, dr.fusion.dominant) << "step " << t;
          EXPECT_NEAR(wrap_angle(d.fusion.heading - dr.fusion.heading), 0.0, 1e-4) << "step " << t;
        }
      }
    }
  }
  EXPECT_GT(valid_decisions, 0) << "the reward map never made a decision valid";
  return ::testing::AssertionSuccess();
}

TEST(KernelEquivalence, AgentMediumAndLarge) { EXPECT_TRUE(agent_lockstep({kMedium, kLarge}, 1200)); }
TEST(KernelEquivalence, AgentSmall) { EXPECT_TRUE(agent_lockstep({kSmall}, 200)); }

}  // namespace
}  // namespace msnav::model

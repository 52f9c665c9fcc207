// The fast kernels of src/model (float, active sets, windows) against the dense,
// double-precision reference (dense_reference.h), driven in lockstep over thousands
// of steps at every paper scale. Each implementation keeps and evolves its own state
// (potentials, rates, traces, weights).
//
// Tolerance. "Equal to 1e-5 relative" means, per compared vector or matrix x (fast)
// and r (reference):
//     max_i |x_i - r_i| <= 1e-5 * max(max_i |r_i|, floor)
// i.e. relative to the largest entry of the reference, with floor = 1 for the
// quantities of order one (potentials, rates, traces, weights, Q), and floor = 1e-3
// for the BVC rates (about 0.03 to 0.22 at their peak; computed without cancellation).
//
// What is held to it: every accumulated state (W^pb under Oja, the traces, W^pp, the
// reward weights), each evolving on its own in both implementations over the run; and
// every kernel's output computed by the reference from the fast implementation's
// current state ("one step": BVC, input, potential, rates, Oja, preplay, replay,
// accumulator, Q).
//
// The place layer's potentials and rates are the exception: with global inhibition
// (G_pp sum v) the Euler-stepped layer is chaotic (untrained, it swings between
// hundreds of active cells and none), so two free-running copies part at any
// precision. The reference's potentials and rates therefore start each step from the
// fast ones while its weights stay its own, and its rates are held to the bound the
// weights' drift allows: 1e-5 + 2 |dW^pb|_max |v^b|_1 (float weights drift by about
// 1e-6 of their size over thousands of steps, and a place cell sums 400 of them);
// likewise the free-running preplay, to 1e-5 + |dW^pp[k]|_max |v|_1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>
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
constexpr double kFloor = 1.0;
constexpr double kBvcFloor = 1e-3;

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

// The worst error seen per quantity, as a fraction of its tolerance; printed at the end.
std::map<std::string, double>& worst_errors() {
  static std::map<std::string, double> w;
  return w;
}
struct PrintWorst : ::testing::Environment {
  void TearDown() override {
    for (const auto& [what, frac] : worst_errors()) std::printf("  worst error / tolerance  %-40s %.3g\n", what.c_str(), frac);
  }
};
[[maybe_unused]] const auto* const kPrintWorst = ::testing::AddGlobalTestEnvironment(new PrintWorst);

template <typename F, typename R>
double rel_error(const F& fast, const R& ref, double floor = kFloor) {
  if (fast.rows() != ref.rows() || fast.cols() != ref.cols()) return INFINITY;
  if (ref.size() == 0) return 0.0;
  // Expressions only: no copies of the (up to 8 x 2000 x 2000) operands.
  const double diff = (fast.template cast<double>() - ref.template cast<double>()).cwiseAbs().maxCoeff();
  return diff / std::max(ref.template cast<double>().cwiseAbs().maxCoeff(), floor);
}

// Fails the enclosing AssertionResult function at the first mismatch (one message,
// not thousands); `key` names the quantity in the table of worst errors printed at
// the end (as a fraction of the tolerance it was held to).
#define CHECK_RELATIVE(fast, ref, tol, floor, key, what)                 \
  do {                                                                   \
    const double err_ = rel_error(fast, ref, floor);                     \
    const double tol_ = (tol);                                           \
    double& worst_ = worst_errors()[key];                                \
    worst_ = std::max(worst_, err_ / tol_);                              \
    EXPECT_LE(err_, tol_) << what;                                       \
    if (!(err_ <= tol_)) return ::testing::AssertionFailure() << what;   \
  } while (0)
#define CHECK_CLOSE(fast, ref, key, what) CHECK_RELATIVE(fast, ref, kTolerance, kFloor, key, what)
#define CHECK_CLOSE_FLOOR(fast, ref, floor, key, what) CHECK_RELATIVE(fast, ref, kTolerance, floor, key, what)
// An absolute bound (for rates and predictions, entries at most 1: floor 1 makes the
// relative error an absolute one).
#define CHECK_WITHIN(fast, ref, bound, key, what) \
  CHECK_RELATIVE(fast, ref, (bound) / std::max(1.0, (ref).cwiseAbs().maxCoeff()), kFloor, key, what)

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
    heading_ = wrap_angle(heading_ + rng_.normal(0, 0.1));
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


// ---------------------------------------------------------------- BVCs

::testing::AssertionResult bvc_lockstep(const PaperScale& s, int steps) {
  const ModelParams p = scale_params(s);
  BoundaryVectorCells bvcs(p, kBeams);
  SmoothScans scans(11);
  Eigen::VectorXf fast;
  for (int t = 0; t < steps; ++t, scans.next()) {
    bvcs.rates(scans.ranges(), fast);
    const dense::Vec ref = dense::bvc_rates(p, scans.ranges());
    CHECK_CLOSE_FLOOR(fast, ref, kBvcFloor, std::string("BVC rates ") + s.name, s.name << " BVC rates, step " << t);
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

// The rates' bound under weight drift: 1e-5 plus the drift times |v^b|_1, doubled for
// the lateral inhibition's share.
double rate_drift_bound(const Eigen::MatrixXf& w, const dense::Mat& w_ref, const dense::Vec& bvc) {
  return kTolerance + 2.0 * (w.cast<double>() - w_ref).cwiseAbs().maxCoeff() * bvc.lpNorm<1>();
}

::testing::AssertionResult place_lockstep(const PaperScale& s, int steps, int weight_every) {
  const ModelParams p = scale_params(s);
  BoundaryVectorCells bvcs(p, kBeams);
  Rng rng(21);
  Eigen::MatrixXf w_pb = initial_bvc_weights(p, bvcs.size(), rng);
  Eigen::VectorXf bvc, input, sf = Eigen::VectorXf::Zero(s.cells), vf = Eigen::VectorXf::Zero(s.cells);
  std::vector<int> active;
  dense::Mat w_ref = w_pb.cast<double>();
  SmoothScans scans(31);
  long active_total = 0;
  dense::Mat w_one;
  for (int t = 0; t < steps; ++t, scans.next()) {
    // The fast state before the step.
    w_one = w_pb.cast<double>();
    const dense::Vec s_prev = sf.cast<double>(), v_prev = vf.cast<double>();
    // Fast.
    bvcs.rates(scans.ranges(), bvc);
    place_input(w_pb, bvc, input);
    place_dynamics(p, input, bvc.cast<double>().sum(), sf, vf);
    active_indices(vf, active);
    oja_update(p, w_pb, vf, active, bvc);
    // Dense, one step from the whole fast state.
    const dense::Vec bvc_ref = dense::bvc_rates(p, scans.ranges());
    const dense::Vec input_one = dense::place_input(w_one, bvc_ref);
    dense::Vec s_one = s_prev, v_one = v_prev;
    dense::place_dynamics(p, input_one, bvc_ref, s_one, v_one);
    dense::oja_update(p, w_one, v_one, bvc_ref);
    CHECK_CLOSE_FLOOR(bvc, bvc_ref, kBvcFloor, std::string("BVC rates ") + s.name, s.name << " BVC, step " << t);
    CHECK_CLOSE(input, input_one, std::string("one step: input ") + s.name, s.name << " input, step " << t);
    CHECK_CLOSE(sf, s_one, std::string("one step: potential ") + s.name, s.name << " potential, step " << t);
    CHECK_CLOSE(vf, v_one, std::string("one step: rates ") + s.name, s.name << " rates, step " << t);
    CHECK_CLOSE(w_pb, w_one, std::string("one step: Oja W^pb ") + s.name, s.name << " Oja step, step " << t);
    // Dense with its own weights W^pb, learning from its own rates. The potentials and
    // rates start each step from the fast ones: with global inhibition the place layer
    // is chaotic (untrained, it swings between hundreds of active cells and none), so
    // free-running rates would part at any precision; the weights are what accumulates.
    dense::Vec s_own = s_prev, v_own = v_prev;
    dense::place_dynamics(p, dense::place_input(w_ref, bvc_ref), bvc_ref, s_own, v_own);
    dense::oja_update(p, w_ref, v_own, bvc_ref);
    CHECK_WITHIN(vf, v_own, rate_drift_bound(w_pb, w_ref, bvc_ref), std::string("own W: rates / drift bound ") + s.name,
                 s.name << " rates, step " << t);
    if (t % weight_every == 0 || t == steps - 1)
      CHECK_CLOSE(w_pb, w_ref, std::string("own W: W^pb ") + s.name, s.name << " W^pb, step " << t);
    active_total += static_cast<long>(active.size());
  }
  // The run must exercise the kernels: cells fire, and Oja moved the binary weights.
  EXPECT_GT(active_total, steps) << s.name;
  EXPECT_GT(((w_pb.array() != 0.0f) && (w_pb.array() != 1.0f)).count(), s.cells) << s.name;
  std::printf("  %s: %.1f active place cells per step\n", s.name, static_cast<double>(active_total) / steps);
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
  double field_width = 0.0;  // m; 0: 0.5 + sigma_r / 4, which gives the real state's 4-12 active cells
};

// Copies into existing storage: no reallocation of the 8 n^2 doubles per call.
void assign(dense::Tensor& t, const Adjacency& adj) {
  for (int k = 0; k < kHeadings; ++k) t[k] = adj.slice(k).cast<double>();
}

// Both implementations see the same rates (moving sparse fields) and headings; each
// keeps its own traces, head-direction trace and W^pp.
::testing::AssertionResult adjacency_lockstep(const PaperScale& s, const AdjacencyRun& run) {
  ModelParams p = scale_params(s);
  p.stdp_gate = run.gate;
  p.trace_floor = run.trace_floor;
  SparseRates rates(s.cells, run.field_width > 0 ? run.field_width : 0.5 + 0.25 * s.sigma_r, 41);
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
  dense::Tensor w_one;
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
    const dense::Vec vr = v.cast<double>();
    const dense::Headings hd_ref = dense::hd_rates(p, rates.heading(), 0.5);
    dense::update_hd_trace(p, hd_ref, hd_trace_ref);
    dense::update_place_traces(p, vr, ur);
    if (!bumper) dense::adjacency_update(p, w_ref, vr, ur, p.stdp_gate == StdpGate::trace ? hd_trace_ref : hd_ref);

    CHECK_CLOSE(uf, ur, std::string("own state: traces ") + s.name, s.name << " traces, step " << t);
    // The traced list is exactly the cells with a non-zero trace.
    std::vector<int> nonzero;
    for (int i = 0; i < s.cells; ++i)
      if (uf[i] != 0.0f) nonzero.push_back(i);
    EXPECT_EQ(traced, nonzero) << s.name << " step " << t;
    if (traced != nonzero) return ::testing::AssertionFailure();
    traced_total += static_cast<long>(traced.size());
    active_total += static_cast<long>(active.size());

    if (t % run.compare_every == 0 || t == run.steps - 1) {
      assign(w_one, adj);
      for (int k = 0; k < kHeadings; ++k) {
        CHECK_CLOSE(adj.slice(k), w_ref[k], std::string("own state: W^pp ") + s.name, s.name << " W^pp[" << k << "], step " << t);
        preplay(adj, k, v, active, out);
        // A float sum of m terms is off by at most m 2^-24 times the sum of their
        // magnitudes: the bound depends on the weights, not on the build's SIMD width.
        const double magnitudes = (w_one[k].cwiseAbs() * vr.cwiseAbs()).maxCoeff();
        const double rounding = kTolerance + static_cast<double>(active.size() + 2) * std::ldexp(1.0, -24) * magnitudes;
        CHECK_WITHIN(out, dense::preplay(w_one, k, vr), rounding, std::string("one step: preplay ") + s.name,
                     s.name << " preplay " << k << ", step " << t);
        // On its own W^pp: |d vhat| <= |dW|_max |v|_1 (tanh and max(0, .) are 1-Lipschitz).
        const double bound = kTolerance + (w_one[k] - w_ref[k]).cwiseAbs().maxCoeff() * vr.lpNorm<1>();
        CHECK_WITHIN(out, dense::preplay(w_ref, k, vr), bound, std::string("own state: preplay / drift bound ") + s.name,
                     s.name << " preplay " << k << ", step " << t);
      }
    }
  }
  // Realistic sizes: a few cells active, more traced.
  EXPECT_GT(active_total, run.steps) << s.name;
  EXPECT_GT(traced_total, 2 * active_total) << s.name;
  std::printf("  %s: %.1f active, %.1f traced cells per step\n", s.name, static_cast<double>(active_total) / run.steps,
              static_cast<double>(traced_total) / run.steps);

  // Replay from the last state through the learned graph (one step: the reference
  // replays through the fast W^pp), then the accumulator with both norms and the update.
  const Eigen::VectorXf& v_goal = rates.rates();
  assign(w_one, adj);
  const auto replayed = replay_through_graph(p, adj, v_goal);
  const auto replayed_ref = dense::replay_through_graph(p, w_one, v_goal.cast<double>());
  CHECK_CLOSE(max_over_headings(adj), dense::max_over_headings(w_one), std::string("one step: M ") + s.name, s.name << " M");
  if (replayed.size() != replayed_ref.size()) return ::testing::AssertionFailure() << "replay length";
  for (std::size_t t = 0; t < replayed.size(); ++t)
    CHECK_CLOSE(replayed[t], replayed_ref[t], std::string("one step: replay vbar ") + s.name, s.name << " vbar(" << t << ")");
  EXPECT_GT(static_cast<int>((replayed.back().array() > 0).count()), static_cast<int>((v_goal.array() > 0).count()))
      << s.name << ": the replay must spread";
  std::vector<dense::Vec> replayed_fast;
  for (const auto& x : replayed) replayed_fast.push_back(x.cast<double>());
  for (ReplayNorm norm : {ReplayNorm::linf, ReplayNorm::l2}) {
    p.replay_norm = norm;
    const Eigen::VectorXf d = replay_accumulator(p, replayed);
    const dense::Vec d_ref = dense::replay_accumulator(p, replayed_fast);
    CHECK_CLOSE(d, d_ref, std::string("one step: replay accumulator ") + s.name, s.name << " accumulator");
    Rng rng(5);
    Eigen::VectorXf w = initial_reward_weights(p, rng);
    dense::Vec w_r = w.cast<double>();
    apply_replay(w, d);
    dense::apply_replay(w_r, d.cast<double>());
    CHECK_CLOSE(w, w_r, std::string("one step: apply_replay ") + s.name, s.name << " reward weights after replay");
  }
  return ::testing::AssertionSuccess();
}

TEST(KernelEquivalence, AdjacencySmall) { EXPECT_TRUE(adjacency_lockstep(kSmall, {300, 50})); }
TEST(KernelEquivalence, AdjacencyMedium) { EXPECT_TRUE(adjacency_lockstep(kMedium, {2500, 250})); }
TEST(KernelEquivalence, AdjacencyLarge) { EXPECT_TRUE(adjacency_lockstep(kLarge, {3000, 250})); }
// The other gate, no trace floor, and wide fields (about 50 of 250 cells active).
TEST(KernelEquivalence, AdjacencyInstantGateNoFloorWideFields) {
  EXPECT_TRUE(adjacency_lockstep(kLarge, {2000, 250, StdpGate::instant, 0.0, 4.3}));
}

// ---------------------------------------------------------------- the agent against the dense model

// The agent's scale as dense state, into existing storage.
void assign(dense::Scale& d, const AgentScale& sc) {
  d.p = sc.spec.params;
  d.w_pb = sc.weights->w_pb.cast<double>();
  assign(d.w_pp, sc.weights->adjacency);
  d.reward = sc.weights->reward.cast<double>();
  d.v = sc.activity.v.cast<double>();
}

// An Agent (fast kernels, its own orchestration) and the dense model, driven by the
// same sensations: mapping with Oja and adjacency (bumper pressed now and then), goal
// arrival half way (goal visit and graph replay), then TD as well; decisions compared
// every 10 steps.
::testing::AssertionResult agent_lockstep(const std::vector<PaperScale>& scales, int steps, bool require_valid_decisions,
                                          TdPrediction td = ModelParams{}.td_prediction) {
  const ModelParams behaviour;
  Agent agent(behaviour, kBeams, 3);
  std::vector<dense::Scale> ref;
  for (std::size_t i = 0; i < scales.size(); ++i) {
    ModelParams p = scale_params(scales[i]);
    p.td_prediction = td;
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
  std::vector<dense::Scale> same(ref.size());
  for (int t = 0; t < steps; ++t, scans.next()) {
    heading = wrap_angle(heading + rng.normal(0, 0.2));
    Sensation sense{scans.ranges(), heading, 0.49, rng.bernoulli(0.02), false};
    agent.learning = {.oja = true, .adjacency = true, .td = t > goal_step, .reward = true};
    const dense::Learning learning{.oja = true, .adjacency = true, .td = t > goal_step};
    // The dense potentials and rates start from the agent's (see place_lockstep).
    for (std::size_t i = 0; i < ref.size(); ++i) {
      ref[i].s = agent.scales()[i].activity.s.cast<double>();
      ref[i].v = agent.scales()[i].activity.v.cast<double>();
    }
    agent.perceive(sense);
    dense::update_hd_trace(behaviour, dense::hd_rates(behaviour, heading, 0.49), hd_trace_ref);
    for (auto& d : ref) dense::perceive(d, scans.ranges(), learning, hd_trace_ref, sense.bumper, false);
    if (t == goal_step) {
      agent.arrive_at_goal();
      for (auto& d : ref) dense::arrive_at_goal(d);
    }
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const AgentScale& sc = agent.scales()[i];
      const std::string& name = sc.spec.name;
      CHECK_CLOSE_FLOOR(sc.activity.bvc, ref[i].bvc, kBvcFloor, "agent: BVC " + name, name << " BVC, step " << t);
      CHECK_CLOSE(sc.activity.u, ref[i].u, "agent: traces " + name, name << " traces, step " << t);
      CHECK_CLOSE(sc.weights->reward, ref[i].reward, "agent: reward w " + name, name << " reward weights, step " << t);
      if (t % 100 == 0 || t == steps - 1) {
        const double bound = rate_drift_bound(sc.weights->w_pb, ref[i].w_pb, ref[i].bvc);
        CHECK_WITHIN(sc.activity.v, ref[i].v, bound, "agent: rates / drift bound " + name, name << " rates, step " << t);
        CHECK_CLOSE(sc.weights->w_pb, ref[i].w_pb, "agent: W^pb " + name, name << " W^pb, step " << t);
        for (int k = 0; k < kHeadings; ++k)
          CHECK_CLOSE(sc.weights->adjacency.slice(k), ref[i].w_pp[k], "agent: W^pp " + name, name << " W^pp[" << k << "], step " << t);
      }
    }
    if (t % 10 == 0) {
      // One step: the reference decides on the agent's own state.
      const Agent::Decision d = agent.evaluate_decision(scans.ranges());
      for (std::size_t i = 0; i < ref.size(); ++i) assign(same[i], agent.scales()[i]);
      std::vector<const dense::Scale*> ptrs;
      for (const auto& r : same) ptrs.push_back(&r);
      const dense::Decision dr = dense::decide(behaviour, ptrs, scans.ranges());
      EXPECT_EQ(d.safe, dr.safe) << "step " << t;
      for (std::size_t i = 0; i < ref.size(); ++i) {
        Eigen::Map<const Eigen::VectorXd> qf(d.q[i].data(), kHeadings), qr(dr.q[i].data(), kHeadings);
        CHECK_CLOSE(qf, qr, "one step: Q " + agent.scales()[i].spec.name, "Q of scale " << i << ", step " << t);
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
  if (require_valid_decisions) {
    EXPECT_GT(valid_decisions, 0) << "the reward map never made a decision valid";
  }
  return ::testing::AssertionSuccess();
}

TEST(KernelEquivalence, AgentMediumAndLarge) { EXPECT_TRUE(agent_lockstep({kMedium, kLarge}, 1200, true)); }
TEST(KernelEquivalence, AgentSmall) { EXPECT_TRUE(agent_lockstep({kSmall}, 150, false)); }
TEST(KernelEquivalence, AgentMediumAndLargeLiteralTd) {
  EXPECT_TRUE(agent_lockstep({kMedium, kLarge}, 1200, true, TdPrediction::raw));
}

}  // namespace
}  // namespace msnav::model

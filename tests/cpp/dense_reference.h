#pragma once
// A plain, dense, double-precision implementation of the model's equations, written
// straight from docs/model.md's equations: no active sets, no windows, no cut-offs,
// no recurrences. It is what the fast kernels in src/model are checked against, and
// it lives only in the tests (and the benchmarks, for the fast/dense ratio).
#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "model/params.h"

namespace msnav::dense {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;
constexpr int kHeadings = 8;
using Headings = std::array<double, kHeadings>;
using Tensor = std::array<Mat, kHeadings>;  // w[k](i, j): from cell j to cell i

// theta_k = 45 deg * k.
double basis_heading(int k);
// Maps an angle to [-pi, pi] (std::remainder: independent of the model's wrap_angle).
double wrap(double a);
// N(x; s) = exp(-x^2 / (2 s^2)) / (sqrt(2 pi) s).
double normal_pdf(double x, double s);

// Head direction: cos(theta - theta_k), times the speed for the `velocity` variant.
Headings hd_rates(const model::ModelParams& p, double heading, double speed);

// BVCs: BVC (k, m) at index k * bvc_distances + m, d_m = m * max / (n_d - 1),
// phi_k = theta_k; every beam j (at 2 pi j / beams) summed for every cell.
double bvc_preferred_distance(const model::ModelParams& p, int m);
Vec bvc_rates(const model::ModelParams& p, std::span<const double> ranges);

// Place cells: input = W^pb v^b (full matrix-vector product).
Vec place_input(const Mat& w_pb, const Vec& v_bvc);
// s <- s + r_p (-s + input - G_pb sum v^b - G_pp sum v^p); v = tanh(max(0, psi s)).
// `v` holds the previous rates on entry.
void place_dynamics(const model::ModelParams& p, const Vec& input, const Vec& v_bvc, Vec& s, Vec& v);
// W_ij <- W_ij + r_w v_i (v^b_j - v_i W_ij / alpha_pb), every i and j.
void oja_update(const model::ModelParams& p, Mat& w_pb, const Vec& v, const Vec& v_bvc);

// U <- U + r_m (v - U) for every cell, then U < trace_floor -> 0.
void update_place_traces(const model::ModelParams& p, const Vec& v, Vec& u);
// U^h <- U^h + r_m (v^h - U^h).
void update_hd_trace(const model::ModelParams& p, const Headings& hd, Headings& u_h);
// W[k][i][j] <- W[k][i][j] + r_pp g_k (v_i U_j - v_j U_i), every k, i, j.
void adjacency_update(const model::ModelParams& p, Tensor& w, const Vec& v, const Vec& u, const Headings& gate);
// Preplay: vhat = tanh(max(0, W[k] v - v)) (full matrix-vector product).
Vec preplay(const Tensor& w, int k, const Vec& v);
// M[i][j] = max_k W[k][i][j].
Mat max_over_headings(const Tensor& w);

// Reward cells.
double reward_rate(const model::ModelParams& p, const Vec& w, const Vec& v);
void goal_visit(const model::ModelParams& p, Vec& w, const Vec& v);
std::vector<Vec> replay_through_graph(const model::ModelParams& p, const Tensor& w, const Vec& v_goal);
Vec replay_accumulator(const model::ModelParams& p, const std::vector<Vec>& replayed);
void apply_replay(Vec& w, const Vec& accumulator);
double td_update(const model::ModelParams& p, Vec& w, const Vec& v, const Vec& v_next, bool reached_goal);

// The obstacle mask: a heading is safe when no beam within half the sector of it is
// closer than d_safe (every beam tested by its angle).
std::array<bool, kHeadings> obstacle_mask(const model::ModelParams& p, std::span<const double> ranges);

// Validity, normalisation, variation, alpha and fusion, the formulas as written (the heading is atan2 of the sums even
// when they vanish; the model's `fuse` then reports no valid decision).
struct Fusion {
  std::vector<bool> valid;
  std::vector<Headings> qn;
  std::vector<double> variation, alpha;
  Headings fused{};
  double heading = 0.0;
  int dominant = -1;
};
Fusion fuse(const model::ModelParams& p, const std::vector<Headings>& q);

// One scale's whole state, as the agent holds it.
struct Scale {
  model::ModelParams p;
  Mat w_pb;
  Tensor w_pp;
  Vec reward;
  Vec bvc, input, s, v, u, v_prev;
  bool has_prev = false;
  double rate = 0.0;  // reward rate of v
  Scale() = default;
  Scale(const model::ModelParams& params, int n_bvc);
};

// BVC rates, input, `euler_steps` Euler steps, reward rate.
void evaluate(Scale& sc, std::span<const double> ranges, int euler_steps = 1);

struct Learning {
  bool oja = false, adjacency = false, td = false;
};
// The agent's per-scale counted step (Agent::perceive): evaluate, Oja, traces,
// adjacency unless the bumper is pressed, TD. `gate` is the STDP gate of this step.
void perceive(Scale& sc, std::span<const double> ranges, const Learning& learning, const Headings& gate, bool bumper,
              bool at_goal);
// Goal visit and graph replay (the default replay).
void arrive_at_goal(Scale& sc);

// The exploitation decision (preplay, mask, fusion) over several scales.
struct Decision {
  std::array<bool, kHeadings> safe{};
  std::vector<Headings> q;
  Fusion fusion;
};
Decision decide(const model::ModelParams& behaviour, const std::vector<const Scale*>& scales,
                std::span<const double> ranges);

}  // namespace msnav::dense

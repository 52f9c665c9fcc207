#include "dense_reference.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace msnav::dense {

namespace {
constexpr double kPi = std::numbers::pi;
double rad(double deg) { return deg * kPi / 180.0; }
}  // namespace

double basis_heading(int k) { return k * (2.0 * kPi / kHeadings); }
double wrap(double a) { return std::remainder(a, 2.0 * kPi); }
double normal_pdf(double x, double s) { return std::exp(-x * x / (2.0 * s * s)) / (std::sqrt(2.0 * kPi) * s); }

Headings hd_rates(const model::ModelParams& p, double heading, double speed) {
  Headings v{};
  for (int k = 0; k < kHeadings; ++k) {
    const double unit = std::cos(heading - basis_heading(k));
    v[k] = p.hd_rate == model::HdRate::velocity ? speed * unit : unit;
  }
  return v;
}

double bvc_preferred_distance(const model::ModelParams& p, int m) {
  return p.bvc_max_distance * m / (p.bvc_distances - 1);
}

Vec bvc_rates(const model::ModelParams& p, std::span<const double> ranges) {
  const int beams = static_cast<int>(ranges.size());
  const int n_d = p.bvc_distances;
  const int n_bvc = kHeadings * n_d;
  const double sigma_theta = rad(p.sigma_theta_deg);
  // Both factors tabulated once per call; then every (beam, cell) pair is summed.
  Mat angular(beams, kHeadings), radial(beams, n_d);
  for (int j = 0; j < beams; ++j) {
    const double a = 2.0 * kPi * j / beams;
    for (int k = 0; k < kHeadings; ++k) angular(j, k) = normal_pdf(wrap(a - basis_heading(k)), sigma_theta);
    for (int m = 0; m < n_d; ++m) radial(j, m) = normal_pdf(ranges[j] - bvc_preferred_distance(p, m), p.sigma_r);
  }
  Vec out = Vec::Zero(n_bvc);
  for (int k = 0; k < kHeadings; ++k) {
    for (int m = 0; m < n_d; ++m) {
      double sum = 0.0;
      for (int j = 0; j < beams; ++j) sum += radial(j, m) * angular(j, k);
      out[k * n_d + m] = sum / n_bvc;
    }
  }
  return out;
}

Vec place_input(const Mat& w_pb, const Vec& v_bvc) { return w_pb * v_bvc; }

void place_dynamics(const model::ModelParams& p, const Vec& input, const Vec& v_bvc, Vec& s, Vec& v) {
  const double inhibition = p.g_pb * v_bvc.sum() + p.g_pp * v.sum();
  for (int i = 0; i < s.size(); ++i) s[i] += p.r_p * (-s[i] + input[i] - inhibition);
  for (int i = 0; i < s.size(); ++i) v[i] = std::tanh(std::max(0.0, p.psi * s[i]));
}

void oja_update(const model::ModelParams& p, Mat& w_pb, const Vec& v, const Vec& v_bvc) {
  for (int j = 0; j < w_pb.cols(); ++j)
    for (int i = 0; i < w_pb.rows(); ++i)
      w_pb(i, j) += p.r_w * v[i] * (v_bvc[j] - v[i] * w_pb(i, j) / p.alpha_pb);
}

void update_place_traces(const model::ModelParams& p, const Vec& v, Vec& u) {
  for (int i = 0; i < u.size(); ++i) {
    u[i] += p.r_m * (v[i] - u[i]);
    if (u[i] < p.trace_floor) u[i] = 0.0;
  }
}

void update_hd_trace(const model::ModelParams& p, const Headings& hd, Headings& u_h) {
  for (int k = 0; k < kHeadings; ++k) u_h[k] += p.r_m * (hd[k] - u_h[k]);
}

void adjacency_update(const model::ModelParams& p, Tensor& w, const Vec& v, const Vec& u, const Headings& gate) {
  const int n = static_cast<int>(v.size());
  for (int k = 0; k < kHeadings; ++k) {
    const double g = p.r_pp * gate[k];
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) w[k](i, j) += g * (v[i] * u[j] - v[j] * u[i]);
  }
}

Vec preplay(const Tensor& w, int k, const Vec& v) {
  const Vec x = w[k] * v - v;
  return x.array().max(0.0).tanh().matrix();
}

Mat max_over_headings(const Tensor& w) {
  Mat m = w[0];
  for (int k = 1; k < kHeadings; ++k) m = m.cwiseMax(w[k]);
  return m;
}

namespace {
double activation(const model::ModelParams& p, const Vec& w, const Vec& v) {
  return w.dot(v) / std::max(v.lpNorm<1>(), p.reward_epsilon);
}
}  // namespace

double reward_rate(const model::ModelParams& p, const Vec& w, const Vec& v) {
  return std::min(std::max(activation(p, w, v), 0.0), p.reward_clamp);
}

void goal_visit(const model::ModelParams& p, Vec& w, const Vec& v) { w += p.goal_visit_rate * v; }

std::vector<Vec> replay_through_graph(const model::ModelParams& p, const Tensor& w, const Vec& v_goal) {
  const Mat m = max_over_headings(w);
  std::vector<Vec> out;
  Vec vbar = v_goal;
  for (int t = 0; t < p.replay_steps; ++t) {
    out.push_back(vbar);
    const Vec x = m * vbar + vbar;
    vbar = x.array().max(0.0).tanh().matrix();
  }
  return out;
}

Vec replay_accumulator(const model::ModelParams& p, const std::vector<Vec>& replayed) {
  Vec d = Vec::Zero(replayed.empty() ? 0 : replayed[0].size());
  for (std::size_t t = 0; t < replayed.size(); ++t) {
    const Vec& vb = replayed[t];
    const double norm = p.replay_norm == model::ReplayNorm::linf ? vb.lpNorm<Eigen::Infinity>() : vb.norm();
    if (norm == 0.0) continue;  // a silent replay step adds nothing (0 / 0)
    d += std::exp(-static_cast<double>(t) / p.replay_tau) * vb / norm;
  }
  return d;
}

void apply_replay(Vec& w, const Vec& accumulator) {
  const double peak = accumulator.lpNorm<Eigen::Infinity>();
  if (peak > 0.0) w += accumulator / peak;
}

double td_update(const model::ModelParams& p, Vec& w, const Vec& v, const Vec& v_next, bool reached_goal) {
  const double r_next = reached_goal ? 1.0 : reward_rate(p, w, v_next);
  const double predicted = p.td_prediction == model::TdPrediction::raw ? w.dot(v) : activation(p, w, v);
  const double delta = r_next - predicted;
  w += p.td_rate * delta * v;
  return delta;
}

std::array<bool, kHeadings> obstacle_mask(const model::ModelParams& p, std::span<const double> ranges) {
  const int beams = static_cast<int>(ranges.size());
  const double half = 0.5 * rad(p.obstacle_sector_deg);
  std::array<bool, kHeadings> safe{};
  for (int k = 0; k < kHeadings; ++k) {
    double nearest = INFINITY;
    for (int j = 0; j < beams; ++j)
      if (std::abs(wrap(2.0 * kPi * j / beams - basis_heading(k))) <= half + 1e-9) nearest = std::min(nearest, ranges[j]);
    safe[k] = !(nearest < p.d_safe);
  }
  return safe;
}

Fusion fuse(const model::ModelParams& p, const std::vector<Headings>& q) {
  const std::size_t n = q.size();
  Fusion f;
  f.valid.assign(n, false);
  f.qn.assign(n, Headings{});
  f.variation.assign(n, 0.0);
  f.alpha.assign(n, 0.0);
  double total = 0.0;
  for (std::size_t s = 0; s < n; ++s) {
    double peak = q[s][0];
    for (double x : q[s]) peak = std::max(peak, x);
    if (peak < p.validity_threshold) continue;
    f.valid[s] = true;
    for (int k = 0; k < kHeadings; ++k) f.qn[s][k] = q[s][k] / (peak + 1e-6);
    for (int k = 0; k <= 6; ++k) f.variation[s] += std::abs(f.qn[s][k + 1] - f.qn[s][k]);
    total += f.variation[s];
  }
  for (std::size_t s = 0; s < n; ++s) {
    if (!f.valid[s]) continue;
    f.alpha[s] = f.variation[s] / (total + 1e-6);
    for (int k = 0; k < kHeadings; ++k) f.fused[k] += f.alpha[s] * f.qn[s][k];
    if (f.dominant < 0 || f.alpha[s] > f.alpha[f.dominant]) f.dominant = static_cast<int>(s);
  }
  double sx = 0.0, sy = 0.0;
  for (int k = 0; k < kHeadings; ++k) {
    sx += f.fused[k] * std::cos(basis_heading(k));
    sy += f.fused[k] * std::sin(basis_heading(k));
  }
  f.heading = std::atan2(sy, sx);
  return f;
}

Scale::Scale(const model::ModelParams& params, int n_bvc)
    : p(params),
      w_pb(Mat::Zero(params.place_cells, n_bvc)),
      reward(Vec::Zero(params.place_cells)),
      bvc(Vec::Zero(n_bvc)),
      input(Vec::Zero(params.place_cells)),
      s(Vec::Zero(params.place_cells)),
      v(Vec::Zero(params.place_cells)),
      u(Vec::Zero(params.place_cells)),
      v_prev(Vec::Zero(params.place_cells)) {
  for (Mat& m : w_pp) m = Mat::Zero(params.place_cells, params.place_cells);
}

void evaluate(Scale& sc, std::span<const double> ranges, int euler_steps) {
  sc.bvc = bvc_rates(sc.p, ranges);
  sc.input = place_input(sc.w_pb, sc.bvc);
  for (int t = 0; t < euler_steps; ++t) place_dynamics(sc.p, sc.input, sc.bvc, sc.s, sc.v);
  sc.rate = reward_rate(sc.p, sc.reward, sc.v);
}

void perceive(Scale& sc, std::span<const double> ranges, const Learning& learning, const Headings& gate, bool bumper,
              bool at_goal) {
  sc.v_prev = sc.v;
  evaluate(sc, ranges, 1);
  if (learning.oja) oja_update(sc.p, sc.w_pb, sc.v, sc.bvc);
  if (learning.adjacency) {
    update_place_traces(sc.p, sc.v, sc.u);
    if (!bumper) adjacency_update(sc.p, sc.w_pp, sc.v, sc.u, gate);
  }
  if (learning.td && sc.has_prev) {
    td_update(sc.p, sc.reward, sc.v_prev, sc.v, at_goal);
    sc.rate = reward_rate(sc.p, sc.reward, sc.v);
  }
  sc.has_prev = true;
}

void arrive_at_goal(Scale& sc) {
  goal_visit(sc.p, sc.reward, sc.v);
  apply_replay(sc.reward, replay_accumulator(sc.p, replay_through_graph(sc.p, sc.w_pp, sc.v)));
}

Decision decide(const model::ModelParams& behaviour, const std::vector<const Scale*>& scales,
                std::span<const double> ranges) {
  Decision d;
  d.safe = obstacle_mask(behaviour, ranges);
  for (const Scale* sc : scales) {
    Headings q{};
    for (int k = 0; k < kHeadings; ++k) q[k] = d.safe[k] ? reward_rate(sc->p, sc->reward, preplay(sc->w_pp, k, sc->v)) : 0.0;
    d.q.push_back(q);
  }
  d.fusion = fuse(behaviour, d.q);
  return d;
}

}  // namespace msnav::dense

#include "model/reward_cells.h"

#include <algorithm>
#include <cmath>

namespace msnav::model {

Eigen::VectorXf initial_reward_weights(const ModelParams& p, Rng& rng) {
  Eigen::VectorXf w(p.place_cells);
  for (int i = 0; i < w.size(); ++i) w[i] = static_cast<float>(rng.normal() * p.reward_init_sigma);
  return w;
}

double activation(const ModelParams& p, const Eigen::VectorXf& w, const Eigen::VectorXf& v) {
  const double l1 = v.cwiseAbs().cast<double>().sum();
  return static_cast<double>(w.dot(v)) / std::max(l1, p.reward_epsilon);
}

double reward_rate(const ModelParams& p, const Eigen::VectorXf& w, const Eigen::VectorXf& v) {
  return std::clamp(activation(p, w, v), 0.0, p.reward_clamp);
}

void goal_visit(const ModelParams& p, Eigen::VectorXf& w, const Eigen::VectorXf& v) {
  w += static_cast<float>(p.goal_visit_rate) * v;
}

std::vector<Eigen::VectorXf> replay_through_graph(const ModelParams& p, const Adjacency& adj, const Eigen::VectorXf& v_goal) {
  const Eigen::MatrixXf m = max_over_headings(adj);
  std::vector<Eigen::VectorXf> out;
  out.reserve(p.replay_steps);
  Eigen::VectorXf vbar = v_goal;
  for (int t = 0; t < p.replay_steps; ++t) {
    out.push_back(vbar);
    Eigen::VectorXf next = m * vbar + vbar;
    vbar = next.array().max(0.0f).tanh().matrix();
  }
  return out;
}

Eigen::VectorXf replay_accumulator(const ModelParams& p, const std::vector<Eigen::VectorXf>& replayed) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(replayed.empty() ? 0 : replayed[0].size());
  for (std::size_t t = 0; t < replayed.size(); ++t) {
    const Eigen::VectorXd vb = replayed[t].cast<double>();
    const double norm = p.replay_norm == ReplayNorm::linf ? vb.cwiseAbs().maxCoeff() : vb.norm();
    if (norm <= 0.0) continue;
    d += std::exp(-static_cast<double>(t) / p.replay_tau) / norm * vb;
  }
  return d.cast<float>();
}

void apply_replay(Eigen::VectorXf& w, const Eigen::VectorXf& accumulator) {
  const float peak = accumulator.size() ? accumulator.cwiseAbs().maxCoeff() : 0.0f;
  if (peak > 0.0f) w += accumulator / peak;
}

double td_update(const ModelParams& p, Eigen::VectorXf& w, const Eigen::VectorXf& v, const Eigen::VectorXf& v_next,
                 bool reached_goal) {
  const double r_next = reached_goal ? 1.0 : reward_rate(p, w, v_next);
  // The default predicts with the normalised activation a(v) that R_next is measured
  // in; `raw` is the paper's literal w . v (docs/model-notes.md).
  const double predicted = p.td_prediction == TdPrediction::raw ? static_cast<double>(w.dot(v)) : activation(p, w, v);
  const double delta = r_next - predicted;
  w += static_cast<float>(p.td_rate * delta) * v;
  return delta;
}

}  // namespace msnav::model

#pragma once
// The reward cell of one scale: its activation, the goal-visit update, replay and
// TD refinement (docs/model.md, Reward cells).
#include <Eigen/Core>
#include <vector>

#include "common/rng.h"
#include "model/adjacency.h"
#include "model/params.h"

namespace msnav::model {

Eigen::VectorXf initial_reward_weights(const ModelParams& p, Rng& rng);

// a(v) = (w . v) / max(|v|_1, epsilon), the reward cell's activation.
double activation(const ModelParams& p, const Eigen::VectorXf& w, const Eigen::VectorXf& v);
// a(v) clamped to [0, reward_clamp].
double reward_rate(const ModelParams& p, const Eigen::VectorXf& w, const Eigen::VectorXf& v);

// w += goal_visit_rate * v.
void goal_visit(const ModelParams& p, Eigen::VectorXf& w, const Eigen::VectorXf& v);

// The `graph` replay: vbar(0) = v_goal, vbar(t+1) = tanh(max(0, M vbar(t) + vbar(t))).
std::vector<Eigen::VectorXf> replay_through_graph(const ModelParams& p, const Adjacency& adj, const Eigen::VectorXf& v_goal);

// D = sum_t exp(-t / tau_r) vbar(t) / norm(vbar(t)); silent vbar(t) add nothing.
Eigen::VectorXf replay_accumulator(const ModelParams& p, const std::vector<Eigen::VectorXf>& replayed);

// w += D / max_i |D_i|.
void apply_replay(Eigen::VectorXf& w, const Eigen::VectorXf& accumulator);

// delta = R_next - w . v; w += td_rate * delta * v, with R_next = 1 at the goal else a(v_next).
double td_update(const ModelParams& p, Eigen::VectorXf& w, const Eigen::VectorXf& v, const Eigen::VectorXf& v_next,
                 bool reached_goal);

}  // namespace msnav::model

#include "model/scale.h"

#include "model/place_cells.h"
#include "model/reward_cells.h"

namespace msnav::model {

ScaleWeights initial_scale_weights(const ModelParams& p, int n_bvc, Rng& rng) {
  ScaleWeights w;
  w.w_pb = initial_bvc_weights(p, n_bvc, rng);
  w.adjacency = Adjacency(p.place_cells);
  w.reward = initial_reward_weights(p, rng);
  w.reward_lasting = w.reward;
  return w;
}

ScaleActivity::ScaleActivity(int n_place, int n_bvc)
    : bvc(Eigen::VectorXf::Zero(n_bvc)),
      input(Eigen::VectorXf::Zero(n_place)),
      s(Eigen::VectorXf::Zero(n_place)),
      v(Eigen::VectorXf::Zero(n_place)),
      u(Eigen::VectorXf::Zero(n_place)),
      v_prev(Eigen::VectorXf::Zero(n_place)),
      v_decision(Eigen::VectorXf::Zero(n_place)) {}

void evaluate(const ModelParams& p, const BoundaryVectorCells& bvcs, const ScaleWeights& w,
              std::span<const double> ranges, int euler_steps, ScaleActivity& a) {
  bvcs.rates(ranges, a.bvc);
  place_input(w.w_pb, a.bvc, a.input);
  const double bvc_sum = a.bvc.cast<double>().sum();
  for (int i = 0; i < euler_steps; ++i) place_dynamics(p, a.input, bvc_sum, a.s, a.v);
  active_indices(a.v, a.active);
  a.reward_rate = reward_rate(p, w.reward, a.v);
}

}  // namespace msnav::model

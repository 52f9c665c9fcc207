#include "model/place_cells.h"

#include <cmath>

namespace msnav::model {

void active_indices(const Eigen::VectorXf& v, std::vector<int>& out) {
  out.clear();
  for (int i = 0; i < v.size(); ++i)
    if (v[i] > 0.0f) out.push_back(i);
}

Eigen::MatrixXf initial_bvc_weights(const ModelParams& p, int n_bvc, Rng& rng) {
  Eigen::MatrixXf w(p.place_cells, n_bvc);
  for (int j = 0; j < n_bvc; ++j)
    for (int i = 0; i < p.place_cells; ++i) w(i, j) = rng.bernoulli(p.pb_density) ? 1.0f : 0.0f;
  return w;
}

void place_input(const Eigen::MatrixXf& w_pb, const Eigen::VectorXf& v_bvc, Eigen::VectorXf& input) {
  input.setZero(w_pb.rows());
  for (int j = 0; j < v_bvc.size(); ++j) {
    if (v_bvc[j] != 0.0f) input.noalias() += v_bvc[j] * w_pb.col(j);
  }
}

void place_dynamics(const ModelParams& p, const Eigen::VectorXf& input, double bvc_sum, Eigen::VectorXf& s,
                    Eigen::VectorXf& v) {
  const float inhibition = static_cast<float>(p.g_pb * bvc_sum + p.g_pp * static_cast<double>(v.sum()));
  const float rp = static_cast<float>(p.r_p);
  const float psi = static_cast<float>(p.psi);
  s.array() += rp * (-s.array() + input.array() - inhibition);
  v = (psi * s.array()).max(0.0f).tanh().matrix();
}

void oja_update(const ModelParams& p, Eigen::MatrixXf& w_pb, const Eigen::VectorXf& v, const std::vector<int>& active,
                const Eigen::VectorXf& v_bvc) {
  const float rw = static_cast<float>(p.r_w);
  const float inv_alpha = static_cast<float>(1.0 / p.alpha_pb);
  for (int i : active) {
    const float vi = v[i];
    w_pb.row(i) += (rw * vi) * (v_bvc.transpose() - (vi * inv_alpha) * w_pb.row(i));
  }
}

}  // namespace msnav::model

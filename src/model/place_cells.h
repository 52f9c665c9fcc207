#pragma once
// Place cells of one scale: Euler membrane dynamics driven by BVC input, and the
// competitive (Oja-type) learning of BVC-to-PC weights (docs/model.md, Place cells).
#include <Eigen/Core>
#include <vector>

#include "common/rng.h"
#include "model/params.h"

namespace msnav::model {

// Indices i with v[i] > 0, ascending.
void active_indices(const Eigen::VectorXf& v, std::vector<int>& out);

// Binary initial weights: each entry 1 with probability pb_density (n_place x n_bvc).
Eigen::MatrixXf initial_bvc_weights(const ModelParams& p, int n_bvc, Rng& rng);

// input = W_pb * v_bvc, summed over the BVCs that fire only.
void place_input(const Eigen::MatrixXf& w_pb, const Eigen::VectorXf& v_bvc, Eigen::VectorXf& input);

// One Euler step: s += r_p (-s + input - G_pb sum v_bvc - G_pp sum v), v = tanh(max(0, psi s)).
// `v` holds the previous rates on entry (for the lateral inhibition) and the new ones on exit.
void place_dynamics(const ModelParams& p, const Eigen::VectorXf& input, double bvc_sum, Eigen::VectorXf& s,
                    Eigen::VectorXf& v);

// Oja-type rule on the rows of the active cells only:
// W_ij += r_w v_i (v_j^b - v_i W_ij / alpha_pb).
void oja_update(const ModelParams& p, Eigen::MatrixXf& w_pb, const Eigen::VectorXf& v, const std::vector<int>& active,
                const Eigen::VectorXf& v_bvc);

}  // namespace msnav::model

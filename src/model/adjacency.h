#pragma once
// The directional adjacency tensor W^pp[k][i][j] of one scale, its traces and the
// STDP-like rule (MODEL.md 4), and the one-step preplay through it (MODEL.md 6).
// Every kernel touches only the active cells (v > 0) and the traced ones (U > 0).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "model/head_direction.h"
#include "model/params.h"

namespace msnav::model {

struct Adjacency {
  std::array<Eigen::MatrixXf, kHeadings> w;  // w[k](i, j): from cell j to cell i, heading k
  explicit Adjacency(int n = 0) {
    for (auto& m : w) m.setZero(n, n);
  }
  int size() const { return static_cast<int>(w[0].rows()); }
};

// U += r_m (v - U) on the cells in `traced` or `active`; traces under trace_floor
// become 0. `traced` (ascending) is updated to the cells whose trace is non-zero.
void update_place_traces(const ModelParams& p, const Eigen::VectorXf& v, const std::vector<int>& active,
                         Eigen::VectorXf& u, std::vector<int>& traced);

// W[k][i][j] += r_pp g_k (v_i U_j - v_j U_i) on the pairs where one side is active.
void adjacency_update(const ModelParams& p, Adjacency& adj, const Eigen::VectorXf& v, const std::vector<int>& active,
                      const Eigen::VectorXf& u, const std::vector<int>& traced, const HeadingArray& gate);

// vhat = tanh(max(0, W[k] v - v)), using only the active columns.
void preplay(const Adjacency& adj, int k, const Eigen::VectorXf& v, const std::vector<int>& active, Eigen::VectorXf& out);

// M[i][j] = max_k W[k][i][j]: the graph the default replay spreads through.
Eigen::MatrixXf max_over_headings(const Adjacency& adj);

}  // namespace msnav::model

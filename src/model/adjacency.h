#pragma once
// The directional adjacency tensor W^pp[k][i][j] of one scale, its traces and the
// STDP-like rule, and the one-step preplay through it (docs/model.md, Adjacency and Preplay).
//
// Representation: the head-direction gate of the rule is g_k = C cos(theta_k) +
// S sin(theta_k) for every k (the HD rates are cos(theta - theta_k), maybe times the
// speed, and their trace is a linear filter of them). Every update therefore adds
// cos(theta_k) dA + sin(theta_k) dB to W[k], and the tensor is held exactly as
//     W[k] = cos(theta_k) A + sin(theta_k) B,
// two n x n matrices instead of eight: a quarter of the memory and of the scattered
// writes. Kernels touch only the active cells (v > 0) and the traced ones (U > 0).
#include <Eigen/Core>
#include <array>
#include <vector>

#include "model/head_direction.h"
#include "model/params.h"

namespace msnav::model {

// cos and sin of the basis headings, exact at multiples of 45 degrees.
float basis_cos(int k);
float basis_sin(int k);

// W[k] = cos(theta_k) A + sin(theta_k) B; (i, j): from cell j to cell i. A and B are
// interleaved in one 2n x n matrix, A(i, j) in row 2i and B(i, j) in row 2i + 1, so
// the scattered updates of the STDP rule touch one cache line per pair, not two.
struct Adjacency {
  Eigen::MatrixXf ab;

  explicit Adjacency(int n = 0) : ab(Eigen::MatrixXf::Zero(2 * n, n)) {}
  int size() const { return static_cast<int>(ab.cols()); }
  float& a(int i, int j) { return ab(2 * i, j); }
  float& b(int i, int j) { return ab(2 * i + 1, j); }
  float a(int i, int j) const { return ab(2 * i, j); }
  float b(int i, int j) const { return ab(2 * i + 1, j); }
  float weight(int k, int i, int j) const { return basis_cos(k) * a(i, j) + basis_sin(k) * b(i, j); }
  Eigen::MatrixXf slice(int k) const;
};

// The rates the adjacency rule sees under stdp_rate_share (`share`): v_i where v_i is at
// least share times the largest of v, else 0, into `out`, with its active cells (ascending)
// in `kept`. A share of 0 keeps every rate.
void rate_share_view(double share, const Eigen::VectorXf& v, const std::vector<int>& active, Eigen::VectorXf& out,
                     std::vector<int>& kept);

// U += r_m (v - U) on the cells in `traced` or `active`; traces under trace_floor
// become 0. `traced` (ascending) is updated to the cells whose trace is non-zero.
void update_place_traces(const ModelParams& p, const Eigen::VectorXf& v, const std::vector<int>& active,
                         Eigen::VectorXf& u, std::vector<int>& traced);

// W[k][i][j] += r_pp g_k (v_i U_j - v_j U_i) on the pairs where one side is active.
// Throws std::invalid_argument if `gate` is not of the form C cos + S sin.
void adjacency_update(const ModelParams& p, Adjacency& adj, const Eigen::VectorXf& v, const std::vector<int>& active,
                      const Eigen::VectorXf& u, const std::vector<int>& traced, const HeadingArray& gate);

// vhat_k = tanh(max(0, W[k] v - v)), using only the active columns: one heading, or all eight.
void preplay(const Adjacency& adj, int k, const Eigen::VectorXf& v, const std::vector<int>& active, Eigen::VectorXf& out);
void preplay_all(const Adjacency& adj, const Eigen::VectorXf& v, const std::vector<int>& active,
                 std::array<Eigen::VectorXf, kHeadings>& out);

// M[i][j] = max_k W[k][i][j]: the graph the default replay spreads through.
Eigen::MatrixXf max_over_headings(const Adjacency& adj);

}  // namespace msnav::model

#include "model/adjacency.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace msnav::model {

namespace {
constexpr float kHalfRoot2 = 0.70710678118654752f;
constexpr float kCos[kHeadings] = {1.0f, kHalfRoot2, 0.0f, -kHalfRoot2, -1.0f, -kHalfRoot2, 0.0f, kHalfRoot2};
constexpr float kSin[kHeadings] = {0.0f, kHalfRoot2, 1.0f, kHalfRoot2, 0.0f, -kHalfRoot2, -1.0f, -kHalfRoot2};

using Strided = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::Stride<Eigen::Dynamic, 2>>;
using StridedVector = Eigen::Map<const Eigen::VectorXf, 0, Eigen::InnerStride<2>>;

// A and B as n x n views of the interleaved matrix.
Strided part(const Adjacency& adj, int which) {
  const int n = adj.size();
  return Strided(adj.ab.data() + which, n, n, Eigen::Stride<Eigen::Dynamic, 2>(2 * n, 2));
}

// A v and B v over the active columns.
void project(const Adjacency& adj, const Eigen::VectorXf& v, const std::vector<int>& active, Eigen::VectorXf& av,
             Eigen::VectorXf& bv) {
  thread_local Eigen::VectorXf both;
  both.setZero(2 * adj.size());
  for (int j : active) both.noalias() += v[j] * adj.ab.col(j);
  // Copied out once, so the eight headings' combinations read contiguous vectors
  // (strided views there measured 6x slower).
  av = StridedVector(both.data(), adj.size());
  bv = StridedVector(both.data() + 1, adj.size());
}
}  // namespace

float basis_cos(int k) { return kCos[k]; }
float basis_sin(int k) { return kSin[k]; }

void rate_share_view(double share, const Eigen::VectorXf& v, const std::vector<int>& active, Eigen::VectorXf& out,
                     std::vector<int>& kept) {
  float top = 0.0f;
  for (int i : active) top = std::max(top, v[i]);
  const float least = static_cast<float>(share) * top;
  out.setZero(v.size());
  kept.clear();
  for (int i : active) {
    if (v[i] < least) continue;
    out[i] = v[i];
    kept.push_back(i);
  }
}

void update_place_traces(const ModelParams& p, const Eigen::VectorXf& v, const std::vector<int>& active,
                         Eigen::VectorXf& u, std::vector<int>& traced) {
  // Cells neither active nor traced have U = 0 and v = 0: their update is 0.
  thread_local std::vector<int> cells;
  cells.clear();
  std::set_union(traced.begin(), traced.end(), active.begin(), active.end(), std::back_inserter(cells));
  const float rm = static_cast<float>(p.r_m);
  const float floor = static_cast<float>(p.trace_floor);
  traced.clear();
  for (int i : cells) {
    u[i] += rm * (v[i] - u[i]);
    if (u[i] < floor) u[i] = 0.0f;
    if (u[i] != 0.0f) traced.push_back(i);
  }
}

void adjacency_update(const ModelParams& p, Adjacency& adj, const Eigen::VectorXf& v, const std::vector<int>& active,
                      const Eigen::VectorXf& u, const std::vector<int>& traced, const HeadingArray& gate) {
  // The gate's components along cos and sin (sum over k of cos^2 is 4).
  double c = 0.0, s = 0.0, scale = 0.0;
  for (int k = 0; k < kHeadings; ++k) {
    c += 0.25 * gate[k] * kCos[k];
    s += 0.25 * gate[k] * kSin[k];
    scale = std::max(scale, std::abs(gate[k]));
  }
  for (int k = 0; k < kHeadings; ++k) {
    if (std::abs(gate[k] - (c * kCos[k] + s * kSin[k])) > 1e-5 * (1.0 + scale))
      throw std::invalid_argument("adjacency_update: the head-direction gate is not C cos(theta_k) + S sin(theta_k)");
  }
  if (active.empty()) return;
  const float ga = static_cast<float>(p.r_pp * c), gb = static_cast<float>(p.r_pp * s);
  // Pairs with a non-zero term have an active cell on one side. In the columns of
  // active cells only the rows with a rate or a trace change (the others add exactly 0).
  // Columns of traced, silent cells (v_j = 0) change only on the active rows, by v_i U_j.
  thread_local std::vector<int> rows, passive;
  rows.clear();
  std::set_union(traced.begin(), traced.end(), active.begin(), active.end(), std::back_inserter(rows));
  for (int j : active) {
    const float uj = u[j], vj = v[j];
    float* col = adj.ab.col(j).data();
    for (int r : rows) {
      const float x = uj * v[r] - vj * u[r];
      col[2 * r] += ga * x;
      col[2 * r + 1] += gb * x;
    }
  }
  passive.clear();
  std::set_difference(traced.begin(), traced.end(), active.begin(), active.end(), std::back_inserter(passive));
  for (int j : passive) {
    const float uj = u[j];
    float* col = adj.ab.col(j).data();
    for (int i : active) {
      const float term = v[i] * uj;
      col[2 * i] += ga * term;
      col[2 * i + 1] += gb * term;
    }
  }
}

Eigen::MatrixXf Adjacency::slice(int k) const { return kCos[k] * part(*this, 0) + kSin[k] * part(*this, 1); }

void preplay(const Adjacency& adj, int k, const Eigen::VectorXf& v, const std::vector<int>& active, Eigen::VectorXf& out) {
  Eigen::VectorXf av, bv;
  project(adj, v, active, av, bv);
  out = (kCos[k] * av + kSin[k] * bv - v).array().max(0.0f).tanh().matrix();
}

void preplay_all(const Adjacency& adj, const Eigen::VectorXf& v, const std::vector<int>& active,
                 std::array<Eigen::VectorXf, kHeadings>& out) {
  thread_local Eigen::VectorXf av, bv;
  project(adj, v, active, av, bv);
  for (int k = 0; k < kHeadings; ++k) out[k] = (kCos[k] * av + kSin[k] * bv - v).array().max(0.0f).tanh().matrix();
}

Eigen::MatrixXf max_over_headings(const Adjacency& adj) {
  const Strided a = part(adj, 0), b = part(adj, 1);
  Eigen::MatrixXf m = a;  // k = 0
  for (int k = 1; k < kHeadings; ++k) m = m.cwiseMax(kCos[k] * a + kSin[k] * b);
  return m;
}

}  // namespace msnav::model

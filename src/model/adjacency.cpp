#include "model/adjacency.h"

#include <algorithm>

namespace msnav::model {

void update_place_traces(const ModelParams& p, const Eigen::VectorXf& v, const std::vector<int>& active,
                         Eigen::VectorXf& u, std::vector<int>& traced) {
  // Cells neither active nor traced have U = 0 and v = 0: their update is 0.
  std::vector<int> cells;
  cells.reserve(traced.size() + active.size());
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
  if (active.empty()) return;
  // The pairs with a non-zero term have an active cell on one side. Columns of active
  // cells are updated whole (contiguous, vectorised; rows with neither rate nor trace
  // add exactly 0). Columns of traced, silent cells (v_j = 0) change only on the active
  // rows, by v_i U_j. Each column is visited once for all headings, its terms computed
  // once. The scattered active rows of the traced columns are the cost (L3-bound).
  thread_local std::vector<int> passive;
  thread_local std::vector<float> v_active, term;
  passive.clear();
  std::set_difference(traced.begin(), traced.end(), active.begin(), active.end(), std::back_inserter(passive));
  int headings[kHeadings];
  float g[kHeadings];
  int n_headings = 0;
  for (int k = 0; k < kHeadings; ++k) {
    const float gk = static_cast<float>(p.r_pp * gate[k]);
    if (gk == 0.0f) continue;
    g[n_headings] = gk;
    headings[n_headings++] = k;
  }
  for (int j : active) {
    const float uj = u[j], vj = v[j];
    for (int q = 0; q < n_headings; ++q) adj.w[headings[q]].col(j) += g[q] * (uj * v - vj * u);
  }
  const int n_active = static_cast<int>(active.size());
  v_active.resize(n_active);
  term.resize(n_active);
  for (int a = 0; a < n_active; ++a) v_active[a] = v[active[a]];
  for (int j : passive) {
    const float uj = u[j];
    for (int a = 0; a < n_active; ++a) term[a] = v_active[a] * uj;
    for (int q = 0; q < n_headings; ++q) {
      float* col = adj.w[headings[q]].col(j).data();
      const float gq = g[q];
      for (int a = 0; a < n_active; ++a) col[active[a]] += gq * term[a];
    }
  }
}

void preplay(const Adjacency& adj, int k, const Eigen::VectorXf& v, const std::vector<int>& active, Eigen::VectorXf& out) {
  out = -v;
  for (int j : active) out.noalias() += v[j] * adj.w[k].col(j);
  out = out.array().max(0.0f).tanh().matrix();
}

Eigen::MatrixXf max_over_headings(const Adjacency& adj) {
  Eigen::MatrixXf m = adj.w[0];
  for (int k = 1; k < kHeadings; ++k) m = m.cwiseMax(adj.w[k]);
  return m;
}

}  // namespace msnav::model

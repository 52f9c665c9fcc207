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
  // Columns for the active rows: every cell with a trace or a rate.
  thread_local std::vector<int> columns, passive_rows;
  columns.clear();
  std::set_union(traced.begin(), traced.end(), active.begin(), active.end(), std::back_inserter(columns));
  // Rows that are traced but silent pair only with active columns (their v_i = 0).
  passive_rows.clear();
  std::set_difference(traced.begin(), traced.end(), active.begin(), active.end(), std::back_inserter(passive_rows));
  for (int k = 0; k < kHeadings; ++k) {
    const float g = static_cast<float>(p.r_pp * gate[k]);
    if (g == 0.0f) continue;
    Eigen::MatrixXf& w = adj.w[k];
    for (int j : columns) {
      float* col = w.col(j).data();
      const float uj = u[j], vj = v[j];
      for (int i : active) col[i] += g * (v[i] * uj - vj * u[i]);
    }
    for (int j : active) {
      float* col = w.col(j).data();
      const float vj = v[j];
      for (int i : passive_rows) col[i] -= g * vj * u[i];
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

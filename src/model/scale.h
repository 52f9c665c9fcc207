#pragma once
// One scale's network: its learned weights (shared read-only once frozen) and the
// activity of one agent moving through it. `evaluate` turns a scan into BVC,
// place-cell and reward rates; the agent's online step and the exported maps both
// use it.
#include <Eigen/Core>
#include <deque>
#include <span>
#include <vector>

#include "common/rng.h"
#include "model/adjacency.h"
#include "model/boundary_vector_cells.h"
#include "model/params.h"

namespace msnav::model {

struct ScaleWeights {
  Eigen::MatrixXf w_pb;     // n_place x n_bvc, BVC -> PC
  Adjacency adjacency;      // 8 x n_place x n_place
  Eigen::VectorXf reward;   // PC -> reward cell: the weights the reward rate reads
  // reward_persistence until_replay: the weights that only replays change; `reward`
  // is a working copy of them that TD and goal visits change until the next replay.
  Eigen::VectorXf reward_lasting;
};

ScaleWeights initial_scale_weights(const ModelParams& p, int n_bvc, Rng& rng);

struct ScaleActivity {
  Eigen::VectorXf bvc, input, s, v, u;  // BVC rates, PC input, potential, rate, trace
  std::vector<int> active, traced;      // v > 0, U > 0 (ascending)
  HeadingArray hd_trace{};              // the head-direction trace this scale's STDP gate reads
  Eigen::VectorXf v_prev;               // rates of the previous step (TD)
  bool has_prev = false;
  Eigen::VectorXf v_decision;           // rates at the last decision (TD once per decision)
  bool valid_at_decision = false;       // the scale was valid at the last decision
  std::deque<Eigen::VectorXf> history;  // newest first, for the `trajectory` replay
  double reward_rate = 0.0;

  explicit ScaleActivity(int n_place = 0, int n_bvc = 0);
};

// BVC rates for the scan, then `euler_steps` place-cell steps with that input
// (1 online; map_settle_steps for a map), then the active set and reward rate.
void evaluate(const ModelParams& p, const BoundaryVectorCells& bvcs, const ScaleWeights& w,
              std::span<const double> ranges, int euler_steps, ScaleActivity& a);

}  // namespace msnav::model

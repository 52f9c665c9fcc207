#pragma once
// The multiscale agent: per counted step it perceives (head direction, BVCs, place
// cells, learning, reward) and then acts (exploration segments, or decisions by
// preplay and scale fusion every decision_steps steps, with loop prevention).
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "common/rng.h"
#include "model/boundary_vector_cells.h"
#include "model/fusion.h"
#include "model/head_direction.h"
#include "model/params.h"
#include "model/scale.h"

namespace msnav::model {

struct Sensation {
  std::span<const double> ranges;  // allocentric scan
  double heading = 0.0;            // compass
  double speed = 0.0;              // m/s over the last step (for hd_rate: velocity)
  bool bumper = false;
  bool at_goal = false;
};

struct Command {
  bool turn = false;       // turn in place to `heading` first (not a counted step)
  double heading = 0.0;
  double turn_speed = 0;   // wheel speed of that turn (rad/s)
  double wheel_speed = 0;  // then drive one counted step at this speed (rad/s)
  int dominant = -1;       // the step's dominant scale (global index), -1 exploring
};

struct Learning {
  bool oja = false;
  bool adjacency = false;
  bool td = false;
  bool reward = false;  // goal visit and replay at goal arrival
};

enum class Mode { explore, exploit };

// What became of a decision: a drive on its heading, an exploration segment (no scale
// valid), or a loop escape (the loop limit tripped).
enum class DecisionOutcome { drive = 0, no_valid_scale = 1, loop = 2 };

// The decisions of an episode, as the agent evaluated them, one row each:
//   step, outcome, heading (rad; NaN unless a scale was valid), dominant scale (global
//   index, -1 when none), the scale the cooldown left out of the decision (global
//   index, -1 when none), then per scale (in the agent's order) its eight masked Q
//   values, then per scale the sums of its eight preplayed predictions (|vhat_k|_1).
// Files of builds before the cooled column hold 4 fixed columns (kDecisionFixedColumnsV1).
constexpr int kDecisionFixedColumns = 5;
constexpr int kDecisionFixedColumnsV1 = 4;
constexpr int decision_width(std::size_t scales) {
  return kDecisionFixedColumns + 2 * kHeadings * static_cast<int>(scales);
}
struct DecisionLog {
  std::vector<float> rows;  // decision_width(scales) values a decision
  std::int64_t step = 0;    // set by the caller before act(): the counted step a decision is made at
};

// One scale as the agent holds it: shared weights, and its own activity.
struct AgentScale {
  ScaleSpec spec;
  int global_index = 0;  // index in the experiment's scale list (for dominant_scale)
  BoundaryVectorCells bvcs;
  std::shared_ptr<const ScaleWeights> weights;
  std::shared_ptr<ScaleWeights> learnable;  // same object, or null when frozen
  ScaleActivity activity;
};

class Agent {
 public:
  // `behaviour` holds the parameters of the behaviour (decision, loops, speeds).
  Agent(const ModelParams& behaviour, int beams, std::uint64_t seed);

  // Adds a scale with fresh weights drawn from `weight_seed` (learnable).
  void add_scale(const ScaleSpec& spec, int global_index, std::uint64_t weight_seed);
  // Adds a scale over existing weights, read-only.
  void add_frozen_scale(const ScaleSpec& spec, int global_index, std::shared_ptr<const ScaleWeights> weights);
  // Adds a scale that learns on a copy of existing weights (they stay as they were).
  void add_scale_copy(const ScaleSpec& spec, int global_index, const ScaleWeights& weights);

  Learning learning;
  Mode mode = Mode::explore;
  // When set, act() appends every decision it evaluates (not owned).
  DecisionLog* decision_log = nullptr;

  // Sense and update every enabled rule; call once per counted step, and once more
  // on arrival at the goal (with at_goal set).
  void perceive(const Sensation& s);
  // The behaviour's command for this step (after perceive).
  Command act(const Sensation& s);
  // Goal visit and replay at every scale, when reward learning is on.
  void arrive_at_goal();
  // A new episode: behaviour starts afresh; weights stay; activity and traces start
  // afresh too unless the params' episode_activity is `carried`.
  void reset_episode();

  // Everything an episode can change (weights, activity, traces), to undo an episode.
  struct Snapshot {
    std::vector<ScaleWeights> weights;
    std::vector<ScaleActivity> activity;
  };
  Snapshot snapshot() const;
  void restore(const Snapshot& s);

  const ModelParams& params() const { return params_; }

  // The decision as it would be made now (preplay, Q, mask, fusion); no side effects.
  struct Decision {
    std::vector<HeadingArray> q;
    std::vector<HeadingArray> predicted_sum;  // per scale, |vhat_k|_1 of each heading's preplay
                                             // (filled only while a decision_log is attached)
    SafeMask safe{};
    Fusion fusion;
    int cooled = -1;  // the scale (agent order) the cooldown left out, -1 when none
  };
  Decision evaluate_decision(std::span<const double> ranges) const;

  std::vector<AgentScale>& scales() { return scales_; }
  const std::vector<AgentScale>& scales() const { return scales_; }
  int loops_detected() const { return total_loops_; }

 private:
  void start_segment() { segment_left_ = params_.segment_steps; }
  void log_decision(const Decision& d, DecisionOutcome outcome) const;
  // Counts loops at a decision; true when the loop limit trips.
  bool register_decision(double heading);
  // loop_detector as_coded: adds the robot's heading change since the last count; and, at
  // a decision attempt, counts at most one loop; true when the loop limit trips.
  void count_heading(double heading);
  bool register_attempt();
  // At the loop limit: the cooldown (of `position` among the valid scales as coded, or of
  // the scale `dominant`) and the loop escape.
  void escape_loop(int position, int dominant);
  // Whether TD may update scale `sc` now (td_scales: all, or valid at the decision).
  bool td_applies(const AgentScale& sc) const;
  // td_schedule decision: the TD update of the drive that has just ended.
  void td_after_drive();

  ModelParams params_;
  int beams_;
  Rng rng_;
  std::vector<AgentScale> scales_;
  // Behaviour state.
  bool td_pending_ = false;  // a decision's drive whose TD update is still to come
  int segment_left_ = 0;
  int drive_left_ = 0;
  int escape_segments_ = 0;
  double drive_heading_ = 0.0;
  int drive_dominant_ = -1;
  std::optional<double> pending_turn_;
  bool has_prev_decision_ = false;
  double prev_decision_heading_ = 0.0;
  double loop_accumulator_ = 0.0;
  int loop_count_ = 0;
  int decisions_since_loop_ = 0;
  int total_loops_ = 0;
  int last_dominant_ = -1;
  int last_position_ = 0;  // the dominant scale's position among the valid ones at the last valid decision
  bool has_loop_heading_ = false;  // loop_detector as_coded: the heading last counted
  double loop_heading_ = 0.0;
  int cooldown_scale_ = -1;
  int cooldown_left_ = 0;
};

}  // namespace msnav::model

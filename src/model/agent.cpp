#include "model/agent.h"

#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "common/angles.h"
#include "model/place_cells.h"
#include "model/reward_cells.h"

namespace msnav::model {

Agent::Agent(const ModelParams& behaviour, int beams, std::uint64_t seed)
    : params_(behaviour), beams_(beams), rng_(seed) {}

void Agent::add_scale(const ScaleSpec& spec, int global_index, std::uint64_t weight_seed) {
  BoundaryVectorCells bvcs(spec.params, beams_);
  Rng rng(weight_seed);
  auto weights = std::make_shared<ScaleWeights>(initial_scale_weights(spec.params, bvcs.size(), rng));
  const int n = spec.params.place_cells, nb = bvcs.size();
  scales_.push_back({spec, global_index, std::move(bvcs), weights, weights, ScaleActivity(n, nb)});
}

void Agent::add_frozen_scale(const ScaleSpec& spec, int global_index, std::shared_ptr<const ScaleWeights> weights) {
  BoundaryVectorCells bvcs(spec.params, beams_);
  const int n = spec.params.place_cells, nb = bvcs.size();
  if (weights->w_pb.rows() != n || weights->w_pb.cols() != nb)
    throw std::invalid_argument("scale " + spec.name + ": frozen weights do not match its size");
  scales_.push_back({spec, global_index, std::move(bvcs), std::move(weights), nullptr, ScaleActivity(n, nb)});
}

void Agent::add_scale_copy(const ScaleSpec& spec, int global_index, const ScaleWeights& weights) {
  auto copy = std::make_shared<ScaleWeights>(weights);
  add_frozen_scale(spec, global_index, copy);  // checks the size
  scales_.back().learnable = std::move(copy);  // the copy is this agent's alone
}

void Agent::perceive(const Sensation& s) {
  const bool any_learning = learning.oja || learning.adjacency || learning.td || learning.reward;
  const HeadingArray hd = head_direction_rates(params_, s.heading, s.speed);

  for (AgentScale& sc : scales_) {
    if (any_learning && !sc.learnable) throw std::logic_error("scale " + sc.spec.name + " is frozen");
    const ModelParams& p = sc.spec.params;
    ScaleActivity& a = sc.activity;
    a.v_prev = a.v;
    // BVCs and place cells.
    evaluate(p, sc.bvcs, *sc.weights, s.ranges, 1, a);
    // Learning.
    if (learning.oja) oja_update(p, sc.learnable->w_pb, a.v, a.active, a.bvc);
    if (learning.adjacency) {
      // The traces (head direction and place cells) move while the adjacency learns:
      // every step, or (when_active) only on steps with a firing cell and no bumper.
      // The rule sees every rate, or under stdp_rate_share only the step's strongest.
      thread_local Eigen::VectorXf shared_v;
      thread_local std::vector<int> shared_active;
      const bool cut = p.stdp_rate_share > 0;
      if (cut) rate_share_view(p.stdp_rate_share, a.v, a.active, shared_v, shared_active);
      const Eigen::VectorXf& v = cut ? shared_v : a.v;
      const std::vector<int>& active = cut ? shared_active : a.active;
      if (p.trace_update == TraceUpdate::every_step || (!a.active.empty() && !s.bumper)) {
        for (int k = 0; k < kHeadings; ++k) a.hd_trace[k] += p.r_m * (hd[k] - a.hd_trace[k]);
        update_place_traces(p, v, active, a.u, a.traced);
      }
      const HeadingArray& gate = p.stdp_gate == StdpGate::trace ? a.hd_trace : hd;
      if (!s.bumper) adjacency_update(p, sc.learnable->adjacency, v, active, a.u, a.traced, gate);
    }
    // Reward: TD after every step (td_schedule step; decision runs it in act()).
    if (learning.td && p.td_schedule == TdSchedule::step && a.has_prev && td_applies(sc)) {
      td_update(p, sc.learnable->reward, a.v_prev, a.v, s.at_goal);
      a.reward_rate = reward_rate(p, sc.learnable->reward, a.v);
    }
    a.has_prev = true;
    if (learning.reward && p.replay == ReplayMode::trajectory) {
      a.history.push_front(a.v);
      if (static_cast<int>(a.history.size()) > p.replay_steps) a.history.pop_back();
    }
  }
}

Agent::Decision Agent::evaluate_decision(std::span<const double> ranges) const {
  Decision d;
  d.safe = obstacle_mask(params_, ranges);
  thread_local std::array<Eigen::VectorXf, kHeadings> predicted;
  for (const AgentScale& sc : scales_) {
    HeadingArray q{}, sum{};
    preplay_all(sc.weights->adjacency, sc.activity.v, sc.activity.active, predicted);
    for (int k = 0; k < kHeadings; ++k)
      if (d.safe[k]) q[k] = reward_rate(sc.spec.params, sc.weights->reward, predicted[k]);
    d.q.push_back(q);
    if (!decision_log) continue;  // the predictions' sums are for the decision record alone
    for (int k = 0; k < kHeadings; ++k) sum[k] = predicted[k].sum();
    d.predicted_sum.push_back(sum);
  }
  std::vector<bool> allowed(scales_.size(), true);
  if (cooldown_left_ > 0 && cooldown_scale_ >= 0) {
    allowed[cooldown_scale_] = false;
    d.cooled = cooldown_scale_;
  }
  d.fusion = fuse(params_, d.q, allowed);
  return d;
}

bool Agent::td_applies(const AgentScale& sc) const {
  if (sc.spec.params.td_scales == TdScales::all) return true;
  // valid: the scales valid at the decision whose drive is under way (none while exploring).
  return sc.activity.valid_at_decision && (drive_left_ > 0 || td_pending_);
}

void Agent::td_after_drive() {
  if (learning.td) {
    for (AgentScale& sc : scales_) {
      if (sc.spec.params.td_schedule != TdSchedule::decision || !td_applies(sc)) continue;
      ScaleActivity& a = sc.activity;
      td_update(sc.spec.params, sc.learnable->reward, a.v_decision, a.v, false);
      a.reward_rate = reward_rate(sc.spec.params, sc.learnable->reward, a.v);
    }
  }
  td_pending_ = false;
}

void Agent::log_decision(const Decision& d, DecisionOutcome outcome) const {
  DecisionLog& log = *decision_log;
  const bool valid = d.fusion.valid;
  log.rows.insert(log.rows.end(),
                  {static_cast<float>(log.step), static_cast<float>(outcome),
                   valid ? static_cast<float>(d.fusion.heading) : std::numeric_limits<float>::quiet_NaN(),
                   valid ? static_cast<float>(scales_[d.fusion.dominant].global_index) : -1.0f,
                   d.cooled >= 0 ? static_cast<float>(scales_[d.cooled].global_index) : -1.0f});
  for (const auto* per_scale : {&d.q, &d.predicted_sum})
    for (const HeadingArray& a : *per_scale)
      for (double x : a) log.rows.push_back(static_cast<float>(x));
}

void Agent::count_heading(double heading) {
  if (has_loop_heading_) loop_accumulator_ += std::abs(wrap_angle(heading - loop_heading_));
  has_loop_heading_ = true;
  loop_heading_ = heading;
}

bool Agent::register_attempt() {
  // As coded (DRV:411-450): one loop at most per attempt, and an attempt without one
  // counts towards the window, whether or not a scale turns out valid.
  if (loop_accumulator_ < kTwoPi) {
    if (++decisions_since_loop_ > params_.loop_window) loop_count_ = 0;
    return false;
  }
  loop_accumulator_ -= kTwoPi;
  ++total_loops_;
  loop_count_ = decisions_since_loop_ > params_.loop_window ? 1 : loop_count_ + 1;
  decisions_since_loop_ = 0;
  if (loop_count_ < params_.loop_limit) return false;
  loop_count_ = 0;
  loop_accumulator_ = 0.0;
  return true;
}

void Agent::escape_loop(int position, int dominant) {
  // No cooldown before the episode's first valid decision (as coded, no scale is preferred
  // yet). As coded, the scale cooled is the dominant scale's position among the valid
  // scales, taken as an index into all scales (the same scale only when every scale before
  // it is valid); every_decision cools the dominant scale itself.
  if (dominant >= 0 && params_.scale_cooldown != ScaleCooldown::off) {
    cooldown_scale_ = params_.scale_cooldown == ScaleCooldown::as_coded ? position : dominant;
    cooldown_left_ = params_.scale_cooldown_decisions;
  }
  escape_segments_ = params_.loop_escape_segments;
  if (escape_segments_ > 0) {
    --escape_segments_;
    start_segment();
  }
}

bool Agent::register_decision(double heading) {
  const double change = has_prev_decision_ ? std::abs(wrap_angle(heading - prev_decision_heading_)) : 0.0;
  has_prev_decision_ = true;
  prev_decision_heading_ = heading;
  loop_accumulator_ += change;
  ++decisions_since_loop_;
  if (decisions_since_loop_ > params_.loop_window) loop_count_ = 0;
  while (loop_accumulator_ >= kTwoPi) {
    loop_accumulator_ -= kTwoPi;
    loop_count_ = decisions_since_loop_ > params_.loop_window ? 1 : loop_count_ + 1;
    decisions_since_loop_ = 0;
    ++total_loops_;
  }
  if (loop_count_ < params_.loop_limit) return false;
  loop_count_ = 0;
  loop_accumulator_ = 0.0;
  return true;
}

Command Agent::act(const Sensation& s) {
  Command cmd;
  cmd.turn_speed = params_.explore_speed * params_.turn_speed_fraction;
  if (pending_turn_) {
    cmd.turn = true;
    cmd.heading = *pending_turn_;
    pending_turn_.reset();
  }
  const bool exploring = segment_left_ > 0 || (mode == Mode::explore && drive_left_ == 0);
  if (s.bumper && exploring) {
    // A wall ends the segment with a uniform random turn.
    cmd.turn = true;
    cmd.heading = wrap_angle(s.heading + rng_.uniform(-kPi, kPi));
    segment_left_ = 0;
  }
  // By default a wall ends the drive (decide afresh instead of pushing it).
  if (s.bumper && drive_left_ > 0 && params_.bumper_ends_drive) drive_left_ = 0;

  const bool as_coded_loops = params_.loop_detector == LoopDetector::as_coded && mode == Mode::exploit;
  // As coded, the heading is counted on every drive step and at every decision attempt,
  // not while exploring (the change over a segment counts at the next attempt).
  if (as_coded_loops && segment_left_ == 0 && (drive_left_ > 0 || escape_segments_ == 0)) count_heading(s.heading);
  if (segment_left_ == 0 && drive_left_ == 0) {
    if (td_pending_) td_after_drive();
    if (mode == Mode::explore) {
      start_segment();
    } else if (escape_segments_ > 0) {
      --escape_segments_;
      start_segment();
    } else if (as_coded_loops && register_attempt()) {
      // The loop limit trips before the decision, whose scales cool as at the last one.
      if (decision_log) log_decision(evaluate_decision(s.ranges), DecisionOutcome::loop);
      escape_loop(last_position_, last_dominant_);
      if (drive_left_ == 0 && segment_left_ == 0) start_segment();  // a loop escape of zero segments
    } else {
      const Decision d = evaluate_decision(s.ranges);
      // As coded, the cooldown runs down only at a decision with a valid scale (a lone
      // cooled scale never has one); every_decision counts every decision.
      const bool counts = d.fusion.valid || params_.scale_cooldown == ScaleCooldown::every_decision;
      if (cooldown_left_ > 0 && counts) --cooldown_left_;
      int position = 0;
      if (d.fusion.valid)
        for (int i = 0; i < d.fusion.dominant; ++i) position += d.fusion.scale_valid[i];
      if (!d.fusion.valid) {
        if (decision_log) log_decision(d, DecisionOutcome::no_valid_scale);
        start_segment();  // no valid scale: explore one segment, then decide again
      } else if (!as_coded_loops && register_decision(d.fusion.heading)) {
        if (decision_log) log_decision(d, DecisionOutcome::loop);
        escape_loop(position, d.fusion.dominant);
      } else {
        last_position_ = position;
        if (decision_log) log_decision(d, DecisionOutcome::drive);
        drive_left_ = params_.decision_steps;
        drive_heading_ = d.fusion.heading;
        drive_dominant_ = scales_[d.fusion.dominant].global_index;
        last_dominant_ = d.fusion.dominant;
        cmd.turn = true;
        cmd.heading = drive_heading_;
        for (std::size_t i = 0; i < scales_.size(); ++i) {
          ScaleActivity& a = scales_[i].activity;
          a.valid_at_decision = d.fusion.scale_valid[i];
          if (scales_[i].spec.params.td_schedule == TdSchedule::decision) a.v_decision = a.v;
        }
        td_pending_ = true;
      }
      if (drive_left_ == 0 && segment_left_ == 0) start_segment();  // a loop escape of zero segments
    }
  }

  if (segment_left_ > 0) {
    cmd.wheel_speed = params_.explore_speed;
    cmd.dominant = -1;
    if (--segment_left_ == 0) {
      const double h = cmd.turn ? cmd.heading : s.heading;
      pending_turn_ = wrap_angle(h + rng_.normal(0.0, deg_to_rad(params_.explore_turn_sigma_deg)));
    }
  } else {
    cmd.wheel_speed = params_.exploit_speed;
    cmd.dominant = drive_dominant_;
    --drive_left_;
  }
  return cmd;
}

void Agent::arrive_at_goal() {
  if (!learning.reward) return;
  for (AgentScale& sc : scales_) {
    const ModelParams& p = sc.spec.params;
    ScaleWeights& w = *sc.learnable;
    goal_visit(p, w.reward, sc.activity.v);
    std::vector<Eigen::VectorXf> replayed;
    if (p.replay == ReplayMode::graph) {
      replayed = replay_through_graph(p, w.adjacency, sc.activity.v);
    } else {
      replayed.assign(sc.activity.history.begin(), sc.activity.history.end());
    }
    const Eigen::VectorXf d = replay_accumulator(p, replayed);
    if (p.reward_persistence == RewardPersistence::until_replay) {
      // The lasting weights gain the replay; the working copy, with the TD and visit
      // changes since the last replay, is reset to them.
      apply_replay(w.reward_lasting, d);
      w.reward = w.reward_lasting;
    } else {
      apply_replay(w.reward, d);
    }
  }
}

void Agent::reset_episode() {
  if (params_.episode_activity == EpisodeActivity::reset) {
    for (AgentScale& sc : scales_) sc.activity = ScaleActivity(sc.spec.params.place_cells, sc.bvcs.size());
  }
  td_pending_ = false;
  segment_left_ = drive_left_ = escape_segments_ = 0;
  drive_dominant_ = -1;
  pending_turn_.reset();
  has_prev_decision_ = false;
  has_loop_heading_ = false;
  last_position_ = 0;
  last_dominant_ = -1;
  loop_accumulator_ = 0.0;
  loop_count_ = decisions_since_loop_ = 0;
  cooldown_scale_ = -1;
  cooldown_left_ = 0;
}

Agent::Snapshot Agent::snapshot() const {
  Snapshot out;
  for (const AgentScale& sc : scales_) {
    out.weights.push_back(*sc.weights);
    out.activity.push_back(sc.activity);
  }
  return out;
}

void Agent::restore(const Snapshot& snap) {
  for (std::size_t i = 0; i < scales_.size(); ++i) {
    if (!scales_[i].learnable) throw std::logic_error("scale " + scales_[i].spec.name + " is frozen");
    *scales_[i].learnable = snap.weights[i];
    scales_[i].activity = snap.activity[i];
  }
}

}  // namespace msnav::model

// The switches between msnav's defaults and the authors' code's choices (params.h,
// docs/experiments.md "Variants"), each against a case worked by hand: the arithmetic
// is in the comments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "common/angles.h"
#include "experiment/profiles.h"
#include "experiment/trial.h"
#include "model/agent.h"
#include "model/boundary_vector_cells.h"
#include "model/fusion.h"
#include "model/reward_cells.h"
#include "sim/simulation.h"
#include "test_util.h"

namespace msnav {
namespace {

using namespace model;
constexpr int kBeams = 720;

// ---------------------------------------------------------------- sensors and goal

TEST(Switches, CompassInWholeDegreesOfTheCodesClockwiseBearing) {
  ModelParams p;
  // exact: the heading itself, no scan rotation.
  HeadingReading r = read_compass(p, deg_to_rad(10.3));
  EXPECT_DOUBLE_EQ(r.heading, deg_to_rad(10.3));
  EXPECT_EQ(r.scan_rotation, 0.0);
  p.compass = model::CompassReading::whole_degrees;
  // 10.3 deg CCW is bearing 349.7 clockwise, floored to 349: the reading is -349 = 11 deg,
  // and beam j then measures 2 pi j / 720 + (10.3 - 11) deg.
  r = read_compass(p, deg_to_rad(10.3));
  EXPECT_NEAR(rad_to_deg(r.heading), 11.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(r.scan_rotation), -0.7, 1e-9);
  // -20.6 deg is bearing 20.6, floored to 20: reading -20 deg, rotation -0.6 deg.
  r = read_compass(p, deg_to_rad(-20.6));
  EXPECT_NEAR(rad_to_deg(r.heading), -20.0, 1e-9);
  EXPECT_NEAR(rad_to_deg(r.scan_rotation), -0.6, 1e-9);
  // A whole-degree heading reads exactly.
  r = read_compass(p, deg_to_rad(45.0));
  EXPECT_NEAR(rad_to_deg(r.heading), 45.0, 1e-9);
  EXPECT_NEAR(r.scan_rotation, 0.0, 1e-12);
}

TEST(Switches, RotatedScanIsTheScanAtTurnedBeamAngles) {
  const sim::WorldSpec w = test::paper_world("env2_one_obstacle");
  const sim::Rangefinder rf(w, {});
  std::vector<double> plain(kBeams), turned(kBeams);
  rf.scan(-5.0, 3.0, plain);
  // Turned by one beam (0.5 deg): beam j reads what beam j + 1 reads unturned.
  rf.scan_rotated(-5.0, 3.0, deg_to_rad(0.5), turned);
  for (int j = 0; j < kBeams; ++j) EXPECT_NEAR(turned[j], plain[(j + 1) % kBeams], 1e-9) << j;
  // No rotation is the fast scan, bit for bit.
  rf.scan_rotated(-5.0, 3.0, 0.0, turned);
  EXPECT_EQ(turned, plain);
}

TEST(Switches, GoalDiscOrSquareAndItsSize) {
  const sim::WorldSpec w = test::paper_world("env1_open");  // goal (7, -7), radius 0.5
  ModelParams p;
  // (0.4, 0.4) from the goal: 0.566 m, outside the 0.5 m disc, inside the 0.5 m square.
  const sim::Pose2 corner{7.4, -6.6, 0.0};
  EXPECT_FALSE(at_goal(p, w, corner));
  p.goal_shape = GoalShape::square;
  EXPECT_TRUE(at_goal(p, w, corner));
  // The code's square has half-width 0.3: (0.29, 0.29) in, (0.31, 0) out.
  p.goal_radius = 0.3;
  EXPECT_TRUE(at_goal(p, w, {7.29, -6.71, 0.0}));
  EXPECT_FALSE(at_goal(p, w, {7.31, -7.0, 0.0}));
  EXPECT_FALSE(at_goal(p, w, corner));
}

TEST(Switches, SensingStepsStandStillAndDelayTheGoalTest) {
  sim::WorldSpec w = test::paper_world("env1_open");
  w.start = {w.goal.x, w.goal.y, 0.0};  // start inside the goal
  ModelParams p;
  for (int sensing : {0, 10}) {
    p.sensing_steps = sensing;
    sim::Simulation sim(w, {});
    Agent agent(p, kBeams, 1);
    ScaleSpec spec{"large", p};
    spec.params.sigma_r = 4.0;
    spec.params.place_cells = 50;
    agent.add_scale(spec, 0, 2);
    agent.mode = Mode::explore;
    const EpisodeResult r = run_episode(sim, agent, w.start, {600.0, true, true, nullptr});
    // The goal test waits for the sensing steps; the first moving step reaches it.
    ASSERT_TRUE(r.reached_goal);
    EXPECT_EQ(r.steps, sensing + 1);
    for (int i = 0; i < sensing; ++i) {
      EXPECT_FLOAT_EQ(r.trajectory[3 * i], static_cast<float>(w.start.x)) << i;
      EXPECT_FLOAT_EQ(r.trajectory[3 * i + 1], static_cast<float>(w.start.y)) << i;
    }
    // Each sensing step is one control tick (96 ms) of standing still.
    if (sensing) {
      EXPECT_NEAR(r.sim_time_s, sensing * 0.096 + 0.192, 1e-9);
    }
  }
}

// ---------------------------------------------------------------- BVCs and decisions

TEST(Switches, BvcAngleGridAsCodedDoublesTheBeamAtItsZero) {
  // A uniform scan at one preferred distance: each BVC's rate is proportional to the sum
  // of its angular Gaussian over the beam angles. Exact grid: beams every 0.5 deg. As
  // coded: the code's index i = (360 - j) mod 720 lies at 2 pi i / 719, so beams 360 and
  // 361 both lie at 0 (and the grid stretches by 720 / 719).
  ModelParams p;
  p.sigma_r = 0.5;
  const BoundaryVectorCells exact(p, kBeams);
  p.bvc_angle_grid = BvcAngleGrid::as_coded;
  const BoundaryVectorCells coded(p, kBeams);
  const double d = 5.0 * 25.0 / 49.0;  // a preferred distance (index 5)
  std::vector<double> ranges(kBeams, d);
  Eigen::VectorXf re, rc;
  exact.rates(ranges, re);
  coded.rates(ranges, rc);
  const double s = deg_to_rad(p.sigma_theta_deg);
  auto angular_sum = [&](double phi, bool as_coded) {
    double sum = 0;
    for (int j = 0; j < kBeams; ++j) {
      const int i = ((360 - j) % kBeams + kBeams) % kBeams;
      const double a = as_coded ? 2 * kPi * i / 719.0 : 2 * kPi * j / 720.0;
      const double x = wrap_angle(a - phi);
      if (std::abs(x) <= 4 * s + 1e-12) sum += std::exp(-x * x / (2 * s * s));
    }
    return sum;
  };
  for (int k = 0; k < 8; ++k) {
    const double phi = k * kPi / 4;
    const double want = angular_sum(phi, true) / angular_sum(phi, false);
    EXPECT_NEAR(rc[k * 50 + 5] / re[k * 50 + 5], want, 2e-4) << k;
  }
  // Direction 0 gains the duplicated beam: about 1.2 x (a Gaussian sum of spacing 0.5 deg
  // and sigma 1 deg is 5.013 at its peak; one more beam at the peak adds 1).
  EXPECT_NEAR(rc[5] / re[5], (angular_sum(0, false) + 1.0) / angular_sum(0, false), 0.02);
  EXPECT_GT(rc[5] / re[5], 1.15);
}

TEST(Switches, ObstacleSectorFromTheHeadingRunsClockwise) {
  ModelParams p;
  p.obstacle_sector = ObstacleSector::from_heading;
  // From the heading: theta_k back to theta_k - 44.5 deg (the code's 90 beams 90k..90k+89
  // of its clockwise bearing). A wall on 80..100 deg (beams 160..200) blocks 90 deg
  // ([45.5, 90]) and 135 deg ([90.5, 135]); centred it blocks 90 deg only.
  std::vector<double> ranges(kBeams, 5.0);
  for (int j = 160; j <= 200; ++j) ranges[j] = 0.5;
  SafeMask safe = obstacle_mask(p, ranges);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(safe[k], k != 2 && k != 3) << k;
  // One beam: 0 deg belongs to heading 0 ([-44.5, 0]); 0.5 deg to heading 45 ([0.5, 45]);
  // 315.5 deg to heading 0 again; 315 deg to heading 315 ([270.5, 315]).
  const std::pair<int, int> cases[] = {{0, 0}, {1, 1}, {631, 0}, {630, 7}, {90, 1}, {89, 1}, {91, 2}};
  for (auto [beam, blocked] : cases) {
    ranges.assign(kBeams, 5.0);
    ranges[beam] = 0.3;
    safe = obstacle_mask(p, ranges);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(safe[k], k != blocked) << "beam " << beam << " heading " << k;
  }
}

TEST(Switches, VariationPairsInTheCodesOrder) {
  // Q = [1, 0.5, 0, 0, 0, 0, 0, 0] (one scale). ccw pairs (0,1)..(6,7): 0.5 + 0.5 = 1.
  // As coded (0,7), (7,6), ..., (2,1): |0 - 1| + |0.5 - 0| = 1.5 (the pair 45-0 is left out).
  ModelParams p;
  const std::vector<HeadingArray> q = {{1.0, 0.5, 0, 0, 0, 0, 0, 0}};
  const double n = 1.0 / (1.0 + 1e-6);  // Qn = Q / (max Q + 1e-6)
  EXPECT_NEAR(fuse(p, q).variation[0], 1.0 * n, 1e-12);
  p.variation_pairs = VariationPairs::as_coded;
  EXPECT_NEAR(fuse(p, q).variation[0], 1.5 * n, 1e-12);
}

// ---------------------------------------------------------------- the agent

// An agent of one small scale over a uniform scan, its cells firing, with hand-set
// weights: reward 1 everywhere, adjacency A = 2 I. Then preplay at heading k is
// tanh(max(0, (2 cos theta_k - 1) v)): non-zero at 0, 45 and 315 deg only, where
// Q = a(vhat) = 1; elsewhere Q = 0. V = 2, the fused heading 0: the agent drives east.
struct HandAgent {
  std::vector<double> scan = std::vector<double>(kBeams, 3.0);
  Agent agent;
  // first_global: the experiment-wide index of the first scale (the rest follow it).
  explicit HandAgent(const ModelParams& p, int scales = 1, int first_global = 0) : agent(p, kBeams, 7) {
    for (int i = 0; i < scales; ++i) {
      ScaleSpec spec{std::string("s") + std::to_string(i), p};
      spec.params.sigma_r = 2.0;
      spec.params.place_cells = 60;
      agent.add_scale(spec, first_global + i, 11 + i);
      ScaleWeights& w = *agent.scales()[i].learnable;
      w.reward.setConstant(1.0f);
      w.reward_lasting = w.reward;
      for (int c = 0; c < 60; ++c) w.adjacency.a(c, c) = 2.0f;
    }
    agent.mode = Mode::exploit;
  }
  Sensation sense(bool bumper = false) const {
    Sensation s;
    s.ranges = scan;
    s.bumper = bumper;
    return s;
  }
  Command step(bool bumper = false) {
    agent.perceive(sense(bumper));
    return agent.act(sense(bumper));
  }
  const Eigen::VectorXf& reward(int i = 0) { return agent.scales()[i].learnable->reward; }
};

TEST(Switches, TdOncePerDecisionAfterItsDrive) {
  ModelParams p;
  p.td_schedule = TdSchedule::decision;
  p.td_prediction = TdPrediction::raw;
  HandAgent h(p);
  h.agent.learning = {false, false, true, false};
  const Command first = h.step();
  ASSERT_FALSE(h.agent.scales()[0].activity.active.empty());
  ASSERT_TRUE(first.turn);
  EXPECT_NEAR(first.heading, 0.0, 1e-9);
  const Eigen::VectorXf v_decision = h.agent.scales()[0].activity.v;
  // The drive: ten steps (this one and nine more), no TD on the way.
  for (int i = 0; i < 9; ++i) {
    EXPECT_FALSE(h.step().turn) << i;
    EXPECT_TRUE((h.reward().array() == 1.0f).all()) << i;
  }
  // The next decision first does the drive's TD: R_next = a(v') = 1 (w = 1), prediction
  // w . v = |v_decision|_1, w += 0.1 (1 - |v|_1) v_decision.
  EXPECT_TRUE(h.step().turn);
  const float delta = 1.0f - v_decision.sum();
  const Eigen::VectorXf want = Eigen::VectorXf::Ones(60) + 0.1f * delta * v_decision;
  EXPECT_LT((h.reward() - want).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_GT((h.reward() - Eigen::VectorXf::Ones(60)).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(Switches, TdEveryStepChangesTheWeightsOnEachStep) {
  ModelParams p;
  p.td_prediction = TdPrediction::raw;
  HandAgent h(p);
  h.agent.learning = {false, false, true, false};
  h.step();
  Eigen::VectorXf before = h.reward();
  for (int i = 0; i < 5; ++i) {
    // Each step: w += 0.1 (a(v') - w . v) v with v the previous step's rates.
    const Eigen::VectorXf v = h.agent.scales()[0].activity.v;
    h.step();
    const Eigen::VectorXf v_next = h.agent.scales()[0].activity.v;
    const double r_next = reward_rate(p, before, v_next);
    const Eigen::VectorXf want = before + static_cast<float>(0.1 * (r_next - before.dot(v))) * v;
    EXPECT_LT((h.reward() - want).cwiseAbs().maxCoeff(), 1e-6f) << i;
    before = h.reward();
  }
}

TEST(Switches, TdOnValidScalesOnlyLeavesAnInvalidScaleAlone) {
  // Two scales; the second's reward weights are 0.01 (Q = 0.01 < 0.1: invalid). TD with
  // td_scales all moves it by 0.1 (0.01 - 0.01 |v|_1) v; with valid, not at all.
  for (TdScales which : {TdScales::all, TdScales::valid}) {
    ModelParams p;
    p.td_schedule = TdSchedule::decision;
    p.td_prediction = TdPrediction::raw;
    p.td_scales = which;
    HandAgent h(p, 2);
    h.agent.scales()[1].learnable->reward.setConstant(0.01f);
    h.agent.learning = {false, false, true, false};
    ASSERT_TRUE(h.step().turn);
    const Eigen::VectorXf v1 = h.agent.scales()[1].activity.v;
    ASSERT_GT(v1.sum(), 0.0f);
    ASSERT_GT(h.agent.scales()[0].activity.v.sum(), 0.0f);
    for (int i = 0; i < 10; ++i) h.step();
    const Eigen::VectorXf want =
        which == TdScales::valid ? Eigen::VectorXf::Constant(60, 0.01f)
                                 : Eigen::VectorXf(Eigen::VectorXf::Constant(60, 0.01f) + 0.1f * (0.01f - 0.01f * v1.sum()) * v1);
    EXPECT_LT((h.reward(1) - want).cwiseAbs().maxCoeff(), 1e-7f);
    EXPECT_GT((h.reward(0) - Eigen::VectorXf::Ones(60)).cwiseAbs().maxCoeff(), 1e-4f);  // the valid scale learned
  }
}

// Decisions that flip between east and west (the last scale's adjacency A negated after
// each): 180 deg per decision, a loop every two decisions, the loop limit (5) after ten.
// Returns the dominant scale of each of `steps` steps. The sensed heading stays 0, or
// (follow_turns) follows each turn command: what loop_detector as_coded counts.
std::vector<int> flipping_decisions(HandAgent& h, int steps, bool follow_turns = false) {
  std::vector<int> dominant;
  double heading = 0.0;
  for (int i = 0; i < steps; ++i) {
    Sensation s = h.sense();
    s.heading = heading;
    h.agent.perceive(s);
    const Command c = h.agent.act(s);
    if (c.turn && follow_turns) heading = c.heading;
    dominant.push_back(c.dominant);
    if (c.turn && c.dominant >= 0) h.agent.scales().back().learnable->adjacency.ab *= -1.0f;
  }
  return dominant;
}

int decisions_after(const std::vector<int>& dominant, std::size_t from, int scale) {
  return static_cast<int>(std::count(dominant.begin() + from, dominant.end(), scale));
}

TEST(Switches, ScaleCooldownAsCodedCoolsThePositionAmongTheValidScales) {
  // Eleven flipping decisions trip the loop limit (step index 100); then 5 exploration
  // segments (50 steps). One scale: as coded, it is cooled and, since the cooldown only
  // runs down at a decision with a valid scale, never decides again; off, it decides on.
  for (ScaleCooldown mode : {ScaleCooldown::off, ScaleCooldown::as_coded}) {
    ModelParams p;
    p.scale_cooldown = mode;
    HandAgent h(p);
    h.agent.learning = {};
    const std::vector<int> dom = flipping_decisions(h, 600);
    EXPECT_EQ(h.agent.loops_detected() >= 5, true);
    EXPECT_EQ(decisions_after(dom, 200, 0) > 0, mode == ScaleCooldown::off);
  }
  // Two scales, the first invalid (reward 0) and the second dominant: the dominant one is
  // first among the valid scales, so the code cools scale 0, the invalid one, and scale 1
  // goes on deciding.
  ModelParams p;
  p.scale_cooldown = ScaleCooldown::as_coded;
  HandAgent h(p, 2);
  h.agent.scales()[0].learnable->reward.setZero();
  h.agent.learning = {};
  const std::vector<int> dom = flipping_decisions(h, 600);
  EXPECT_GE(h.agent.loops_detected(), 5);
  EXPECT_GT(decisions_after(dom, 200, 1), 0);
  EXPECT_EQ(decisions_after(dom, 0, 0), 0);
}

TEST(Switches, ScaleCooldownEveryDecisionLetsALoneScaleBackAfterItsDecisions) {
  // One scale, decisions 10 steps apart flipping east and west: 180 deg from the second
  // decision on, so the fifth loop closes at the eleventh decision (step index 100), which
  // starts 5 escape segments (indices 100..149). The scale then sits out 20 decisions, each
  // a 10-step segment (150..349), counted although none has a valid scale, and decides
  // again at index 350. As coded it never does.
  ModelParams p;
  p.scale_cooldown = ScaleCooldown::every_decision;
  HandAgent h(p);
  h.agent.learning = {};
  const std::vector<int> dom = flipping_decisions(h, 351);
  EXPECT_EQ(dom[99], 0);  // the drive of the tenth decision
  for (int i = 100; i < 350; ++i) ASSERT_EQ(dom[i], -1) << "step " << i;
  EXPECT_EQ(dom[350], 0);
  EXPECT_EQ(h.agent.loops_detected(), 5);

  // Two scales, the first invalid and the second dominant: the second itself is cooled
  // (as coded the first would be), so for 20 decisions no scale decides.
  HandAgent two(p, 2);
  two.agent.scales()[0].learnable->reward.setZero();
  two.agent.learning = {};
  const std::vector<int> dom2 = flipping_decisions(two, 351);
  EXPECT_EQ(decisions_after(dom2, 0, 0), 0);
  for (int i = 100; i < 350; ++i) ASSERT_EQ(dom2[i], -1) << "step " << i;
  EXPECT_EQ(dom2[350], 1);
}

// The decision record's cooled column (the fifth), read from the two cooldown cases above
// with their decisions logged: the global index of the scale the cooldown leaves out, -1
// when none. Returns the (step, outcome, dominant, cooled) of each logged decision.
std::vector<std::array<float, 4>> logged_flips(HandAgent& h, int steps) {
  DecisionLog log;
  h.agent.decision_log = &log;
  for (int i = 0; i < steps; ++i) {
    log.step = i;
    const Command c = h.step();
    if (c.turn && c.dominant >= 0) h.agent.scales().back().learnable->adjacency.ab *= -1.0f;
  }
  const auto width = static_cast<std::size_t>(decision_width(h.agent.scales().size()));
  std::vector<std::array<float, 4>> rows;
  for (std::size_t r = 0; r + width <= log.rows.size(); r += width)
    rows.push_back({log.rows[r], log.rows[r + 1], log.rows[r + 3], log.rows[r + 4]});
  EXPECT_EQ(log.rows.size() % width, 0u);
  return rows;
}

TEST(Switches, TheDecisionRecordNamesTheCooledScale) {
  // every_decision, one scale (global index 4): eleven drives up to the loop at step 100
  // (none cooled; the loop is logged before the cooldown starts), the escape (no
  // decisions), then twenty decisions (steps 150..340) with the scale cooled and so no
  // valid scale, and a drive at step 350 with none cooled.
  ModelParams p;
  p.scale_cooldown = ScaleCooldown::every_decision;
  HandAgent h(p, 1, 4);
  h.agent.learning = {};
  const auto rows = logged_flips(h, 351);
  ASSERT_EQ(rows.size(), 11u + 20u + 1u);
  for (std::size_t i = 0; i < 11; ++i) {
    EXPECT_EQ(rows[i][0], 10.0f * i);
    EXPECT_EQ(rows[i][1], i < 10 ? 0.0f : 2.0f) << i;  // drives, then the loop
    EXPECT_EQ(rows[i][2], 4.0f);
    EXPECT_EQ(rows[i][3], -1.0f) << i;
  }
  for (std::size_t i = 11; i < 31; ++i) {
    EXPECT_EQ(rows[i][0], 150.0f + 10.0f * (i - 11));
    EXPECT_EQ(rows[i][1], 1.0f) << i;  // no valid scale
    EXPECT_EQ(rows[i][2], -1.0f);
    EXPECT_EQ(rows[i][3], 4.0f) << i;  // because the cooldown left it out
  }
  EXPECT_EQ(rows[31][0], 350.0f);
  EXPECT_EQ(rows[31][1], 0.0f);
  EXPECT_EQ(rows[31][3], -1.0f);

  // as_coded, two scales (global 2 and 3), the first invalid: the code cools position 0
  // among the valid scales, the first (invalid) scale, so the dominant one drives on with
  // scale 2 named as cooled; its flips trip the loop limit again within every 20 decisions,
  // each time restarting the cooldown, so every later decision names scale 2.
  ModelParams q;
  q.scale_cooldown = ScaleCooldown::as_coded;
  HandAgent two(q, 2, 2);
  two.agent.scales()[0].learnable->reward.setZero();
  two.agent.learning = {};
  const auto rows2 = logged_flips(two, 600);
  std::size_t loop = 0;
  while (loop < rows2.size() && rows2[loop][1] != 2.0f) ++loop;
  ASSERT_LT(loop + 21, rows2.size());
  for (std::size_t i = 0; i <= loop; ++i) EXPECT_EQ(rows2[i][3], -1.0f) << i;
  int drives = 0;
  for (std::size_t i = loop + 1; i < rows2.size(); ++i) {
    EXPECT_EQ(rows2[i][3], 2.0f) << i;
    EXPECT_EQ(rows2[i][2], 3.0f) << i;  // the dominant scale decides on
    drives += rows2[i][1] == 0.0f;
  }
  EXPECT_GT(drives, 20);
}

TEST(Switches, LoopDetectorAsCodedCountsTheRobotsTurnsAndTripsBeforeTheDecision) {
  // Decisions every 10 steps flipping east and west; the first (step 0) faces east, where
  // the robot already heads: no turn. As coded, decision k's turn of 180 deg is counted
  // on its drive's next step (10k + 1), and a loop at the attempt after a full turn: at
  // steps 30, 50, 70, 90 and 110, one each. The fifth trips the limit at step 110 before
  // that attempt decides, so the eleventh decision's drive (100..109) is the last; then 5
  // escape segments (110..159) and a decision at 160. msnav's default counts the change
  // between decision headings at the decision itself, tripping at step 100 (above).
  ModelParams p;
  p.loop_detector = LoopDetector::as_coded;
  HandAgent h(p);
  h.agent.learning = {};
  const std::vector<int> dom = flipping_decisions(h, 161, true);
  for (int i = 0; i < 110; ++i) ASSERT_EQ(dom[i], 0) << "step " << i;
  for (int i = 110; i < 160; ++i) ASSERT_EQ(dom[i], -1) << "step " << i;
  EXPECT_EQ(dom[160], 0);
  EXPECT_EQ(h.agent.loops_detected(), 5);
  // With the default detector on the same turns: the limit at step 100.
  HandAgent d(ModelParams{});
  d.agent.learning = {};
  const std::vector<int> dom_d = flipping_decisions(d, 151, true);
  EXPECT_EQ(dom_d[99], 0);
  for (int i = 100; i < 150; ++i) ASSERT_EQ(dom_d[i], -1) << "step " << i;
  EXPECT_EQ(dom_d[150], 0);

  // With the as-coded cooldown a lone scale is cooled at the trip (the last decision's
  // scale) and never decides again; with every_decision it sits out 20 attempts (160..359,
  // each an exploration segment) and decides at 360.
  p.scale_cooldown = ScaleCooldown::as_coded;
  HandAgent locked(p);
  locked.agent.learning = {};
  const std::vector<int> dom_l = flipping_decisions(locked, 600, true);
  EXPECT_EQ(std::count(dom_l.begin() + 110, dom_l.end(), 0), 0);
  p.scale_cooldown = ScaleCooldown::every_decision;
  HandAgent back(p);
  back.agent.learning = {};
  const std::vector<int> dom_b = flipping_decisions(back, 361, true);
  for (int i = 110; i < 360; ++i) ASSERT_EQ(dom_b[i], -1) << "step " << i;
  EXPECT_EQ(dom_b[360], 0);
}

TEST(Switches, LoopDetectorAsCodedCountsTheFallbacks) {
  // An invalid scale (reward 0): every attempt falls back to a 10-step segment, and here
  // the robot's heading flips by 180 deg at the end of each. As coded, each attempt adds
  // the change since the last (segments are not counted step by step): a loop at every
  // second attempt, at steps 20, 40, 60, 80 and 100, where the fifth trips the limit (the
  // decision record's loop); the 5 escape segments (100..149) are no attempts, and the
  // next attempt is at step 150. msnav's default counts valid decisions only: no loop.
  for (LoopDetector detector : {LoopDetector::as_coded, LoopDetector::decisions}) {
    ModelParams p;
    p.loop_detector = detector;
    HandAgent h(p);
    h.agent.scales()[0].learnable->reward.setZero();
    h.agent.learning = {};
    DecisionLog log;
    h.agent.decision_log = &log;
    double heading = 0.0;
    for (int i = 0; i < 151; ++i) {
      Sensation s = h.sense();
      s.heading = heading;
      log.step = i;
      h.agent.perceive(s);
      EXPECT_EQ(h.agent.act(s).dominant, -1);
      if (i % 10 == 9) heading = wrap_angle(heading + kPi);
    }
    const auto width = static_cast<std::size_t>(decision_width(1));
    std::vector<std::pair<float, float>> rows;  // (step, outcome)
    for (std::size_t r = 0; r + width <= log.rows.size(); r += width) rows.emplace_back(log.rows[r], log.rows[r + 1]);
    if (detector == LoopDetector::decisions) {
      EXPECT_EQ(h.agent.loops_detected(), 0);
      ASSERT_EQ(rows.size(), 16u);  // an attempt every 10 steps, each a fallback
      for (std::size_t k = 0; k < rows.size(); ++k) EXPECT_EQ(rows[k], std::make_pair(10.0f * k, 1.0f)) << k;
      continue;
    }
    EXPECT_EQ(h.agent.loops_detected(), 5);
    ASSERT_EQ(rows.size(), 12u);
    for (std::size_t k = 0; k < 10; ++k) EXPECT_EQ(rows[k], std::make_pair(10.0f * k, 1.0f)) << k;
    EXPECT_EQ(rows[10], std::make_pair(100.0f, 2.0f));
    EXPECT_EQ(rows[11], std::make_pair(150.0f, 1.0f));
  }
}

TEST(Switches, ABumperEndsTheDriveOnlyWhenAskedTo) {
  for (bool ends : {true, false}) {
    ModelParams p;
    p.bumper_ends_drive = ends;
    HandAgent h(p);
    h.agent.learning = {};
    ASSERT_TRUE(h.step().turn);  // a decision: drive east
    h.step();
    // A bumper mid-drive: a new decision (a turn command) at once, or the drive goes on.
    EXPECT_EQ(h.step(true).turn, ends);
  }
}

TEST(Switches, RewardUntilReplayDiscardsTheVisitAndTd) {
  // At a goal arrival: visit w += 0.1 v, then replay D / max|D|. Lasting: both stay.
  // until_replay: the replay adds D / max|D| to the lasting weights and the working
  // weights become those: the visit (and any TD since the last replay) is gone.
  for (RewardPersistence mode : {RewardPersistence::lasting, RewardPersistence::until_replay}) {
    ModelParams p;
    p.reward_persistence = mode;
    p.td_prediction = TdPrediction::raw;  // with w = 1 everywhere the normalised TD error is 0
    HandAgent h(p);
    h.agent.learning = {false, false, true, true};
    for (int i = 0; i < 11; ++i) h.step();  // one decision and its TD: the working weights moved
    AgentScale& sc = h.agent.scales()[0];
    const Eigen::VectorXf working = sc.learnable->reward, lasting = sc.learnable->reward_lasting, v = sc.activity.v;
    const Eigen::VectorXf d = replay_accumulator(p, replay_through_graph(p, sc.learnable->adjacency, v));
    const Eigen::VectorXf step = d / d.cwiseAbs().maxCoeff();
    h.agent.arrive_at_goal();
    const Eigen::VectorXf want = mode == RewardPersistence::lasting ? Eigen::VectorXf(working + 0.1f * v + step)
                                                                    : Eigen::VectorXf(lasting + step);
    EXPECT_LT((sc.learnable->reward - want).cwiseAbs().maxCoeff(), 1e-6f);
    if (mode == RewardPersistence::until_replay) {
      EXPECT_EQ(sc.learnable->reward, sc.learnable->reward_lasting);
      EXPECT_GT((working - lasting).cwiseAbs().maxCoeff(), 1e-5f);  // TD had moved the working copy
    }
  }
}

TEST(Switches, TracesMoveOnlyWhenACellFiresAndNoBumper) {
  for (TraceUpdate mode : {TraceUpdate::every_step, TraceUpdate::when_active}) {
    ModelParams p;
    p.trace_update = mode;
    HandAgent h(p);
    h.agent.learning = {false, true, false, false};
    h.agent.mode = Mode::explore;
    for (int i = 0; i < 5; ++i) h.step();
    const ScaleActivity before = h.agent.scales()[0].activity;
    // A bumper step with the robot turned north: every_step moves U and the HD trace
    // (U += r_m (v - U)); when_active leaves both as they were.
    Sensation s = h.sense(true);
    s.heading = kPi / 2;
    h.agent.perceive(s);
    const ScaleActivity& after = h.agent.scales()[0].activity;
    const bool moved = (after.u - before.u).cwiseAbs().maxCoeff() > 0 || after.hd_trace != before.hd_trace;
    EXPECT_EQ(moved, mode == TraceUpdate::every_step);
    if (mode == TraceUpdate::every_step) {
      EXPECT_NEAR(after.hd_trace[2], before.hd_trace[2] + p.r_m * (1.0 - before.hd_trace[2]), 1e-12);
    }
  }
}

TEST(Switches, StdpRateShareHidesTheStepsWeakRatesFromTheAdjacencyRule) {
  // v = (0.8, 0.3, 0.5, 0) and a share of 0.5: the rule sees the rates of at least
  // 0.5 * 0.8 = 0.4, (0.8, 0, 0.5, 0), on cells 0 and 2; a share of 0 sees them all.
  const Eigen::VectorXf v = (Eigen::VectorXf(4) << 0.8f, 0.3f, 0.5f, 0.0f).finished();
  const std::vector<int> active{0, 1, 2};
  Eigen::VectorXf seen;
  std::vector<int> kept;
  rate_share_view(0.5, v, active, seen, kept);
  EXPECT_EQ(kept, (std::vector<int>{0, 2}));
  EXPECT_EQ(seen, (Eigen::VectorXf(4) << 0.8f, 0.0f, 0.5f, 0.0f).finished());
  rate_share_view(0.0, v, active, seen, kept);
  EXPECT_EQ(kept, active);
  EXPECT_EQ(seen, v);
  // One step of the rule from the traces U = (0.1, 0.2, 0.05, 0), r_m = 0.032, the gate
  // cos(theta_k) (C = 1, S = 0, so W[0] = A). Every rate: U' = U + 0.032 (v - U) and
  // W[0][0][1] = v_0 U'_1 - v_1 U'_0 = (1 - 0.032)(v_0 U_1 - v_1 U_0) = 0.968 * 0.13 = 0.12584.
  // Share 0.5: v_1 counts as 0, U'_1 = 0.968 * 0.2 = 0.1936 and W[0][0][1] = 0.8 * 0.1936 = 0.15488.
  HeadingArray gate{};
  for (int k = 0; k < kHeadings; ++k) gate[k] = basis_cos(k);
  for (double share : {0.0, 0.5}) {
    ModelParams p;
    p.stdp_rate_share = share;
    Eigen::VectorXf u = (Eigen::VectorXf(4) << 0.1f, 0.2f, 0.05f, 0.0f).finished();
    std::vector<int> traced{0, 1, 2};
    rate_share_view(share, v, active, seen, kept);
    update_place_traces(p, seen, kept, u, traced);
    Adjacency adj(4);
    adjacency_update(p, adj, seen, kept, u, traced, gate);
    EXPECT_NEAR(u[1], share > 0 ? 0.1936 : 0.2032, 1e-7);
    EXPECT_NEAR(adj.a(0, 1), share > 0 ? 0.15488 : 0.12584, 1e-6);
    EXPECT_NEAR(adj.a(1, 0), -adj.a(0, 1), 1e-7);
  }
  // It reaches the agent: the same walk learns another adjacency, and the traces of the
  // weak cells lag behind every rate's.
  std::vector<Eigen::MatrixXf> learned;
  for (double share : {0.0, 0.5}) {
    ModelParams p;
    p.stdp_rate_share = share;
    HandAgent h(p);
    h.agent.learning = {false, true, false, false};
    h.agent.mode = Mode::explore;
    for (int i = 0; i < 40; ++i) h.step();
    learned.push_back(h.agent.scales()[0].weights->adjacency.ab);
  }
  EXPECT_GT((learned[0] - learned[1]).cwiseAbs().maxCoeff(), 1e-4f);
  // A diagnostic emitted only when set, so configs without it keep their keys; its range is [0, 1].
  ModelParams p;
  EXPECT_FALSE(is_emitted("stdp_rate_share", p));
  p.stdp_rate_share = 0.5;
  EXPECT_TRUE(is_emitted("stdp_rate_share", p));
  EXPECT_FALSE(is_exploit_only_param("stdp_rate_share"));  // it shapes the mapping
  p.stdp_rate_share = 1.5;
  EXPECT_THROW(validate(p), std::invalid_argument);
}

TEST(Switches, EpisodeActivityCarriedOrReset) {
  for (EpisodeActivity mode : {EpisodeActivity::reset, EpisodeActivity::carried}) {
    ModelParams p;
    p.episode_activity = mode;
    HandAgent h(p);
    h.agent.learning = {};
    for (int i = 0; i < 3; ++i) h.step();
    const Eigen::VectorXf v = h.agent.scales()[0].activity.v;
    ASSERT_GT(v.sum(), 0.0f);
    h.agent.reset_episode();
    const Eigen::VectorXf& now = h.agent.scales()[0].activity.v;
    if (mode == EpisodeActivity::carried) {
      EXPECT_EQ(now, v);
    } else {
      EXPECT_EQ(now.sum(), 0.0f);
    }
  }
}

TEST(Switches, SnapshotRestoreUndoesAnEpisodesLearning) {
  ModelParams p;
  HandAgent h(p);
  h.agent.learning = {true, true, true, false};
  for (int i = 0; i < 3; ++i) h.step();
  const Agent::Snapshot snap = h.agent.snapshot();
  for (int i = 0; i < 20; ++i) h.step();
  const ScaleWeights& w = *h.agent.scales()[0].learnable;
  ASSERT_NE(w.w_pb, snap.weights[0].w_pb);
  h.agent.restore(snap);
  EXPECT_EQ(w.w_pb, snap.weights[0].w_pb);
  EXPECT_EQ(w.adjacency.ab, snap.weights[0].adjacency.ab);
  EXPECT_EQ(w.reward, snap.weights[0].reward);
  EXPECT_EQ(h.agent.scales()[0].activity.v, snap.activity[0].v);
}

TEST(Switches, TrialLearningLearnsOnACopyThatTheNextTrialStartsOver) {
  // Experiment 1's trial agent over a mapped world (the smoke experiment's medium scale,
  // weights drawn as at the start of mapping): frozen by default; with trial_learning
  // oja_and_adjacency it learns Oja and adjacency, and nothing else, on its own copy.
  for (const bool learns : {false, true}) {
    SCOPED_TRACE(learns ? "oja_and_adjacency" : "frozen");
    const std::vector<std::string> sets = {learns ? "params.trial_learning=oja_and_adjacency" : "trials=2"};
    const ExperimentConfig c = load_experiment(test::source_path("experiments/smoke.yaml"), sets).base();
    const int medium = c.scale_index("medium");
    MappedWorld mapped;
    for (const auto& spec : c.scales) {
      Rng rng(5 + mapped.weights.size());
      const int n_bvc = BoundaryVectorCells(spec.params, c.robot.rangefinder.beams).size();
      mapped.weights.push_back(std::make_shared<const ScaleWeights>(initial_scale_weights(spec.params, n_bvc, rng)));
    }
    const ScaleWeights before = *mapped.weights[medium];
    const auto strategy = std::find_if(c.strategies.begin(), c.strategies.end(), [](const auto& s) { return s.name == "medium"; });
    ASSERT_NE(strategy, c.strategies.end());
    Agent agent = trial_agent(c, *strategy, mapped, 7);
    EXPECT_EQ(agent.learning.oja, learns);
    EXPECT_EQ(agent.learning.adjacency, learns);
    EXPECT_FALSE(agent.learning.td);
    EXPECT_FALSE(agent.learning.reward);
    ASSERT_EQ(agent.scales().size(), 1u);
    EXPECT_EQ(agent.scales()[0].learnable != nullptr, learns);
    EXPECT_EQ(agent.scales()[0].weights == mapped.weights[medium], !learns);  // a copy when it learns
    // A walk past a wall: the scan's near half draws closer step by step, so the place
    // cells' rates change and the adjacency sees an order.
    std::vector<double> scan(c.robot.rangefinder.beams);
    for (int step = 0; step < 40; ++step) {
      for (std::size_t b = 0; b < scan.size(); ++b) scan[b] = b < scan.size() / 2 ? 6.0 - 0.1 * step : 6.0;
      Sensation s;
      s.ranges = scan;
      agent.perceive(s);
    }
    const ScaleWeights& now = *agent.scales()[0].weights;
    EXPECT_EQ(now.w_pb != before.w_pb, learns);
    EXPECT_EQ(now.adjacency.ab != before.adjacency.ab, learns);
    EXPECT_EQ(now.reward, before.reward);
    // The mapped weights are as they were, so the next trial starts over from them.
    EXPECT_EQ(mapped.weights[medium]->w_pb, before.w_pb);
    EXPECT_EQ(mapped.weights[medium]->adjacency.ab, before.adjacency.ab);
    EXPECT_EQ(trial_agent(c, *strategy, mapped, 8).scales()[0].weights->w_pb, before.w_pb);
  }
}

TEST(Switches, TheAuthorsCodeProfileSetsOnlyKnownKeysAndDiffersFromTheDefault) {
  const Profile* p = find_profile("authors_code");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(find_profile("no_such_profile"), nullptr);
  ModelParams defaults;
  for (const auto& choice : p->choices) {
    SCOPED_TRACE(choice.name);
    ASSERT_FALSE(choice.overrides.empty());
    for (const auto& o : choice.overrides) {
      const auto eq = o.find('=');
      const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
      if (key.rfind("params.", 0) != 0) continue;  // scales.* and time limits: checked by loading
      const std::string name = key.substr(7);
      ModelParams q;
      set_param(q, name, value);  // throws on an unknown name or a bad value
      EXPECT_NE(get_param(q, name), get_param(defaults, name)) << "a choice that changes nothing";
    }
  }
}

// The model parameters a profile sets (its params.* overrides) over msnav's defaults.
ModelParams params_of(const Profile& p) {
  ModelParams q;
  for (const auto& o : p.overrides()) {
    const auto eq = o.find('=');
    if (o.rfind("params.", 0) == 0) set_param(q, o.substr(7, eq - 7), o.substr(eq + 1));
  }
  return q;
}

TEST(Switches, TheHistoryProfilesAreTheAuthorsCodeWithTheirCommitsDifferences) {
  const Profile* authors = find_profile("authors_code");
  ASSERT_NE(authors, nullptr);
  // docs/experiments.md, "The code's history": each commit's differences from the last one.
  const std::vector<std::pair<std::string, std::set<std::string>>> history = {
      {"authors_at_42ce5e9", {"scale_cooldown"}},
      {"authors_at_e97aea1",
       {"scale_cooldown", "exploit_speed", "goal", "trial_protocol", "medium_cells", "validity_threshold",
        "reward_init_sigma", "trial_learning"}},
  };
  for (const auto& [name, differences] : history) {
    SCOPED_TRACE(name);
    const Profile* p = find_profile(name);
    ASSERT_NE(p, nullptr);
    ASSERT_GE(p->choices.size(), authors->choices.size());
    std::set<std::string> changed;
    for (std::size_t i = 0; i < p->choices.size(); ++i) {
      const ProfileChoice& c = p->choices[i];
      if (i < authors->choices.size()) {
        EXPECT_EQ(c.name, authors->choices[i].name) << "the profile's order is the base's";
        if (c.overrides == authors->choices[i].overrides) continue;
      }
      changed.insert(c.name);
    }
    EXPECT_EQ(changed, differences);
    const ModelParams q = params_of(*p);  // throws on an unknown key or a bad value
    EXPECT_EQ(get_param(q, "scale_cooldown"), "off");
    EXPECT_EQ(get_param(q, "loop_detector"), "as_coded");   // the code's loop counting, at both commits
    EXPECT_EQ(get_param(q, "loop_escape_segments"), "6");
  }
  const ModelParams e97aea1 = params_of(*find_profile("authors_at_e97aea1"));
  EXPECT_DOUBLE_EQ(e97aea1.exploit_speed, 8.0);
  EXPECT_DOUBLE_EQ(e97aea1.validity_threshold, 0.01);
  EXPECT_DOUBLE_EQ(e97aea1.goal_radius, 0.5);
  EXPECT_DOUBLE_EQ(e97aea1.reward_init_sigma, 0.01);
}

TEST(Switches, TheTdNormalisedProfileIsTheAuthorsCodeWithTheNormalisedPrediction) {
  const Profile* authors = find_profile("authors_code");
  const Profile* normalised = find_profile("authors_td_normalized");
  ASSERT_NE(authors, nullptr);
  ASSERT_NE(normalised, nullptr);
  ASSERT_EQ(normalised->choices.size(), authors->choices.size());  // a change of a choice it has, in its place
  for (std::size_t i = 0; i < authors->choices.size(); ++i) {
    SCOPED_TRACE(authors->choices[i].name);
    EXPECT_EQ(normalised->choices[i].name, authors->choices[i].name);
    if (authors->choices[i].name == "td_prediction")
      EXPECT_EQ(normalised->choices[i].overrides, std::vector<std::string>{"params.td_prediction=normalized"});
    else
      EXPECT_EQ(normalised->choices[i].overrides, authors->choices[i].overrides);
  }
  EXPECT_EQ(params_of(*authors).td_prediction, TdPrediction::raw);
  EXPECT_EQ(params_of(*normalised).td_prediction, TdPrediction::normalized);
  EXPECT_EQ(get_param(params_of(*normalised), "loop_detector"), "as_coded");
}

}  // namespace
}  // namespace msnav

// Each equation of docs/model.md, from head direction to fusion, against a case
// computed by hand: the arithmetic is in the comments, the expected numbers are
// written out (to the digits shown) or, where a closed form is simpler to read,
// computed from that formula.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/angles.h"
#include "common/rng.h"
#include "model/adjacency.h"
#include "model/boundary_vector_cells.h"
#include "model/fusion.h"
#include "model/head_direction.h"
#include "model/params.h"
#include "model/place_cells.h"
#include "model/reward_cells.h"
#include "sim/rangefinder.h"

namespace msnav::model {
namespace {

constexpr double kPiD = std::numbers::pi;
constexpr int kBeams = 720;

Eigen::VectorXf vecf(std::initializer_list<float> x) {
  Eigen::VectorXf v(static_cast<int>(x.size()));
  int i = 0;
  for (float e : x) v[i++] = e;
  return v;
}

double gauss(double x, double s) { return std::exp(-x * x / (2 * s * s)) / (std::sqrt(2 * kPiD) * s); }

// ---------------------------------------------------------------- head direction (2)

TEST(ModelEquations, HeadDirectionRatesBothVariants) {
  ModelParams p;
  // Heading 30 deg: v_k = cos(30 - 45 k) deg.
  const double expected[8] = {0.8660254037844387,   // cos 30
                              0.9659258262890683,   // cos -15
                              0.5,                  // cos -60
                              -0.2588190451025209,  // cos -105
                              -0.8660254037844387,  // cos -150
                              -0.9659258262890683,  // cos -195
                              -0.5,                 // cos -240
                              0.2588190451025207};  // cos -285
  const HeadingArray v = head_direction_rates(p, deg_to_rad(30.0), 0.7);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(v[k], expected[k], 1e-12) << k;  // speed ignored
  // Paper variant: the velocity (speed 0.5 m/s) dotted with each basis direction.
  p.hd_rate = HdRate::velocity;
  const HeadingArray w = head_direction_rates(p, deg_to_rad(30.0), 0.5);
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(w[k], 0.5 * expected[k], 1e-12) << k;
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(basis_heading(k), k * kPiD / 4, 1e-15);
}

// ---------------------------------------------------------------- BVCs (3)

TEST(ModelEquations, BvcUniformRangeClosedForm) {
  // Every beam at r = 7.3 m: v(k, m) = (1/400) N(7.3 - d_m; sigma_r) sum_j N(a_j - phi_k; 1 deg).
  // The beams are Delta = 0.5 deg apart and sigma_theta = 2 Delta, so by Poisson
  // summation sum_j N(j Delta; sigma) = (1/Delta)(1 + 2 exp(-2 pi^2 sigma^2 / Delta^2) + ...)
  // = 1/Delta = 720 / (2 pi) = 114.59155902616465 (the correction is e^-79).
  // Peak at m = 14 (d = 14 * 25/49 = 7.142857, x = 0.157143) for sigma_r = 0.5:
  // N = exp(-0.049388)/1.2533141 = 0.759436, v = 0.759436 * 114.591559 / 400 = 0.2175624.
  const std::vector<double> ranges(kBeams, 7.3);
  for (double sigma_r : {0.5, 2.0, 4.0}) {
    ModelParams p;
    p.sigma_r = sigma_r;
    BoundaryVectorCells bvcs(p, kBeams);
    ASSERT_EQ(bvcs.size(), 400);
    Eigen::VectorXf v;
    bvcs.rates(ranges, v);
    const double angular_sum = 720.0 / (2 * kPiD);
    double peak = 0.0;
    for (int m = 0; m < 50; ++m) peak = std::max(peak, gauss(7.3 - m * 25.0 / 49.0, sigma_r) * angular_sum / 400.0);
    for (int k = 0; k < 8; ++k) {
      for (int m = 0; m < 50; ++m) {
        const double d = m * 25.0 / 49.0;
        EXPECT_NEAR(bvcs.preferred_distance(m), d, 1e-12);
        const double expected = gauss(7.3 - d, sigma_r) * angular_sum / 400.0;
        // Float exponentials: 1e-6 relative, and 1e-7 of the peak far out in the tail.
        EXPECT_NEAR(v[k * 50 + m], expected, 1e-6 * expected + 1e-7 * peak) << "k " << k << " m " << m;
      }
    }
    if (sigma_r == 0.5) {
      EXPECT_NEAR(v[14], 0.21756241387931233, 1e-6);
      EXPECT_NEAR(peak, 0.21756241387931233, 1e-12);
    }
  }
}

TEST(ModelEquations, BvcSingleBeamAcrossTheWrap) {
  // 4 distances over 6 m (d = 0, 2, 4, 6), so N_bvc = 32; sigma_r = 0.5. Every beam at
  // 30 m (N(24; 0.5) = e^-1152 = 0 for d = 6) except beam 719 (359.5 deg) at 3 m.
  // Direction 0 sees it 0.5 deg off: N(-0.5 deg; 1 deg) = exp(-1/8) / (sqrt(2 pi) pi/180)
  // = 0.8824969 / 0.0437489 = 20.171857.
  //   d = 2 and d = 4: N(1; 0.5) = e^-2 / 1.2533141 = 0.10798193 -> v = 0.10798193 * 20.171857 / 32 = 0.06806863
  //   d = 0 and d = 6: N(3; 0.5) = e^-18 / 1.2533141 = 1.2155e-8  -> v = 7.6601e-9
  // Direction 7 (315 deg) is 44.5 deg away: exp(-44.5^2 / 2) = 0.
  ModelParams p;
  p.bvc_distances = 4;
  p.bvc_max_distance = 6.0;
  p.sigma_r = 0.5;
  BoundaryVectorCells bvcs(p, kBeams);
  ASSERT_EQ(bvcs.size(), 32);
  std::vector<double> ranges(kBeams, 30.0);
  ranges[719] = 3.0;
  Eigen::VectorXf v;
  bvcs.rates(ranges, v);
  EXPECT_NEAR(v[0 * 4 + 1], 0.06806862962269765, 1e-8);
  EXPECT_NEAR(v[0 * 4 + 2], 0.06806862962269765, 1e-8);
  EXPECT_NEAR(v[0 * 4 + 0], 7.660115127490816e-09, 1e-13);
  EXPECT_NEAR(v[0 * 4 + 3], 7.660115127490816e-09, 1e-13);
  for (int i = 4; i < 32; ++i) EXPECT_EQ(v[i], 0.0f) << i;
  // Beam 1 (+0.5 deg) at 3 m gives the same rates: the wrap is symmetric.
  std::vector<double> mirrored(kBeams, 30.0);
  mirrored[1] = 3.0;
  Eigen::VectorXf w;
  bvcs.rates(mirrored, w);
  for (int i = 0; i < 32; ++i) EXPECT_NEAR(w[i], v[i], 1e-9) << i;
}

TEST(ModelEquations, BvcMirrorScanMirrorsDirections) {
  // Mirroring the scan about the x axis (r'_j = r_{720 - j}) maps direction k to
  // direction 8 - k: direction 0 collects beams 719, 718, ... exactly as it collects
  // 1, 2, ... Checked on a rough random scan, every scale.
  Rng rng(7);
  std::vector<double> ranges(kBeams), mirrored(kBeams);
  for (double& r : ranges) r = rng.uniform(0.2, 28.0);
  for (int j = 0; j < kBeams; ++j) mirrored[j] = ranges[(kBeams - j) % kBeams];
  for (double sigma_r : {0.5, 2.0, 4.0}) {
    ModelParams p;
    p.sigma_r = sigma_r;
    BoundaryVectorCells bvcs(p, kBeams);
    Eigen::VectorXf a, b;
    bvcs.rates(ranges, a);
    bvcs.rates(mirrored, b);
    const float scale = a.cwiseAbs().maxCoeff();
    for (int k = 0; k < 8; ++k)
      for (int m = 0; m < 50; ++m) EXPECT_NEAR(b[k * 50 + m], a[((8 - k) % 8) * 50 + m], 1e-6 * scale) << k << " " << m;
  }
}

TEST(ModelEquations, BvcFacingTheEastWall) {
  // The robot at the centre of the 20 x 20 m arena: the beams near 0 deg hit the east
  // wall at 10 / cos(a_j). Direction 0's cells sum those beams (|a_j| <= 20 deg: beyond,
  // the angular Gaussian is below e^-200) with the two Gaussians, by hand here.
  sim::WorldSpec world;
  sim::Rangefinder rf(world, {});
  std::vector<double> ranges(kBeams);
  rf.scan(0.0, 0.0, ranges);
  ModelParams p;
  BoundaryVectorCells bvcs(p, kBeams);
  Eigen::VectorXf v;
  bvcs.rates(ranges, v);
  const double sigma_theta = kPiD / 180;
  int best = -1;
  for (int m = 0; m < 50; ++m) {
    const double d = m * 25.0 / 49.0;
    double expected = 0.0;
    for (int n = -40; n <= 40; ++n) {
      const double a = n * 0.5 * kPiD / 180;
      expected += gauss(10.0 / std::cos(a) - d, 0.5) * gauss(a, sigma_theta) / 400.0;
    }
    EXPECT_NEAR(v[m], expected, 1e-6 * 0.22 + 1e-6 * expected) << m;
    if (best < 0 || v[m] > v[best]) best = m;
  }
  // The nearest preferred distances are 9.694 (m = 19, 0.306 short) and 10.204 (m = 20,
  // 0.204 long): m = 20 fires most.
  EXPECT_EQ(best, 20);
}

// ---------------------------------------------------------------- place cells (4)

TEST(ModelEquations, PlaceInputAndOneEulerStep) {
  // 3 place cells, 4 BVCs.
  Eigen::MatrixXf w(3, 4);
  w << 1, 0, 1, 0,  //
      0, 1, 1, 0,   //
      1, 1, 0, 1;
  const Eigen::VectorXf vb = vecf({0.2f, 0.0f, 0.5f, 0.1f});
  // input = W vb = [0.2 + 0.5, 0 + 0.5, 0.2 + 0 + 0.1] = [0.7, 0.5, 0.3].
  Eigen::VectorXf input;
  place_input(w, vb, input);
  EXPECT_NEAR(input[0], 0.7, 1e-7);
  EXPECT_NEAR(input[1], 0.5, 1e-7);
  EXPECT_NEAR(input[2], 0.3, 1e-7);
  // s = [0.4, -0.2, 0.6], previous v = [0.3, 0, 0.1]; sum vb = 0.8, sum v = 0.4:
  // inhibition = 0.3 * 0.8 + 0.5 * 0.4 = 0.44, r_p = 0.5:
  //   s0 = 0.4 + 0.5 (-0.4 + 0.7 - 0.44) = 0.33   v0 = tanh 0.33 = 0.318520777
  //   s1 = -0.2 + 0.5 (0.2 + 0.5 - 0.44) = -0.07  v1 = tanh max(0, -0.07) = 0
  //   s2 = 0.6 + 0.5 (-0.6 + 0.3 - 0.44) = 0.23   v2 = tanh 0.23 = 0.226028352
  ModelParams p;
  Eigen::VectorXf s = vecf({0.4f, -0.2f, 0.6f}), v = vecf({0.3f, 0.0f, 0.1f});
  place_dynamics(p, input, 0.8, s, v);
  EXPECT_NEAR(s[0], 0.33, 1e-6);
  EXPECT_NEAR(s[1], -0.07, 1e-6);
  EXPECT_NEAR(s[2], 0.23, 1e-6);
  EXPECT_NEAR(v[0], 0.31852077690277086, 1e-6);
  EXPECT_EQ(v[1], 0.0f);
  EXPECT_NEAR(v[2], 0.22602835227867096, 1e-6);
  std::vector<int> active;
  active_indices(v, active);
  EXPECT_EQ(active, (std::vector<int>{0, 2}));
  // psi = 2 doubles the argument: tanh 0.66 = 0.578363413, tanh 0.46 = 0.430084211.
  p.psi = 2.0;
  s = vecf({0.4f, -0.2f, 0.6f});
  v = vecf({0.3f, 0.0f, 0.1f});
  place_dynamics(p, input, 0.8, s, v);
  EXPECT_NEAR(v[0], 0.5783634130445059, 1e-6);
  EXPECT_EQ(v[1], 0.0f);
  EXPECT_NEAR(v[2], 0.43008421140197944, 1e-6);
}

TEST(ModelEquations, InitialBvcWeightsAreBinaryWithTheDensity) {
  ModelParams p;
  p.place_cells = 500;
  Rng rng(3);
  const Eigen::MatrixXf w = initial_bvc_weights(p, 400, rng);
  ASSERT_EQ(w.rows(), 500);
  ASSERT_EQ(w.cols(), 400);
  EXPECT_TRUE(((w.array() == 0.0f) || (w.array() == 1.0f)).all());
  // 200000 Bernoulli(0.25) draws: mean 0.25, sd sqrt(0.1875 / 200000) = 0.00097.
  EXPECT_NEAR(w.mean(), 0.25, 0.005);
}

TEST(ModelEquations, OjaStep) {
  // W = [[1, 0, 0.5], [0.2, 1, 0]], v = [0.5, 0], vb = [0.4, 0.1, 0].
  // Row 0: W_0j += r_w v_0 (vb_j - v_0 W_0j / alpha) = 0.096 * 0.5 (vb_j - 0.5 * sqrt 2 * W_0j)
  //   j = 0: 0.048 (0.4 - 0.70710678) = -0.01474113 -> 0.98525887
  //   j = 1: 0.048 (0.1 - 0)          =  0.0048     -> 0.0048
  //   j = 2: 0.048 (0 - 0.35355339)   = -0.01697056 -> 0.48302944
  // Row 1: v_1 = 0, unchanged.
  ModelParams p;
  Eigen::MatrixXf w(2, 3);
  w << 1, 0, 0.5,  //
      0.2, 1, 0;
  const Eigen::VectorXf v = vecf({0.5f, 0.0f}), vb = vecf({0.4f, 0.1f, 0.0f});
  std::vector<int> active;
  active_indices(v, active);
  oja_update(p, w, v, active, vb);
  EXPECT_NEAR(w(0, 0), 0.9852588745030457, 1e-6);
  EXPECT_NEAR(w(0, 1), 0.0048, 1e-7);
  EXPECT_NEAR(w(0, 2), 0.48302943725152286, 1e-6);
  EXPECT_EQ(w(1, 0), 0.2f);
  EXPECT_EQ(w(1, 1), 1.0f);
  EXPECT_EQ(w(1, 2), 0.0f);
}

// ---------------------------------------------------------------- adjacency (4)

TEST(ModelEquations, StdpSignMovingEastFromFieldJIntoFieldI) {
  // 3 cells. Step 1: in field j = 0 (v = [0.9, 0, 0]); step 2: in field i = 1
  // (v = [0, 0.8, 0]), heading east, gate g_k = cos(45 k deg).
  //   step 1: U = [0.032 * 0.9, 0, 0] = [0.0288, 0, 0]; the only pair (0, 0) adds 0.
  //   step 2: U_0 = 0.0288 * 0.968 = 0.0278784, U_1 = 0.032 * 0.8 = 0.0256.
  //     W[k][1][0] += g_k (v_1 U_0 - v_0 U_1) = g_k * 0.8 * 0.0278784 = g_k * 0.02230272
  //     W[k][0][1] += g_k (v_0 U_1 - v_1 U_0) = -g_k * 0.02230272
  //     W[k][1][1] += g_k (v_1 U_1 - v_1 U_1) = 0; cell 2 has neither rate nor trace.
  ModelParams p;
  Adjacency adj(3);
  Eigen::VectorXf u = Eigen::VectorXf::Zero(3);
  std::vector<int> active, traced;
  HeadingArray gate{};
  for (int k = 0; k < 8; ++k) gate[k] = std::cos(basis_heading(k));

  Eigen::VectorXf v = vecf({0.9f, 0.0f, 0.0f});
  active_indices(v, active);
  update_place_traces(p, v, active, u, traced);
  adjacency_update(p, adj, v, active, u, traced, gate);
  EXPECT_NEAR(u[0], 0.0288, 1e-8);
  EXPECT_EQ(traced, (std::vector<int>{0}));
  // v_i U_j - v_j U_i vanishes for i = j; contracted to a fused multiply-add it leaves
  // the rounding of one product (about 1e-8 of the term), so zero is checked to 1e-8.
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(adj.slice(k).cwiseAbs().maxCoeff(), 0.0f, 1e-8);

  v = vecf({0.0f, 0.8f, 0.0f});
  active_indices(v, active);
  update_place_traces(p, v, active, u, traced);
  adjacency_update(p, adj, v, active, u, traced, gate);
  EXPECT_NEAR(u[0], 0.0278784, 1e-8);
  EXPECT_NEAR(u[1], 0.0256, 1e-8);
  EXPECT_EQ(traced, (std::vector<int>{0, 1}));
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(adj.weight(k, 1, 0), gate[k] * 0.02230272, 1e-8) << k;
    EXPECT_NEAR(adj.weight(k, 0, 1), -gate[k] * 0.02230272, 1e-8) << k;
    EXPECT_NEAR(adj.weight(k, 0, 0), 0.0f, 1e-8);
    EXPECT_NEAR(adj.weight(k, 1, 1), 0.0f, 1e-8);
    for (int x = 0; x < 3; ++x) {
      EXPECT_EQ(adj.weight(k, 2, x), 0.0f);
      EXPECT_EQ(adj.weight(k, x, 2), 0.0f);
    }
  }
  EXPECT_GT(adj.weight(0, 1, 0), 0.0f);  // east: from 0 into 1 strengthened
  EXPECT_LT(adj.weight(0, 0, 1), 0.0f);  // the reverse weakened
  EXPECT_LT(adj.weight(4, 1, 0), 0.0f);  // west, the opposite gate
}

TEST(ModelEquations, TraceFloor) {
  // U = 1.01e-6 with v = 0: 1.01e-6 * 0.968 = 9.777e-7 < 1e-6 -> exactly 0, dropped.
  ModelParams p;
  Eigen::VectorXf v = Eigen::VectorXf::Zero(2), u = vecf({1.01e-6f, 0.5f});
  std::vector<int> active, traced{0, 1};
  update_place_traces(p, v, active, u, traced);
  EXPECT_EQ(u[0], 0.0f);
  EXPECT_NEAR(u[1], 0.484, 1e-7);
  EXPECT_EQ(traced, (std::vector<int>{1}));
  // trace_floor = 0 disables it.
  p.trace_floor = 0.0;
  u = vecf({1.01e-6f, 0.5f});
  traced = {0, 1};
  update_place_traces(p, v, active, u, traced);
  EXPECT_NEAR(u[0], 9.7768e-7, 1e-11);
  EXPECT_EQ(traced, (std::vector<int>{0, 1}));
}

TEST(ModelEquations, PreplayOneStep) {
  // W[k] = cos(theta_k) A + sin(theta_k) B. With A = 0 and B = [[0, 0.5, 0], [2, 0, 0],
  // [0, 1, 0]]: W[2] (north, sin = 1) = B, W[0] (east) = 0, W[6] = -B. v = [0.4, 0.2, 0]:
  // W[2] v - v = [0.1 - 0.4, 0.8 - 0.2, 0.2 - 0] = [-0.3, 0.6, 0.2]
  // vhat = tanh max(0, .) = [0, tanh 0.6, tanh 0.2] = [0, 0.537049567, 0.197375320].
  Adjacency adj(3);
  adj.b(0, 1) = 0.5f;
  adj.b(1, 0) = 2.0f;
  adj.b(2, 1) = 1.0f;
  const Eigen::VectorXf v = vecf({0.4f, 0.2f, 0.0f});
  std::vector<int> active;
  active_indices(v, active);
  Eigen::VectorXf out;
  preplay(adj, 2, v, active, out);
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_NEAR(out[1], 0.5370495669980353, 1e-6);
  EXPECT_NEAR(out[2], 0.197375320224904, 1e-6);
  preplay(adj, 0, v, active, out);  // W[0] = 0: -v rectifies to 0
  EXPECT_EQ(out.cwiseAbs().maxCoeff(), 0.0f);
  // All eight at once agree with one at a time.
  std::array<Eigen::VectorXf, 8> all;
  preplay_all(adj, v, active, all);
  for (int k = 0; k < 8; ++k) {
    preplay(adj, k, v, active, out);
    EXPECT_EQ(all[k], out) << k;
  }
  EXPECT_NEAR(all[2][1], 0.5370495669980353, 1e-6);
}

// ---------------------------------------------------------------- reward cells (5)

TEST(ModelEquations, RewardActivationEpsilonAndClamp) {
  ModelParams p;
  // w . v = 0.5 * 0.2 - 0.2 * 0.4 = 0.02, |v|_1 = 0.6 -> a = 0.0333333.
  const Eigen::VectorXf w = vecf({0.5f, -0.2f, 1.0f});
  EXPECT_NEAR(reward_rate(p, w, vecf({0.2f, 0.4f, 0.0f})), 0.02 / 0.6, 1e-7);
  // |v|_1 = 3e-5 < 1e-4: a = (0.5e-5 - 0.4e-5) / 1e-4 = 0.01.
  EXPECT_NEAR(reward_rate(p, w, vecf({1e-5f, 2e-5f, 0.0f})), 0.01, 1e-7);
  // All silent: 0 / 1e-4 = 0.
  EXPECT_EQ(reward_rate(p, w, Eigen::VectorXf::Zero(3)), 0.0);
  // Negative w . v = -0.2 * 0.5 = -0.1 clamps to 0.
  EXPECT_EQ(reward_rate(p, w, vecf({0.0f, 0.5f, 0.0f})), 0.0);
  // w . v / |v|_1 = 1e9 clamps to B = 1e6.
  EXPECT_EQ(reward_rate(p, vecf({1e9f, 0.0f, 0.0f}), vecf({1.0f, 0.0f, 0.0f})), 1e6);
  p.reward_clamp = 2.0;
  EXPECT_EQ(reward_rate(p, vecf({3.0f, 0.0f, 0.0f}), vecf({0.5f, 0.0f, 0.0f})), 2.0);  // 1.5/0.5 = 3 -> 2
}

TEST(ModelEquations, GoalVisit) {
  // w += 0.1 v: [0.5, -0.2, 1] + 0.1 [0.2, 0.4, 0] = [0.52, -0.16, 1].
  ModelParams p;
  Eigen::VectorXf w = vecf({0.5f, -0.2f, 1.0f});
  goal_visit(p, w, vecf({0.2f, 0.4f, 0.0f}));
  EXPECT_NEAR(w[0], 0.52, 1e-7);
  EXPECT_NEAR(w[1], -0.16, 1e-7);
  EXPECT_NEAR(w[2], 1.0, 1e-7);
}

TEST(ModelEquations, ReplayAccumulatorLinfAndL2) {
  // vbar(0) = [1, 0.5, 0], vbar(1) = [0.2, 0.4, 0.4], vbar(2) = 0 (adds nothing); tau = 6,
  // exp(-1/6) = 0.846481725.
  const std::vector<Eigen::VectorXf> replayed = {vecf({1.0f, 0.5f, 0.0f}), vecf({0.2f, 0.4f, 0.4f}),
                                                 Eigen::VectorXf::Zero(3)};
  ModelParams p;
  // L-inf: norms 1 and 0.4; 0.846481725 / 0.4 = 2.116204312:
  //   D = [1 + 0.2 * 2.1162043, 0.5 + 0.4 * 2.1162043, 0.4 * 2.1162043] = [1.42324086, 1.34648172, 0.84648172]
  Eigen::VectorXf d = replay_accumulator(p, replayed);
  EXPECT_NEAR(d[0], 1.423240862445307, 1e-6);
  EXPECT_NEAR(d[1], 1.3464817248906142, 1e-6);
  EXPECT_NEAR(d[2], 0.8464817248906142, 1e-6);
  // L2: norms sqrt(1.25) = 1.118033989 and sqrt(0.36) = 0.6:
  //   D = [1/1.118034 + 0.2 * 1.4108029, 0.5/1.118034 + 0.4 * 1.4108029, 0.4 * 1.4108029]
  //     = [1.17658777, 1.01153475, 0.56432115]
  p.replay_norm = ReplayNorm::l2;
  d = replay_accumulator(p, replayed);
  EXPECT_NEAR(d[0], 1.176587765963454, 1e-6);
  EXPECT_NEAR(d[1], 1.011534745427034, 1e-6);
  EXPECT_NEAR(d[2], 0.5643211499270762, 1e-6);
}

TEST(ModelEquations, ApplyReplayMaxAbsNormalisation) {
  // D = [2, -4, 1]: max |D_i| = 4 (the negative entry), w += [0.5, -1, 0.25].
  Eigen::VectorXf w = vecf({0.1f, 0.0f, -0.1f});
  apply_replay(w, vecf({2.0f, -4.0f, 1.0f}));
  EXPECT_NEAR(w[0], 0.6, 1e-7);
  EXPECT_NEAR(w[1], -1.0, 1e-7);
  EXPECT_NEAR(w[2], 0.15, 1e-7);
  apply_replay(w, Eigen::VectorXf::Zero(3));  // nothing replayed: unchanged
  EXPECT_NEAR(w[0], 0.6, 1e-7);
}

TEST(ModelEquations, GraphReplayOnThreeCells) {
  // W[k] = cos(theta_k) A + sin(theta_k) B with A(1,0) = 0.8, B(2,1) = 1, A(0,2) = 0.3,
  // B(0,2) = 0.4. M = max_k W[k]:
  //   M(1,0) = max_k 0.8 cos(theta_k) = 0.8 (east); M(2,1) = max_k sin(theta_k) = 1 (north);
  //   M(0,2) = max_k (0.3 cos + 0.4 sin) = 0.7 * sqrt(0.5) = 0.494974747 (north-east);
  //   every other entry 0 (W[k + 4] = -W[k], so M >= 0 everywhere).
  ModelParams p;
  p.replay_steps = 3;
  Adjacency adj(3);
  adj.a(1, 0) = 0.8f;
  adj.b(2, 1) = 1.0f;
  adj.a(0, 2) = 0.3f;
  adj.b(0, 2) = 0.4f;
  const Eigen::MatrixXf m = max_over_headings(adj);
  EXPECT_FLOAT_EQ(m(1, 0), 0.8f);
  EXPECT_FLOAT_EQ(m(2, 1), 1.0f);
  EXPECT_NEAR(m(0, 2), 0.4949747468, 1e-7);
  EXPECT_EQ(m(0, 1), 0.0f);
  EXPECT_EQ(m(1, 2), 0.0f);
  EXPECT_GE(m.minCoeff(), 0.0f);
  // vbar0 = [1, 0, 0]
  // vbar1 = tanh max(0, M vbar0 + vbar0) = tanh [1, 0.8, 0] = [0.761594156, 0.664036770, 0]
  // vbar2: M vbar1 = [0.494975 * 0, 0.8 * 0.761594156, 1 * 0.664036770] = [0, 0.609275325, 0.664036770]
  //        + vbar1 = [0.761594156, 1.273312095, 0.664036770] -> tanh = [0.642014992, 0.854692794, 0.581043595]
  const auto r = replay_through_graph(p, adj, vecf({1.0f, 0.0f, 0.0f}));
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], vecf({1.0f, 0.0f, 0.0f}));
  EXPECT_NEAR(r[1][0], 0.7615941559557649, 1e-6);
  EXPECT_NEAR(r[1][1], 0.6640367702678491, 1e-6);
  EXPECT_EQ(r[1][2], 0.0f);
  EXPECT_NEAR(r[2][0], 0.6420149920119997, 1e-6);
  EXPECT_NEAR(r[2][1], 0.8546927942333542, 1e-6);
  EXPECT_NEAR(r[2][2], 0.5810435945195442, 1e-6);
  // From cell 2: M vbar0 + vbar0 = [0.494975, 0, 1] -> tanh = [0.458156, 0, 0.761594].
  const auto q = replay_through_graph(p, adj, vecf({0.0f, 0.0f, 1.0f}));
  EXPECT_NEAR(q[1][0], 0.4581558926, 1e-6);
  EXPECT_EQ(q[1][1], 0.0f);
  EXPECT_NEAR(q[1][2], 0.7615941559557649, 1e-6);
}

TEST(ModelEquations, AdjacencyRefusesAGateOutsideTheCosSinSpan) {
  // A gate that is no C cos + S sin (here 1 for east only) cannot be held as A and B.
  ModelParams p;
  Adjacency adj(2);
  Eigen::VectorXf v = vecf({0.5f, 0.0f}), u = vecf({0.1f, 0.2f});
  HeadingArray gate{};
  gate[0] = 1.0;
  EXPECT_THROW(adjacency_update(p, adj, v, {0}, u, {0, 1}, gate), std::invalid_argument);
}

TEST(ModelEquations, TdStep) {
  // w = [0.5, 0.1, 0], v = [0.4, 0.2, 0], v' = [0, 0.3, 0.6], eta = 0.1; w . v = 0.22.
  // First the paper's literal rule, delta = R_next - w . v.
  ModelParams p;
  p.td_prediction = TdPrediction::raw;
  const Eigen::VectorXf v = vecf({0.4f, 0.2f, 0.0f}), v_next = vecf({0.0f, 0.3f, 0.6f});
  // At the goal: R = 1, delta = 0.78, w += 0.078 v = [0.0312, 0.0156, 0] -> [0.5312, 0.1156, 0].
  Eigen::VectorXf w = vecf({0.5f, 0.1f, 0.0f});
  EXPECT_NEAR(td_update(p, w, v, v_next, true), 0.78, 1e-7);
  EXPECT_NEAR(w[0], 0.5312, 1e-7);
  EXPECT_NEAR(w[1], 0.1156, 1e-7);
  EXPECT_EQ(w[2], 0.0f);
  // Elsewhere: R = a(v') = (0.1 * 0.3) / 0.9 = 0.0333333, delta = -0.1866667,
  // w += -0.01866667 v = [-0.00746667, -0.00373333, 0] -> [0.49253333, 0.09626667, 0].
  w = vecf({0.5f, 0.1f, 0.0f});
  EXPECT_NEAR(td_update(p, w, v, v_next, false), 0.03 / 0.9 - 0.22, 1e-7);
  EXPECT_NEAR(w[0], 0.5 - 0.4 * 0.1 * (0.22 - 0.03 / 0.9), 1e-7);
  EXPECT_NEAR(w[0], 0.49253333, 1e-7);
  EXPECT_NEAR(w[1], 0.09626667, 1e-7);
  EXPECT_EQ(w[2], 0.0f);
  // The `normalized` variant predicts with a(v) = 0.22 / 0.6 = 0.3666667:
  // delta = 0.0333333 - 0.3666667 = -0.3333333, w += -0.0333333 v -> [0.4866667, 0.0933333, 0].
  p.td_prediction = TdPrediction::normalized;
  w = vecf({0.5f, 0.1f, 0.0f});
  EXPECT_NEAR(td_update(p, w, v, v_next, false), -1.0 / 3.0, 1e-7);
  EXPECT_NEAR(w[0], 0.4866667, 1e-7);
  EXPECT_NEAR(w[1], 0.0933333, 1e-7);
  EXPECT_EQ(w[2], 0.0f);
  EXPECT_EQ(ModelParams{}.td_prediction, TdPrediction::normalized);
}

TEST(ModelEquations, TdOnAWeaklyActiveStateHeldStill) {
  // One cell at rate 0.5 (|v|_1 = 0.5 < 1, as for most of the medium and large
  // scales' states), v' = v, w = 1: a(v) = 0.5 / 0.5 = 1 = R_next.
  // Literal rule: delta = 1 - 0.5 = 0.5, w += 0.1 * 0.5 * 0.5 = 0.025 -> w = 1.025:
  // each step multiplies w by 1.025, so 100 steps give 1.025^100 = 11.8137. The
  // normalised prediction has delta = 0 and leaves w at 1.
  const Eigen::VectorXf v = vecf({0.5f});
  ModelParams p;
  p.td_prediction = TdPrediction::raw;
  Eigen::VectorXf w = vecf({1.0f});
  EXPECT_NEAR(td_update(p, w, v, v, false), 0.5, 1e-7);
  EXPECT_NEAR(w[0], 1.025, 1e-7);
  for (int i = 1; i < 100; ++i) td_update(p, w, v, v, false);
  EXPECT_NEAR(w[0], std::pow(1.025, 100), 1e-3);
  p.td_prediction = TdPrediction::normalized;
  w = vecf({1.0f});
  for (int i = 0; i < 100; ++i) EXPECT_EQ(td_update(p, w, v, v, false), 0.0);
  EXPECT_EQ(w[0], 1.0f);
}

// ---------------------------------------------------------------- decision (6)

TEST(ModelEquations, ObstacleMaskSectorCentredOnHeading) {
  ModelParams p;  // d_safe 1 m, 45 deg sectors: beams within 22.5 deg (45 beams) of theta_k
  // A close wall (0.5 m) on beams 160..200 (80..100 deg): only the sector of 90 deg
  // ([67.5, 112.5]) holds it. A sector starting at the heading (the authors' code)
  // would also block 45 deg ([45, 90]).
  std::vector<double> ranges(kBeams, 5.0);
  for (int j = 160; j <= 200; ++j) ranges[j] = 0.5;
  SafeMask safe = obstacle_mask(p, ranges);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(safe[k], k != 2) << k;
  // One close beam at 22 deg (beam 44): inside 0's sector, 23 deg from 45 deg: outside 1's.
  ranges.assign(kBeams, 5.0);
  ranges[44] = 0.3;
  safe = obstacle_mask(p, ranges);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(safe[k], k != 0) << k;
  // At 23 deg (beam 46) it belongs to 1's sector only; at exactly 22.5 deg (beam 45) to both.
  ranges[44] = 5.0;
  ranges[46] = 0.3;
  safe = obstacle_mask(p, ranges);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(safe[k], k != 1) << k;
  ranges[46] = 5.0;
  ranges[45] = 0.3;
  safe = obstacle_mask(p, ranges);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(safe[k], k != 0 && k != 1) << k;
  // Across the wrap: 350 deg (beam 700) is 10 deg from 0 deg and 35 deg from 315 deg.
  ranges[45] = 5.0;
  ranges[700] = 0.3;
  safe = obstacle_mask(p, ranges);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(safe[k], k != 0) << k;
  // Exactly d_safe is safe ("below d_safe" is blocked).
  ranges[700] = 1.0;
  safe = obstacle_mask(p, ranges);
  for (int k = 0; k < 8; ++k) EXPECT_TRUE(safe[k]) << k;
}

TEST(ModelEquations, FusionOnAHandMadeTable) {
  ModelParams p;
  // Scale 0: Q = [0, .2, .4, .2, 0, 0, 0, 0], peak 0.4 >= 0.1: valid.
  //   Qn = Q / 0.400001 = [0, .4999988, .9999975, .4999988, 0, 0, 0, 0]
  //   V = .4999988 + .4999988 + .4999988 + .4999988 = 1.9999950
  // Scale 1: peak 0.09 < 0.1: invalid.
  // Scale 2: Q = [1, 0, 0, 0, 0, 0, 0, .5], peak 1: Qn = Q / 1.000001
  //   V = |0 - .999999| + |.4999995 - 0| = 1.4999985 (not wrapped: a wrap would add .4999995)
  // alpha = V / (1.9999950 + 1.4999985 + 1e-6) = [0.57142804, 0, 0.42857167]; dominant 0.
  // fused = [.42857124, .28571331, .57142661, .28571331, 0, 0, 0, .21428562]
  // sum Q cos = .42857124 + (.28571331 - .28571331 + .21428562) cos 45 = 0.58009406
  // sum Q sin = (.28571331 + .28571331 - .21428562) sin 45 + .57142661 = 0.82396343
  // heading = atan2(0.82396343, 0.58009406) = 0.95737152 rad (54.85 deg).
  const std::vector<HeadingArray> q = {{0, 0.2, 0.4, 0.2, 0, 0, 0, 0},
                                       {0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.09},
                                       {1, 0, 0, 0, 0, 0, 0, 0.5}};
  const Fusion f = fuse(p, q);
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.scale_valid, (std::vector<bool>{true, false, true}));
  EXPECT_NEAR(f.qn[0][2], 0.4 / 0.400001, 1e-12);
  EXPECT_NEAR(f.qn[2][7], 0.5 / 1.000001, 1e-12);
  EXPECT_NEAR(f.variation[0], 1.9999950000125002, 1e-12);
  EXPECT_EQ(f.variation[1], 0.0);
  EXPECT_NEAR(f.variation[2], 1.4999985000015001, 1e-12);
  EXPECT_NEAR(f.alpha[0], 0.5714280408167784, 1e-12);
  EXPECT_EQ(f.alpha[1], 0.0);
  EXPECT_NEAR(f.alpha[2], 0.42857167346848685, 1e-12);
  const double fused[8] = {0.42857124489724197, 0.28571330612512397, 0.5714266122502479, 0.28571330612512397, 0, 0, 0,
                           0.21428562244862098};
  for (int k = 0; k < 8; ++k) EXPECT_NEAR(f.fused[k], fused[k], 1e-12) << k;
  EXPECT_NEAR(f.heading, 0.9573715209435825, 1e-12);
  EXPECT_EQ(f.dominant, 0);
  // Leaving scale 0 out: scale 2 alone, alpha = 1.4999985 / 1.4999995, dominant 2.
  const Fusion g = fuse(p, q, {false, true, true});
  EXPECT_EQ(g.dominant, 2);
  EXPECT_NEAR(g.alpha[2], 1.4999985000015001 / (1.4999985000015001 + 1e-6), 1e-12);
  // Heading of Qn2 alone: atan2(-.5 sin 45, 1 + .5 cos 45) = atan2(-0.35355, 1.35355) = -0.25575 rad.
  EXPECT_NEAR(g.heading, std::atan2(-0.5 * std::sin(kPiD / 4), 1 + 0.5 * std::cos(kPiD / 4)), 1e-12);
}

TEST(ModelEquations, FusionValidityThresholdAndNoValidScale) {
  ModelParams p;
  // Exactly 0.1 is valid (max Q >= 0.1).
  const Fusion f = fuse(p, {{0.1, 0, 0, 0, 0, 0, 0, 0}});
  EXPECT_TRUE(f.valid);
  EXPECT_EQ(f.dominant, 0);
  EXPECT_NEAR(f.heading, 0.0, 1e-15);
  const Fusion g = fuse(p, {{0.0999, 0.05, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0}});
  EXPECT_FALSE(g.valid);
  EXPECT_EQ(g.dominant, -1);
  // A valid but flat table (V = 0, fused Q = 0) names no heading: reported as no decision.
  const Fusion h = fuse(p, {{0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5}});
  EXPECT_TRUE(h.scale_valid[0]);
  EXPECT_FALSE(h.valid);
  EXPECT_EQ(h.dominant, -1);
}

// ---------------------------------------------------------------- parameters

TEST(ModelParams, DefaultsMatchDocsModelMd) {
  const ModelParams p;
  EXPECT_EQ(p.hd_rate, HdRate::heading);
  EXPECT_EQ(p.bvc_distances, 50);
  EXPECT_EQ(p.bvc_max_distance, 25.0);
  EXPECT_EQ(p.sigma_theta_deg, 1.0);
  EXPECT_EQ(p.r_p, 0.5);
  EXPECT_EQ(p.g_pb, 0.3);
  EXPECT_EQ(p.g_pp, 0.5);
  EXPECT_EQ(p.psi, 1.0);
  EXPECT_EQ(p.pb_density, 0.25);
  EXPECT_EQ(p.r_w, 0.096);
  EXPECT_NEAR(p.alpha_pb, std::sqrt(0.5), 1e-16);
  EXPECT_EQ(p.r_m, 0.032);
  EXPECT_EQ(p.r_pp, 1.0);
  EXPECT_EQ(p.stdp_gate, StdpGate::trace);
  EXPECT_EQ(p.trace_floor, 1e-6);
  EXPECT_EQ(p.reward_init_sigma, 1e-4);
  EXPECT_EQ(p.reward_epsilon, 1e-4);
  EXPECT_EQ(p.reward_clamp, 1e6);
  EXPECT_EQ(p.goal_visit_rate, 0.1);
  EXPECT_EQ(p.replay_steps, 20);
  EXPECT_EQ(p.replay_tau, 6.0);
  EXPECT_EQ(p.replay, ReplayMode::graph);
  EXPECT_EQ(p.replay_norm, ReplayNorm::linf);
  EXPECT_EQ(p.td_rate, 0.1);
  EXPECT_EQ(p.segment_steps, 10);
  EXPECT_EQ(p.explore_turn_sigma_deg, 30.0);
  EXPECT_EQ(p.decision_steps, 10);
  EXPECT_EQ(p.d_safe, 1.0);
  EXPECT_EQ(p.obstacle_sector_deg, 45.0);
  EXPECT_EQ(p.validity_threshold, 0.1);
  EXPECT_EQ(p.loop_limit, 5);
  EXPECT_EQ(p.loop_window, 10);
  EXPECT_EQ(p.loop_escape_segments, 5);
  EXPECT_EQ(p.scale_cooldown, ScaleCooldown::off);
  EXPECT_EQ(p.scale_cooldown_decisions, 20);
  EXPECT_EQ(p.explore_speed, 16.0);
  EXPECT_EQ(p.exploit_speed, 8.0);
  EXPECT_NO_THROW(validate(p));
  const auto scales = default_scales(p);
  ASSERT_EQ(scales.size(), 3u);
  EXPECT_EQ(scales[0].name, "small");
  EXPECT_EQ(scales[0].params.sigma_r, 0.5);
  EXPECT_EQ(scales[0].params.place_cells, 2000);
  EXPECT_EQ(scales[1].params.sigma_r, 2.0);
  EXPECT_EQ(scales[1].params.place_cells, 500);
  EXPECT_EQ(scales[2].params.sigma_r, 4.0);
  EXPECT_EQ(scales[2].params.place_cells, 250);
  EXPECT_EQ(default_strategies().size(), 4u);
}

// The options of an enum parameter, read from its error message ("one of a | b, got").
std::vector<std::string> enum_options(const std::string& name) {
  ModelParams p;
  try {
    set_param(p, name, "no-such-option");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    const auto from = msg.find("one of ");
    if (from == std::string::npos) return {};
    const auto to = msg.find(", got", from);
    std::vector<std::string> out;
    std::string list = msg.substr(from + 7, to - from - 7);
    for (std::size_t pos = 0;;) {
      const auto bar = list.find(" | ", pos);
      out.push_back(list.substr(pos, bar == std::string::npos ? std::string::npos : bar - pos));
      if (bar == std::string::npos) break;
      pos = bar + 3;
    }
    return out;
  }
  return {};
}

std::vector<std::string> all_values(const ModelParams& p) {
  std::vector<std::string> out;
  for (const auto& n : param_names()) out.push_back(get_param(p, n));
  return out;
}

TEST(ModelParams, EveryNameRoundTripsAndTouchesOnlyItself) {
  const auto& names = param_names();
  ASSERT_GE(names.size(), 40u);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  const ModelParams base;
  const auto base_values = all_values(base);
  for (std::size_t n = 0; n < names.size(); ++n) {
    const std::string& name = names[n];
    SCOPED_TRACE(name);
    // The default's text sets the same value back.
    ModelParams p;
    set_param(p, name, get_param(base, name));
    EXPECT_EQ(all_values(p), base_values);
    // A new value: read back, and no other parameter moves.
    std::vector<std::string> values;
    const auto options = enum_options(name);
    if (!options.empty()) {
      values = options;
    } else if (get_param(base, name).find_first_of(".e") == std::string::npos && name != "alpha_pb") {
      values = {"7", "3"};  // an integer parameter (or a whole-number double)
    } else {
      values = {"0.375", "0.12345678901234568", "3"};
    }
    for (const auto& value : values) {
      ModelParams q;
      set_param(q, name, value);
      EXPECT_EQ(get_param(q, name), value);
      auto got = all_values(q);
      auto expected = base_values;
      got[n] = expected[n] = "";
      EXPECT_EQ(got, expected);
    }
  }
}

TEST(ModelParams, FullDoublePrecisionRoundTrips) {
  ModelParams p;
  set_param(p, "alpha_pb", get_param(ModelParams{}, "alpha_pb"));
  EXPECT_EQ(p.alpha_pb, ModelParams{}.alpha_pb);
  set_param(p, "r_w", "0.1");
  EXPECT_EQ(p.r_w, 0.1);
  EXPECT_EQ(std::stod(get_param(p, "r_w")), 0.1);
}

TEST(ModelParams, UnknownNamesAndBadValuesThrowWithTheName) {
  ModelParams p;
  auto message = [&](const std::string& name, const std::string& value) -> std::string {
    try {
      set_param(p, name, value);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  for (const std::string name : {"no_such_parameter", "sigma", ""}) {
    const std::string msg = message(name, "1");
    EXPECT_NE(msg, "") << name;
    EXPECT_NE(msg.find(name + ":"), std::string::npos) << msg;
    EXPECT_THROW(get_param(p, name), std::invalid_argument);
    EXPECT_THROW(is_scale_param(name), std::invalid_argument);
  }
  for (const auto& name : param_names()) {
    for (const std::string bad : {"abc", "", "1x", "nan", "inf", "1.5.2"}) {
      const std::string msg = message(name, bad);
      EXPECT_NE(msg, "") << name << " accepted '" << bad << "'";
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
    }
  }
  // Integers do not take fractions.
  for (const std::string name : {"bvc_distances", "place_cells", "replay_steps", "segment_steps"}) {
    EXPECT_NE(message(name, "2.5").find(name), std::string::npos) << name;
  }
  // Values that parse but are impossible are caught by validate, by name.
  ModelParams q;
  set_param(q, "sigma_r", "-1");
  try {
    validate(q);
    ADD_FAILURE() << "validate accepted sigma_r = -1";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sigma_r"), std::string::npos);
  }
  EXPECT_TRUE(is_scale_param("sigma_r"));
  EXPECT_TRUE(is_scale_param("place_cells"));
  EXPECT_FALSE(is_scale_param("r_w"));
}

}  // namespace
}  // namespace msnav::model

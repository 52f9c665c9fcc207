// The simulated Create: kinematics of straight driving and turns, walls, bumpers,
// and bit-identical results when worlds step in parallel threads.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "common/angles.h"
#include "common/rng.h"
#include "sim/simulation.h"
#include "test_util.h"

namespace msnav {
namespace {

double distance_per_step(double wheel_speed) {
  sim::Simulation s(test::paper_world("env1_open"), {});
  s.place({-8, 0, 0});
  const auto a = s.pose();
  for (int i = 0; i < 100; ++i) s.drive_step(wheel_speed);
  const auto b = s.pose();
  EXPECT_NEAR(b.y, a.y, 1e-3);
  EXPECT_NEAR(wrap_angle(b.heading - a.heading), 0.0, 1e-3);
  return std::hypot(b.x - a.x, b.y - a.y) / 100.0;
}

TEST(Simulation, StraightDrivingCoversTheExpectedDistancePerStep) {
  // 16 rad/s * 0.031 m * 0.192 s = 0.0952 m; 8 rad/s gives 0.0476 m.
  EXPECT_NEAR(distance_per_step(16.0), 0.095232, 0.02 * 0.095232);
  EXPECT_NEAR(distance_per_step(8.0), 0.047616, 0.02 * 0.047616);
}

TEST(Simulation, InPlaceTurnEndsWithinOneDegree) {
  sim::Simulation s(test::paper_world("env1_open"), {});
  s.place({0, 0, 0});
  Rng rng(7);
  for (int i = 0; i < 50; ++i) {
    const double target = rng.uniform(-kPi, kPi);
    const auto before = s.pose();
    const double seconds = s.turn_to(target, 8.0);
    const auto after = s.pose();
    EXPECT_LT(std::abs(wrap_angle(after.heading - target)), deg_to_rad(1.0)) << "turn " << i;
    EXPECT_LT(std::hypot(after.x - before.x, after.y - before.y), 0.01);  // in place
    EXPECT_GT(seconds, 0.0);
  }
}

TEST(Simulation, DrivingIntoAWallStaysInsideAndPressesTheBumper) {
  const auto world = test::paper_world("env1_open");
  sim::Simulation s(world, {});
  s.place({8.0, 0.0, 0.3});  // towards the east wall, slightly angled
  bool bumped = false;
  for (int i = 0; i < 10000; ++i) {
    s.drive_step(16.0);
    bumped = s.take_bumper() || bumped;
    const auto p = s.pose();
    ASSERT_LT(std::abs(p.x), 10.0) << "step " << i;
    ASSERT_LT(std::abs(p.y), 10.0) << "step " << i;
  }
  EXPECT_TRUE(bumped);
  EXPECT_TRUE(s.bumper_now());
}

TEST(Simulation, NoBumperInTheOpen) {
  sim::Simulation s(test::paper_world("env1_open"), {});
  s.place({-5, -5, 0.5});
  for (int i = 0; i < 50; ++i) s.drive_step(16.0);
  EXPECT_FALSE(s.take_bumper());
}

std::vector<double> random_drive(const sim::WorldSpec& w, std::uint64_t seed) {
  sim::Simulation s(w, {});
  Rng rng(seed);
  std::vector<double> out;
  for (int i = 0; i < 400; ++i) {
    if (i % 10 == 0 || s.take_bumper()) s.turn_to(rng.uniform(-kPi, kPi), 8.0);
    s.drive_step(16.0);
    const auto p = s.pose();
    out.insert(out.end(), {p.x, p.y, p.heading});
  }
  return out;
}

TEST(Simulation, ParallelWorldsAreBitIdenticalToSequentialOnes) {
  const auto w1 = test::paper_world("env2_one_obstacle");
  const auto w2 = test::paper_world("env4_occluded_goal");
  const auto seq1 = random_drive(w1, 1), seq2 = random_drive(w2, 2);
  std::vector<double> par1, par2;
  std::thread t1([&] { par1 = random_drive(w1, 1); });
  std::thread t2([&] { par2 = random_drive(w2, 2); });
  t1.join();
  t2.join();
  ASSERT_EQ(seq1.size(), par1.size());
  for (std::size_t i = 0; i < seq1.size(); ++i) {
    ASSERT_EQ(seq1[i], par1[i]) << i;
    ASSERT_EQ(seq2[i], par2[i]) << i;
  }
}

}  // namespace
}  // namespace msnav

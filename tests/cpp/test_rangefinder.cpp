// The rangefinder against an independent computation: each beam intersected with
// every edge segment of every rectangle (arena boundary and obstacles).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "common/angles.h"
#include "common/rng.h"
#include "sim/rangefinder.h"
#include "test_util.h"

namespace msnav {
namespace {

// Distance along (dx, dy) from p to segment a-b, or +inf.
double ray_segment(double px, double py, double dx, double dy, double ax, double ay, double bx, double by) {
  const double ex = bx - ax, ey = by - ay;
  const double den = dx * ey - dy * ex;
  if (std::abs(den) < 1e-15) return std::numeric_limits<double>::infinity();
  const double t = ((ax - px) * ey - (ay - py) * ex) / den;
  const double u = ((ax - px) * dy - (ay - py) * dx) / den;
  if (t < 0 || u < 0 || u > 1) return std::numeric_limits<double>::infinity();
  return t;
}

double reference_range(const sim::WorldSpec& w, double px, double py, double angle) {
  const double dx = std::cos(angle), dy = std::sin(angle);
  const double hx = 0.5 * w.size_x, hy = 0.5 * w.size_y;
  const double ax[4] = {-hx, hx, hx, -hx}, ay[4] = {-hy, -hy, hy, hy};
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) best = std::min(best, ray_segment(px, py, dx, dy, ax[i], ay[i], ax[(i + 1) % 4], ay[(i + 1) % 4]));
  for (const auto& wall : w.walls) {
    double xs[4], ys[4];
    sim::wall_corners(wall, xs, ys);
    for (int i = 0; i < 4; ++i) best = std::min(best, ray_segment(px, py, dx, dy, xs[i], ys[i], xs[(i + 1) % 4], ys[(i + 1) % 4]));
  }
  return std::min(best, 30.0);
}

TEST(Rangefinder, MatchesSegmentIntersectionInEveryPaperWorld) {
  for (const char* name : test::kPaperWorlds) {
    const sim::WorldSpec w = test::paper_world(name);
    sim::Rangefinder rf(w, {});
    Rng rng(42);
    std::vector<double> ranges(720);
    int poses = 0;
    while (poses < 300) {
      const double x = rng.uniform(-10, 10), y = rng.uniform(-10, 10);
      if (sim::point_blocked(w, x, y, 0.2)) continue;
      ++poses;
      rf.scan(x, y, ranges);
      for (int j = 0; j < 720; ++j) {
        ASSERT_NEAR(ranges[j], reference_range(w, x, y, kTwoPi * j / 720), 1e-6)
            << name << " pose (" << x << ", " << y << ") beam " << j;
      }
    }
  }
}

TEST(Rangefinder, BeamOrderIsAllocentricCounterClockwiseFromEast) {
  const sim::WorldSpec w = test::paper_world("env1_open");
  sim::Rangefinder rf(w, {});
  std::vector<double> r(720);
  rf.scan(2.0, -3.0, r);
  EXPECT_NEAR(r[0], 8.0, 1e-12);     // east wall at x = 10
  EXPECT_NEAR(r[180], 13.0, 1e-12);  // north wall at y = 10
  EXPECT_NEAR(r[360], 12.0, 1e-12);  // west
  EXPECT_NEAR(r[540], 7.0, 1e-12);   // south
  EXPECT_NEAR(r[90], 8.0 * std::sqrt(2.0), 1e-9);  // north-east: hits x = 10 at y = 5
  EXPECT_DOUBLE_EQ(rf.beam_angle(360), kPi);
}

TEST(Rangefinder, RotatedWallSeenFaceOn) {
  // env2's centre wall runs along yaw 45 through the origin: from (-2, 2) the beam at
  // -45 deg (beam 630 of 720) meets its face at distance |(-2,2)| - thickness/2.
  const sim::WorldSpec w = test::paper_world("env2_one_obstacle");
  sim::Rangefinder rf(w, {});
  std::vector<double> r(720);
  rf.scan(-2.0, 2.0, r);
  EXPECT_NEAR(r[630], std::sqrt(8.0) - 0.2, 1e-12);
}

}  // namespace
}  // namespace msnav

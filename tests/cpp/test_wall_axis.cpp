// The thin lines along the extended axes of env3's and env4's 45-degree walls in the
// maps (docs/model-notes.md, "Lines along the walls' axes"): they are the model, not the
// map grid or the rangefinder. From a point on a wall's axis beyond its end, the BVCs
// tuned to the axis direction (45 deg is one of the 8 BVC directions) see the wall's end
// face; from outside the strip the wall's thickness spans, they do not. The strip is as
// wide as the wall, whatever the grid.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "common/angles.h"
#include "model/boundary_vector_cells.h"
#include "model/params.h"
#include "sim/rangefinder.h"
#include "test_util.h"

namespace msnav {
namespace {

constexpr double kBeforeEnd = 3.75;  // m along the axis in front of the wall's end face

struct AxisFrame {
  double ex, ey;  // centre of the wall's end face
  double ax, ay;  // unit vector along the wall, towards its centre
  double nx, ny;  // unit normal
  double length, thickness;
};

AxisFrame lower_end(const sim::Wall& w) {
  const double ax = std::cos(w.yaw), ay = std::sin(w.yaw);
  return {w.cx - 0.5 * w.length * ax, w.cy - 0.5 * w.length * ay, ax, ay, -ay, ax, w.length, w.thickness};
}

// The point kBeforeEnd in front of the end face, `across` m off the axis.
void point(const AxisFrame& f, double across, double& x, double& y) {
  x = f.ex - kBeforeEnd * f.ax + across * f.nx;
  y = f.ey - kBeforeEnd * f.ay + across * f.ny;
}

TEST(WallAxis, RangefinderSeesTheEndFaceOnlyFromTheStripTheWallSpans) {
  for (const char* name : {"env3_two_obstacles", "env4_occluded_goal"}) {
    const sim::WorldSpec w = test::paper_world(name);
    const AxisFrame f = lower_end(w.walls[0]);
    sim::Rangefinder rf(w, {});
    const int along = static_cast<int>(std::lround(w.walls[0].yaw / kTwoPi * 720));  // beam 90
    ASSERT_NEAR(rf.beam_angle(along), w.walls[0].yaw, 1e-12);
    std::vector<double> r(720);
    double x, y;
    for (double across : {0.0, 0.1, -0.1, 0.19, -0.19}) {  // on the axis (a grid point there) and beside it
      point(f, across, x, y);
      rf.scan(x, y, r);
      EXPECT_NEAR(r[along], kBeforeEnd, 1e-9) << name << " across " << across;
    }
    point(f, 0.0, x, y);
    rf.scan(x, y, r);
    // The face subtends +-atan(0.2 / 3.75) = +-3.05 deg: beams along +-6 (0.5 deg each) hit
    // it at kBeforeEnd / cos(angle); the 7th does not.
    for (int k = -6; k <= 6; ++k)
      EXPECT_NEAR(r[along + k], kBeforeEnd / std::cos(deg_to_rad(0.5 * k)), 1e-9) << name << " beam " << along + k;
    EXPECT_GT(r[along + 7], kBeforeEnd + f.length);
    EXPECT_GT(r[along - 7], kBeforeEnd + f.length);
    for (double across : {0.25, -0.25}) {  // outside the strip the axis beam passes the wall
      point(f, across, x, y);
      rf.scan(x, y, r);
      EXPECT_GT(r[along], kBeforeEnd + f.length) << name << " across " << across;
    }
  }
}

TEST(WallAxis, AxisBvcIsARidgeAsWideAsTheWall) {
  const sim::WorldSpec w = test::paper_world("env3_two_obstacles");
  const AxisFrame f = lower_end(w.walls[0]);
  sim::Rangefinder rf(w, {});
  model::ModelParams p;
  p.sigma_r = 4.0;  // the large scale
  model::BoundaryVectorCells bvcs(p, 720);
  const int k45 = 1;  // preferred direction 45 deg, along the wall
  ASSERT_NEAR(bvcs.preferred_direction(k45), w.walls[0].yaw, 1e-12);
  const int m = static_cast<int>(std::lround(kBeforeEnd / bvcs.preferred_distance(1)));  // 3.57 m
  std::vector<double> r(720);
  Eigen::VectorXf rates;
  auto rate = [&](double across) {  // the BVC at 45 deg and the end face's distance
    double x, y;
    point(f, across, x, y);
    rf.scan(x, y, r);
    bvcs.rates(r, rates);
    return static_cast<double>(rates[k45 * bvcs.distances() + m]);
  };
  const double on_axis = rate(0.0);
  ASSERT_GT(on_axis, 0.0);
  // A ridge centred on the axis, half its height at about +-0.2 m: 0.4 m wide, the wall's
  // thickness, on any grid (8 cells of a 0.05 m grid, 1.6 of a 0.25 m grid).
  for (double across : {-0.1, -0.05, 0.05, 0.1}) EXPECT_GT(rate(across) / on_axis, 0.85) << across;
  for (double across : {-0.16, 0.16}) EXPECT_GT(rate(across) / on_axis, 0.5) << across;
  for (double across : {-0.25, 0.25}) EXPECT_LT(rate(across) / on_axis, 0.5) << across;
  for (double across : {-0.4, 0.4}) EXPECT_LT(rate(across) / on_axis, 0.15) << across;
  EXPECT_NEAR(rate(0.1), rate(-0.1), 1e-3 * on_axis);  // symmetric about the axis
}

}  // namespace
}  // namespace msnav

#include "sim/rangefinder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/angles.h"

namespace msnav::sim {

Rangefinder::Rangefinder(const WorldSpec& world, const RangefinderParams& params)
    : params_(params), half_x_(0.5 * world.size_x), half_y_(0.5 * world.size_y) {
  const int n = params_.beams;
  std::vector<double> dir_x(n), dir_y(n);
  face_x_.resize(n);
  face_y_.resize(n);
  inv_dx_.resize(n);
  inv_dy_.resize(n);
  for (int j = 0; j < n; ++j) {
    dir_x[j] = std::cos(beam_angle(j));
    dir_y[j] = std::sin(beam_angle(j));
    face_x_[j] = dir_x[j] >= 0 ? half_x_ : -half_x_;
    face_y_[j] = dir_y[j] >= 0 ? half_y_ : -half_y_;
    inv_dx_[j] = 1.0 / dir_x[j];
    inv_dy_[j] = 1.0 / dir_y[j];
  }
  for (const Wall& w : world.walls) {
    Box b{w.cx, w.cy, std::cos(w.yaw), std::sin(w.yaw), 0.5 * w.length, 0.5 * w.thickness, {}, {}};
    b.inv_ux.resize(n);
    b.inv_uy.resize(n);
    for (int j = 0; j < n; ++j) {
      b.inv_ux[j] = 1.0 / (b.c * dir_x[j] + b.s * dir_y[j]);
      b.inv_uy[j] = 1.0 / (-b.s * dir_x[j] + b.c * dir_y[j]);
    }
    boxes_.push_back(std::move(b));
  }
}

double Rangefinder::beam_angle(int j) const { return kTwoPi * j / params_.beams; }

void Rangefinder::scan(double x, double y, std::span<double> out) const {
  // Exit through the arena's inner boundary, then a slab test (in the box frame) per
  // obstacle box, a box at a time over all beams so the loops vectorise. Directions
  // are reciprocals: a zero component gives infinite slab bounds, and a NaN from
  // 0 * inf fails the t0 <= t1 test.
  const int n = params_.beams;
  double* t = out.data();
  for (int j = 0; j < n; ++j) t[j] = std::min((face_x_[j] - x) * inv_dx_[j], (face_y_[j] - y) * inv_dy_[j]);
  for (const Box& b : boxes_) {
    const double ox = b.c * (x - b.cx) + b.s * (y - b.cy);
    const double oy = -b.s * (x - b.cx) + b.c * (y - b.cy);
    const double* iux = b.inv_ux.data();
    const double* iuy = b.inv_uy.data();
    for (int j = 0; j < n; ++j) {
      const double ax = (-b.hl - ox) * iux[j], cx = (b.hl - ox) * iux[j];
      const double ay = (-b.ht - oy) * iuy[j], cy = (b.ht - oy) * iuy[j];
      const double t0 = std::max(std::max(std::min(ax, cx), std::min(ay, cy)), 0.0);
      const double t1 = std::min(std::min(std::max(ax, cx), std::max(ay, cy)), t[j]);
      t[j] = t0 <= t1 ? t0 : t[j];
    }
  }
  for (int j = 0; j < n; ++j) t[j] = std::clamp(t[j], params_.min_range, params_.max_range);
}

double Rangefinder::cast(double x, double y, double dx, double dy) const {
  // The same arithmetic as scan(), for one direction.
  const double idx = 1.0 / dx, idy = 1.0 / dy;
  double t = std::min(((dx >= 0 ? half_x_ : -half_x_) - x) * idx, ((dy >= 0 ? half_y_ : -half_y_) - y) * idy);
  for (const Box& b : boxes_) {
    const double ox = b.c * (x - b.cx) + b.s * (y - b.cy);
    const double oy = -b.s * (x - b.cx) + b.c * (y - b.cy);
    const double iux = 1.0 / (b.c * dx + b.s * dy), iuy = 1.0 / (-b.s * dx + b.c * dy);
    const double ax = (-b.hl - ox) * iux, cx = (b.hl - ox) * iux;
    const double ay = (-b.ht - oy) * iuy, cy = (b.ht - oy) * iuy;
    const double t0 = std::max(std::max(std::min(ax, cx), std::min(ay, cy)), 0.0);
    const double t1 = std::min(std::min(std::max(ax, cx), std::max(ay, cy)), t);
    t = t0 <= t1 ? t0 : t;
  }
  return std::clamp(t, params_.min_range, params_.max_range);
}

void Rangefinder::scan_rotated(double x, double y, double rotation, std::span<double> out) const {
  if (rotation == 0.0) return scan(x, y, out);
  for (int j = 0; j < params_.beams; ++j) {
    const double a = beam_angle(j) + rotation;
    out[j] = cast(x, y, std::cos(a), std::sin(a));
  }
}

}  // namespace msnav::sim

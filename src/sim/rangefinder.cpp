#include "sim/rangefinder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/angles.h"

namespace msnav::sim {

Rangefinder::Rangefinder(const WorldSpec& world, const RangefinderParams& params)
    : params_(params), half_x_(0.5 * world.size_x), half_y_(0.5 * world.size_y) {
  const int n = params_.beams;
  cos_.resize(n);
  sin_.resize(n);
  face_x_.resize(n);
  face_y_.resize(n);
  inv_dx_.resize(n);
  inv_dy_.resize(n);
  for (int j = 0; j < n; ++j) {
    cos_[j] = std::cos(beam_angle(j));
    sin_[j] = std::sin(beam_angle(j));
    face_x_[j] = cos_[j] >= 0 ? half_x_ : -half_x_;
    face_y_[j] = sin_[j] >= 0 ? half_y_ : -half_y_;
    inv_dx_[j] = 1.0 / cos_[j];
    inv_dy_[j] = 1.0 / sin_[j];
  }
  for (const Wall& w : world.walls) {
    Box b{w.cx, w.cy, std::cos(w.yaw), std::sin(w.yaw), 0.5 * w.length, 0.5 * w.thickness, {}, {}};
    b.inv_ux.resize(n);
    b.inv_uy.resize(n);
    for (int j = 0; j < n; ++j) {
      b.inv_ux[j] = 1.0 / (b.c * cos_[j] + b.s * sin_[j]);
      b.inv_uy[j] = 1.0 / (-b.s * cos_[j] + b.c * sin_[j]);
    }
    boxes_.push_back(std::move(b));
  }
}

double Rangefinder::beam_angle(int j) const { return kTwoPi * j / params_.beams; }

double Rangefinder::cast(double x, double y, double dx, double dy) const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  // Exit through the arena's inner boundary.
  double t = inf;
  if (dx > 0) t = std::min(t, (half_x_ - x) / dx);
  if (dx < 0) t = std::min(t, (-half_x_ - x) / dx);
  if (dy > 0) t = std::min(t, (half_y_ - y) / dy);
  if (dy < 0) t = std::min(t, (-half_y_ - y) / dy);
  // Entry into each obstacle box (slab test in the box frame).
  for (const Box& b : boxes_) {
    const double ox = b.c * (x - b.cx) + b.s * (y - b.cy);
    const double oy = -b.s * (x - b.cx) + b.c * (y - b.cy);
    const double ux = b.c * dx + b.s * dy;
    const double uy = -b.s * dx + b.c * dy;
    double t0 = 0.0, t1 = t;
    if (ux != 0.0) {
      double a = (-b.hl - ox) / ux, c = (b.hl - ox) / ux;
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
    } else if (std::abs(ox) > b.hl) {
      continue;
    }
    if (uy != 0.0) {
      double a = (-b.ht - oy) / uy, c = (b.ht - oy) / uy;
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
    } else if (std::abs(oy) > b.ht) {
      continue;
    }
    if (t0 <= t1) t = t0;
  }
  return std::clamp(t, params_.min_range, params_.max_range);
}

void Rangefinder::scan(double x, double y, std::span<double> out) const {
  // The same slab tests as `cast`, a box at a time over all beams (so the loops
  // vectorise), with reciprocal directions: a zero component gives infinite slab
  // bounds, and a NaN from 0 * inf fails the t0 <= t1 test.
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

}  // namespace msnav::sim

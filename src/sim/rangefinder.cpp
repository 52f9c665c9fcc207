#include "sim/rangefinder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/angles.h"

namespace msnav::sim {

Rangefinder::Rangefinder(const WorldSpec& world, const RangefinderParams& params)
    : params_(params), half_x_(0.5 * world.size_x), half_y_(0.5 * world.size_y) {
  for (const Wall& w : world.walls) {
    boxes_.push_back({w.cx, w.cy, std::cos(w.yaw), std::sin(w.yaw), 0.5 * w.length, 0.5 * w.thickness});
  }
  cos_.resize(params_.beams);
  sin_.resize(params_.beams);
  for (int j = 0; j < params_.beams; ++j) {
    cos_[j] = std::cos(beam_angle(j));
    sin_[j] = std::sin(beam_angle(j));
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
  for (int j = 0; j < params_.beams; ++j) out[j] = cast(x, y, cos_[j], sin_[j]);
}

}  // namespace msnav::sim

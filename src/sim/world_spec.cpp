#include "sim/world_spec.h"

#include <cmath>

namespace msnav::sim {

bool point_in_wall(const Wall& w, double x, double y, double margin) {
  const double c = std::cos(w.yaw), s = std::sin(w.yaw);
  const double dx = x - w.cx, dy = y - w.cy;
  const double along = c * dx + s * dy;
  const double across = -s * dx + c * dy;
  return std::abs(along) <= 0.5 * w.length + margin && std::abs(across) <= 0.5 * w.thickness + margin;
}

bool point_blocked(const WorldSpec& world, double x, double y, double margin) {
  if (std::abs(x) > 0.5 * world.size_x - margin || std::abs(y) > 0.5 * world.size_y - margin) return true;
  for (const Wall& w : world.walls) {
    if (point_in_wall(w, x, y, margin)) return true;
  }
  return false;
}

void wall_corners(const Wall& w, double xs[4], double ys[4]) {
  const double c = std::cos(w.yaw), s = std::sin(w.yaw);
  const double hl = 0.5 * w.length, ht = 0.5 * w.thickness;
  const double al[4] = {-hl, hl, hl, -hl};
  const double ac[4] = {-ht, -ht, ht, ht};
  for (int i = 0; i < 4; ++i) {
    xs[i] = w.cx + c * al[i] - s * ac[i];
    ys[i] = w.cy + s * al[i] + c * ac[i];
  }
}

}  // namespace msnav::sim

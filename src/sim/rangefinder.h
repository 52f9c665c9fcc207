#pragma once
// The 720-beam planar rangefinder, as an exact 2D ray-vs-box intersection with the
// arena's walls. Beam j points at world angle 2*pi*j/beams (an allocentric scan).
#include <span>
#include <vector>

#include "sim/world_spec.h"

namespace msnav::sim {

struct RangefinderParams {
  int beams = 720;
  double max_range = 30.0;
  double min_range = 0.01;
};

class Rangefinder {
 public:
  Rangefinder(const WorldSpec& world, const RangefinderParams& params);

  int beams() const { return params_.beams; }
  const RangefinderParams& params() const { return params_; }
  double beam_angle(int j) const;

  // Ranges from the point (x, y); `out` has beams() entries. No hit gives max_range.
  void scan(double x, double y, std::span<double> out) const;
  // The same with every beam turned by `rotation` (rad): beam j at 2*pi*j/beams +
  // rotation. Slower (directions computed per call); rotation 0 equals scan().
  void scan_rotated(double x, double y, double rotation, std::span<double> out) const;

 private:
  // One beam's range along the unit direction (dx, dy).
  double cast(double x, double y, double dx, double dy) const;
  struct Box {
    double cx, cy, c, s, hl, ht;
    std::vector<double> inv_ux, inv_uy;  // per beam: 1 / direction in the box frame
  };
  RangefinderParams params_;
  double half_x_, half_y_;
  std::vector<Box> boxes_;
  // Per beam, for `scan`: the arena face it leaves through on each axis, and the
  // reciprocal direction (infinite along an axis it is parallel to).
  std::vector<double> face_x_, face_y_, inv_dx_, inv_dy_;
};

}  // namespace msnav::sim

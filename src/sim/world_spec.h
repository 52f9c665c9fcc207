#pragma once
// The geometry of an arena: what the simulator builds and the rangefinder sees.
#include <string>
#include <vector>

namespace msnav::sim {

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;  // radians, counter-clockwise from +x
};

// A thin obstacle wall: a box of `length` along `yaw` and `thickness` across it.
struct Wall {
  double cx = 0.0;
  double cy = 0.0;
  double length = 0.0;
  double thickness = 0.0;
  double yaw = 0.0;  // radians
  double height = 1.0;
};

struct Goal {
  double x = 0.0;
  double y = 0.0;
  double radius = 0.5;
};

struct WorldSpec {
  std::string name;
  double size_x = 20.0;  // inner faces of the boundary walls at +-size_x/2
  double size_y = 20.0;
  double wall_height = 0.5;
  std::vector<Wall> walls;
  Pose2 start;
  Goal goal;
  Pose2 goal_discovery_start;
};

// True if (x, y) lies inside wall `w` grown by `margin` on every side.
bool point_in_wall(const Wall& w, double x, double y, double margin = 0.0);
// True if (x, y) lies inside any obstacle (grown by margin) or outside the arena (shrunk by margin).
bool point_blocked(const WorldSpec& world, double x, double y, double margin = 0.0);
// The four corners of a wall's footprint, counter-clockwise.
void wall_corners(const Wall& w, double xs[4], double ys[4]);

}  // namespace msnav::sim

#pragma once
// One simulated trial's physical world: the arena's walls and an iRobot Create (a
// chassis, two motorised wheel hinges, two frictionless casters) in ODE, with its
// rangefinder, compass and bumpers. Owns every ODE object it uses, its threading
// implementation included, so that worlds in different threads share no state.
#include <cstdint>
#include <memory>
#include <span>

#include <ode/common.h>

#include "common/rng.h"
#include "sim/rangefinder.h"
#include "sim/world_spec.h"

namespace msnav::sim {

struct RobotParams {
  double body_radius = 0.1675;
  double body_height = 0.07;
  double body_mass = 1.8;
  double wheel_radius = 0.031;
  double axle_length = 0.2718;
  double wheel_mass = 0.05;
  double max_wheel_speed = 16.129;
  double motor_max_torque = 10.0;
  double physics_dt = 0.032;
  int ticks_per_control = 3;  // physics steps per control tick (96 ms)
  int controls_per_step = 2;  // control ticks per counted step (192 ms)
  double turn_tolerance_deg = 0.25;
  double turn_time_limit_s = 10.0;
  double range_noise = 0.0;    // sigma as a fraction of max range
  double heading_noise_deg = 0.0;
  RangefinderParams rangefinder;
};

class Simulation {
 public:
  Simulation(const WorldSpec& world, const RobotParams& params, std::uint64_t noise_seed = 0);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Places the robot at rest at a pose.
  void place(const Pose2& pose);
  // One counted step (192 ms) with both wheels at `wheel_speed` (rad/s).
  void drive_step(double wheel_speed);
  // Turns in place at up to `wheel_speed` until the compass reads `heading`; returns
  // the simulated seconds it took. Not a counted step.
  double turn_to(double heading, double wheel_speed);
  // One physics step with the given wheel speeds.
  void physics_step(double left, double right);

  Pose2 pose() const;  // true pose
  double compass();    // heading as the compass reads it (noisy if configured)
  // True if the body touched a wall since the last call; clears the latch.
  bool take_bumper();
  bool bumper_now() const { return contact_now_; }
  // An allocentric scan from the robot's true position (noisy if configured); beam j
  // points at 2*pi*j/beams + rotation.
  void scan(std::span<double> out, double rotation = 0.0);
  double sim_time() const { return sim_time_; }
  double step_seconds() const { return params_.physics_dt * params_.ticks_per_control * params_.controls_per_step; }
  const Rangefinder& rangefinder() const { return rangefinder_; }
  const WorldSpec& world() const { return world_; }
  const RobotParams& params() const { return params_; }

 private:
  struct Ode;
  static void near_callback(void* data, dGeomID g1, dGeomID g2);
  void collide();

  WorldSpec world_;
  RobotParams params_;
  Rangefinder rangefinder_;
  Rng noise_;
  std::unique_ptr<Ode> ode_;
  double sim_time_ = 0.0;
  bool contact_now_ = false;
  bool bumper_latch_ = false;
};

}  // namespace msnav::sim

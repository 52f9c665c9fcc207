#include "sim/simulation.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "common/angles.h"
#include "sim/ode_runtime.h"

namespace msnav::sim {

namespace {
constexpr double kBoundaryThickness = 0.2;
constexpr double kCasterRadius = 0.015;
constexpr double kCasterOffset = 0.12;  // front and back of the body centre
constexpr int kMaxContacts = 4;
}  // namespace

struct Simulation::Ode {
  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dJointGroupID contacts = nullptr;
  dThreadingImplementationID threading = nullptr;
  dGeomID floor = nullptr;
  std::vector<dGeomID> walls;
  dBodyID chassis = nullptr;
  dGeomID chassis_geom = nullptr;
  dGeomID casters[2] = {nullptr, nullptr};
  dBodyID wheels[2] = {nullptr, nullptr};  // 0 left (+y side), 1 right
  dGeomID wheel_geoms[2] = {nullptr, nullptr};
  dJointID hinges[2] = {nullptr, nullptr};
  double chassis_z = 0.0;

  ~Ode() {
    if (contacts) dJointGroupDestroy(contacts);
    if (space) dSpaceDestroy(space);  // destroys the geoms it holds
    if (world) dWorldDestroy(world);
    if (threading) dThreadingFreeImplementation(threading);
  }
};

Simulation::Simulation(const WorldSpec& world, const RobotParams& params, std::uint64_t noise_seed)
    : world_(world), params_(params), rangefinder_(world, params.rangefinder), noise_(noise_seed),
      ode_(std::make_unique<Ode>()) {
  ensure_ode_ready();
  Ode& o = *ode_;
  o.world = dWorldCreate();
  o.threading = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(o.world, dThreadingImplementationGetFunctions(o.threading), o.threading);
  dWorldSetGravity(o.world, 0, 0, -9.81);
  dWorldSetERP(o.world, 0.2);
  dWorldSetCFM(o.world, 1e-5);
  o.space = dSimpleSpaceCreate(nullptr);
  o.contacts = dJointGroupCreate(0);
  o.floor = dCreatePlane(o.space, 0, 0, 1, 0);

  // Boundary walls stand outside the arena: inner faces at +-size/2.
  const double hx = 0.5 * world.size_x, hy = 0.5 * world.size_y, t = kBoundaryThickness;
  const double h = world.wall_height;
  auto add_box = [&](double cx, double cy, double lx, double ly, double lz, double yaw) {
    dGeomID g = dCreateBox(o.space, lx, ly, lz);
    dGeomSetPosition(g, cx, cy, 0.5 * lz);
    dMatrix3 r;
    dRFromAxisAndAngle(r, 0, 0, 1, yaw);
    dGeomSetRotation(g, r);
    o.walls.push_back(g);
  };
  add_box(hx + 0.5 * t, 0, t, world.size_y + 2 * t, h, 0);
  add_box(-hx - 0.5 * t, 0, t, world.size_y + 2 * t, h, 0);
  add_box(0, hy + 0.5 * t, world.size_x, t, h, 0);
  add_box(0, -hy - 0.5 * t, world.size_x, t, h, 0);
  for (const Wall& w : world.walls) add_box(w.cx, w.cy, w.length, w.thickness, w.height, w.yaw);

  // Chassis: a cylinder whose bottom clears the floor; casters carry its front and back.
  const RobotParams& p = params_;
  o.chassis_z = kCasterRadius + 0.5 * p.body_height;
  o.chassis = dBodyCreate(o.world);
  dMass m;
  dMassSetCylinderTotal(&m, p.body_mass, 3, p.body_radius, p.body_height);
  dBodySetMass(o.chassis, &m);
  o.chassis_geom = dCreateCylinder(o.space, p.body_radius, p.body_height);
  dGeomSetBody(o.chassis_geom, o.chassis);
  for (int i = 0; i < 2; ++i) {
    o.casters[i] = dCreateSphere(o.space, kCasterRadius);
    dGeomSetBody(o.casters[i], o.chassis);
    dGeomSetOffsetPosition(o.casters[i], i == 0 ? kCasterOffset : -kCasterOffset, 0,
                           kCasterRadius - o.chassis_z);
  }
  for (int i = 0; i < 2; ++i) {
    o.wheels[i] = dBodyCreate(o.world);
    dMass wm;
    dMassSetSphereTotal(&wm, p.wheel_mass, p.wheel_radius);
    dBodySetMass(o.wheels[i], &wm);
    o.wheel_geoms[i] = dCreateSphere(o.space, p.wheel_radius);
    dGeomSetBody(o.wheel_geoms[i], o.wheels[i]);
  }
  place(world.start);
  for (int i = 0; i < 2; ++i) {
    o.hinges[i] = dJointCreateHinge(o.world, nullptr);
    dJointAttach(o.hinges[i], o.chassis, o.wheels[i]);
    const dReal* wp = dBodyGetPosition(o.wheels[i]);
    dJointSetHingeAnchor(o.hinges[i], wp[0], wp[1], wp[2]);
    const double c = std::cos(world.start.heading), s = std::sin(world.start.heading);
    dJointSetHingeAxis(o.hinges[i], s, -c, 0);  // the body's -y axis: positive speed drives forward
    dJointSetHingeParam(o.hinges[i], dParamFMax, p.motor_max_torque);
    dJointSetHingeParam(o.hinges[i], dParamVel, 0);
  }
}

Simulation::~Simulation() = default;

void Simulation::place(const Pose2& pose) {
  Ode& o = *ode_;
  dMatrix3 r;
  dRFromAxisAndAngle(r, 0, 0, 1, pose.heading);
  const double c = std::cos(pose.heading), s = std::sin(pose.heading);
  dBodySetPosition(o.chassis, pose.x, pose.y, o.chassis_z);
  dBodySetRotation(o.chassis, r);
  dBodySetLinearVel(o.chassis, 0, 0, 0);
  dBodySetAngularVel(o.chassis, 0, 0, 0);
  for (int i = 0; i < 2; ++i) {
    const double side = (i == 0 ? 0.5 : -0.5) * params_.axle_length;
    dBodySetPosition(o.wheels[i], pose.x - s * side, pose.y + c * side, params_.wheel_radius);
    dBodySetRotation(o.wheels[i], r);
    dBodySetLinearVel(o.wheels[i], 0, 0, 0);
    dBodySetAngularVel(o.wheels[i], 0, 0, 0);
  }
  contact_now_ = false;
  bumper_latch_ = false;
}

void Simulation::near_callback(void* data, dGeomID g1, dGeomID g2) {
  auto* self = static_cast<Simulation*>(data);
  Ode& o = *self->ode_;
  dBodyID b1 = dGeomGetBody(g1), b2 = dGeomGetBody(g2);
  if (!b1 && !b2) return;  // walls and floor
  if (b1 && b2) return;    // the robot's own parts
  dGeomID part = b1 ? g1 : g2;
  dGeomID other = b1 ? g2 : g1;
  const bool floor = other == o.floor;
  const bool wheel = part == o.wheel_geoms[0] || part == o.wheel_geoms[1];
  if (floor && part == o.chassis_geom) return;
  dContactGeom geoms[kMaxContacts];
  const int n = dCollide(g1, g2, kMaxContacts, geoms, sizeof(dContactGeom));
  if (n == 0) return;
  if (!floor) self->contact_now_ = true;  // any part of the robot touching a wall
  for (int i = 0; i < n; ++i) {
    dContact contact{};
    contact.geom = geoms[i];
    contact.surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    // Wheels grip the floor; casters and every wall contact slide.
    contact.surface.mu = (floor && wheel) ? 1.0 : 0.0;
    contact.surface.soft_erp = 0.2;
    contact.surface.soft_cfm = 1e-5;
    dJointID j = dJointCreateContact(o.world, o.contacts, &contact);
    dJointAttach(j, dGeomGetBody(contact.geom.g1), dGeomGetBody(contact.geom.g2));
  }
}

void Simulation::collide() {
  contact_now_ = false;
  dSpaceCollide(ode_->space, this, &Simulation::near_callback);
  bumper_latch_ = bumper_latch_ || contact_now_;
}

void Simulation::physics_step(double left, double right) {
  Ode& o = *ode_;
  const double lim = params_.max_wheel_speed;
  dJointSetHingeParam(o.hinges[0], dParamVel, std::clamp(left, -lim, lim));
  dJointSetHingeParam(o.hinges[1], dParamVel, std::clamp(right, -lim, lim));
  collide();
  dWorldStep(o.world, params_.physics_dt);
  dJointGroupEmpty(o.contacts);
  sim_time_ += params_.physics_dt;
}

void Simulation::drive_step(double wheel_speed) {
  const int n = params_.ticks_per_control * params_.controls_per_step;
  for (int i = 0; i < n; ++i) physics_step(wheel_speed, wheel_speed);
}

double Simulation::turn_to(double heading, double wheel_speed) {
  const double t0 = sim_time_;
  const double tol = deg_to_rad(params_.turn_tolerance_deg);
  // Heading change per physics step per rad/s of wheel speed, turning in place.
  const double gain = 2.0 * params_.wheel_radius / params_.axle_length * params_.physics_dt;
  while (sim_time_ - t0 < params_.turn_time_limit_s) {
    const double err = wrap_angle(heading - compass());
    if (std::abs(err) <= tol) break;
    // Proportional near the target so the last step does not overshoot.
    double w = std::min(wheel_speed, 0.8 * std::abs(err) / gain);
    w = std::max(w, 0.05);
    w = err > 0 ? w : -w;
    physics_step(-w, w);
  }
  physics_step(0, 0);  // come to rest
  return sim_time_ - t0;
}

Pose2 Simulation::pose() const {
  const dReal* p = dBodyGetPosition(ode_->chassis);
  const dReal* r = dBodyGetRotation(ode_->chassis);
  return {p[0], p[1], std::atan2(r[4], r[0])};
}

double Simulation::compass() {
  double h = pose().heading;
  if (params_.heading_noise_deg > 0) h = wrap_angle(h + noise_.normal(0, deg_to_rad(params_.heading_noise_deg)));
  return h;
}

bool Simulation::take_bumper() {
  const bool b = bumper_latch_;
  bumper_latch_ = false;
  return b;
}

void Simulation::scan(std::span<double> out, double rotation) {
  const Pose2 p = pose();
  rangefinder_.scan_rotated(p.x, p.y, rotation, out);
  if (params_.range_noise > 0) {
    const auto& rp = params_.rangefinder;
    for (double& r : out) r = std::clamp(r + noise_.normal(0, params_.range_noise * rp.max_range), rp.min_range, rp.max_range);
  }
}

}  // namespace msnav::sim

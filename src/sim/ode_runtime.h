#pragma once
// ODE's process-wide and per-thread set-up: dInitODE2 once per process, ODE's
// per-thread data once in every thread that steps a world.
namespace msnav::sim {

void ensure_ode_ready();

}  // namespace msnav::sim

// kinematics.hpp - one aircraft over one decision step.
//
// Planar kinematics at constant airspeed s (docs/model.md):
//   x' = s cos(psi),  y' = s sin(psi),  psi' = -(g / s) tan(phi)
// with the roll trajectory phi(tau) = r + e(tau) given at tau = j * dt_s,
// j = 0 .. n-1, linearly interpolated in between, integrated with classical
// RK4 on every interval (error well under a millimetre for dt = 0.05 s).
// Positive roll = right wing down = right turn = heading decreases.
//
// Result is expressed in the aircraft's own initial heading frame: dx ahead,
// dy to the left, dpsi the heading change, roll_end = phi(step) = r + e(last).
//
// Example (18 m/s, wings level, 2 s): dx = 36 m, dy = 0, dpsi = 0.
//   std::vector<double> e(41, 0.0);
//   flockgen::StepOutcome o = flockgen::integrate_step(18.0, 0.0, e.data(), 41, 0.05, 9.81);
//   flockgen::Pose p = flockgen::apply_step({0, 0, 0}, o);   // world pose after the step
#pragma once

#include <cstddef>

namespace flockgen {

/// Outcome of one step in the aircraft's initial heading frame.
struct StepOutcome {
    double dx_m = 0.0;          ///< displacement along the initial heading, m
    double dy_m = 0.0;          ///< displacement to the left of it, m
    double dpsi_rad = 0.0;      ///< heading change (CCW positive), rad
    double roll_end_rad = 0.0;  ///< roll at the end of the step, rad
};

/// A planar pose in the world frame (ENU, heading CCW from east).
struct Pose {
    double x_m = 0.0;
    double y_m = 0.0;
    double heading_rad = 0.0;
};

/// Integrates one step. airspeed_mps > 0, gravity_mps2 > 0, n >= 2, dt_s > 0,
/// every |command_rad + error_rad[j]| < pi/2 (callers validate the data).
StepOutcome integrate_step(double airspeed_mps, double command_rad, const double* error_rad,
                           std::size_t n, double dt_s, double gravity_mps2);

/// World pose after applying a step outcome to `start` (heading not wrapped).
Pose apply_step(const Pose& start, const StepOutcome& step);

}  // namespace flockgen

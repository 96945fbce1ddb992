// kinematics.cpp - see kinematics.hpp.
#include "flockgen/kinematics.hpp"

#include <cmath>

namespace flockgen {

StepOutcome integrate_step(double airspeed_mps, double command_rad, const double* error_rad, std::size_t n,
                           double dt_s, double gravity_mps2)
{
    double x = 0.0, y = 0.0, psi = 0.0;
    const double s = airspeed_mps;
    const double k = gravity_mps2 / airspeed_mps;
    for (std::size_t j = 0; j + 1 < n; ++j) {
        const double p0 = command_rad + error_rad[j];
        const double p1 = command_rad + error_rad[j + 1];
        const double pm = 0.5 * (p0 + p1);
        // RK4 on (x, y, psi) with phi linear over the interval.
        const double h = dt_s;
        const double r0 = -k * std::tan(p0), rm = -k * std::tan(pm), r1 = -k * std::tan(p1);
        const double k1x = s * std::cos(psi), k1y = s * std::sin(psi), k1p = r0;
        const double psi2 = psi + 0.5 * h * k1p;
        const double k2x = s * std::cos(psi2), k2y = s * std::sin(psi2), k2p = rm;
        const double psi3 = psi + 0.5 * h * k2p;
        const double k3x = s * std::cos(psi3), k3y = s * std::sin(psi3), k3p = rm;
        const double psi4 = psi + h * k3p;
        const double k4x = s * std::cos(psi4), k4y = s * std::sin(psi4), k4p = r1;
        x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
        y += h / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y);
        psi += h / 6.0 * (k1p + 2 * k2p + 2 * k3p + k4p);
    }
    StepOutcome o;
    o.dx_m = x;
    o.dy_m = y;
    o.dpsi_rad = psi;
    o.roll_end_rad = command_rad + error_rad[n - 1];
    return o;
}

Pose apply_step(const Pose& start, const StepOutcome& step)
{
    const double c = std::cos(start.heading_rad), s = std::sin(start.heading_rad);
    Pose p;
    p.x_m = start.x_m + c * step.dx_m - s * step.dy_m;
    p.y_m = start.y_m + s * step.dx_m + c * step.dy_m;
    p.heading_rad = start.heading_rad + step.dpsi_rad;
    return p;
}

}  // namespace flockgen

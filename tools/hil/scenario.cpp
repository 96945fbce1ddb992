// scenario.cpp - see scenario.hpp.
#include "scenario.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "flock/model.h"
#include "flockgen/kinematics.hpp"

namespace flockbench {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace

TargetPath::TargetPath(uint64_t seed, double min_speed_mps, double max_speed_mps)
    : rng_(seed ^ 0x7a7a5eedULL), min_speed_(min_speed_mps), max_speed_(max_speed_mps)
{
    psi_ = (rng_.uniform01() * 2.0 - 1.0) * kPi;
    turning_ = true;  // the first call starts with a leg
    remaining_ = 0.0;
    new_segment();
}

void TargetPath::new_segment()
{
    if (turning_) {
        turning_ = false;
        remaining_ = 150.0 + 300.0 * rng_.uniform01();
        speed_ = min_speed_ + (max_speed_ - min_speed_) * rng_.uniform01();
    } else {
        turning_ = true;
        const double angle = (30.0 + 80.0 * rng_.uniform01()) * kDeg;
        const double radius = 25.0 + 35.0 * rng_.uniform01();
        const double side = rng_.uniform01() < 0.5 ? -1.0 : 1.0;
        remaining_ = angle;
        turn_rate_per_m_ = side / radius;
    }
}

void TargetPath::advance(double dt_s)
{
    const double h = 0.1;
    double left = dt_s;
    while (left > 1e-12) {
        const double dt = std::min(h, left);
        left -= dt;
        const double ds = speed_ * dt;
        if (turning_) {
            const double dpsi = turn_rate_per_m_ * ds;
            psi_ += dpsi;
            remaining_ -= std::fabs(dpsi);
        } else {
            remaining_ -= ds;
        }
        x_ += ds * std::cos(psi_);
        y_ += ds * std::sin(psi_);
        if (remaining_ <= 0.0) new_segment();
    }
    psi_ = flock_wrap_angle_d(psi_);
}

std::size_t nearest_command(const std::vector<double>& commands_rad, double value_rad)
{
    std::size_t best = 0;
    for (std::size_t i = 1; i < commands_rad.size(); ++i) {
        if (std::fabs(commands_rad[i] - value_rad) < std::fabs(commands_rad[best] - value_rad)) best = i;
    }
    return best;
}

LeaderGuidance::LeaderGuidance(std::vector<double> commands_rad, double standoff_m,
                               double heading_gain_per_s)
    : commands_(std::move(commands_rad)), standoff_m_(standoff_m), gain_(heading_gain_per_s)
{
    if (commands_.empty()) throw std::invalid_argument("empty command set");
}

double LeaderGuidance::command(const AircraftState& l, double tx, double ty, double tvx, double tvy,
                               double prev_cmd_rad) const
{
    const double xr = l.x_m - tx;
    const double yr = l.y_m - ty;
    const double r = std::max(1.0, std::hypot(xr, yr));
    const double rd = standoff_m_;
    const double s = l.airspeed_mps;
    // Counter-clockwise Lyapunov guidance vector field (relative to the target).
    const double k = -s / (r * (r * r + rd * rd));
    double vx = k * (xr * (r * r - rd * rd) + yr * (2.0 * r * rd));
    double vy = k * (yr * (r * r - rd * rd) - xr * (2.0 * r * rd));
    vx += tvx;
    vy += tvy;
    const double desired = std::atan2(vy, vx);
    const double err = flock_wrap_angle_d(desired - l.heading_rad);
    // Heading-rate demand from the heading error (the field itself turns as the orbit does).
    const double rate = gain_ * err;
    double roll = -std::atan(s * rate / 9.81);
    const double lim = 30.0 * kDeg;
    roll = std::clamp(roll, -lim, lim);
    const std::size_t prev = nearest_command(commands_, prev_cmd_rad);
    std::size_t want = nearest_command(commands_, roll);
    if (want > prev + 1) want = prev + 1;
    if (want + 1 < prev) want = prev - 1;
    return commands_[want];
}

AircraftModel::AircraftModel(const flockgen::RollData& data, std::vector<double> commands_rad,
                             double airspeed_mean_mps, double airspeed_sigma_mps, double gravity_mps2)
    : data_(data), commands_(std::move(commands_rad)), mean_(airspeed_mean_mps),
      sigma_(airspeed_sigma_mps), gravity_(gravity_mps2)
{
}

void AircraftModel::step(AircraftState& s, double cmd_rad, flockgen::Rng& rng) const
{
    const std::size_t ic = nearest_command(commands_, cmd_rad);
    const std::size_t ir = nearest_command(commands_, s.roll_rad);
    int offset = static_cast<int>(ic) - static_cast<int>(ir);
    offset = std::clamp(offset, -1, 1);
    const flockgen::Family fam = flockgen::family_of_offset(offset);
    const uint32_t n = data_.count(fam);
    const uint32_t j = static_cast<uint32_t>(rng.index(n));
    double speed = mean_ + sigma_ * rng.normal();
    speed = std::max(speed, 1.0);
    const double cmd = commands_[ic];
    const flockgen::StepOutcome o = flockgen::integrate_step(speed, cmd, data_.trajectory(fam, j),
                                                             data_.samples(), data_.dt_s(), gravity_);
    const flockgen::Pose p = flockgen::apply_step({s.x_m, s.y_m, s.heading_rad}, o);
    s.x_m = p.x_m;
    s.y_m = p.y_m;
    s.heading_rad = flock_wrap_angle_d(p.heading_rad);
    s.roll_rad = o.roll_end_rad;
    s.airspeed_mps = speed;
    s.roll_cmd_rad = cmd;
}

}  // namespace flockbench

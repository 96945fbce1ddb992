// samples.cpp - see samples.hpp.
#include "flockgen/samples.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "flock/table_format.h"

#include "flockgen/error.hpp"
#include "flockgen/rng.hpp"

namespace flockgen {

SampleSet::SampleSet(uint32_t count, uint32_t commands)
    : count_(count),
      commands_(commands),
      follower_(static_cast<size_t>(count) * commands * 3),
      leader_(static_cast<size_t>(count) * commands * 3),
      next_(static_cast<size_t>(count) * commands, 0)
{
    airspeed_mps.assign(static_cast<size_t>(count) * 2, 0.0);
    trajectory.assign(static_cast<size_t>(count) * 6, 0u);
}

namespace {

// Offset of the leader's next command at command index c, from one uniform draw.
int8_t leader_next_offset(const std::vector<double>& w, uint32_t c, uint32_t n, double u)
{
    const int8_t order[3] = {-1, 0, 1};
    double total = 0;
    for (int k = 0; k < 3; ++k) {
        const int t = static_cast<int>(c) + order[k];
        if (t >= 0 && t < static_cast<int>(n)) total += w[k];
    }
    double acc = 0;
    int8_t last = 0;
    for (int k = 0; k < 3; ++k) {
        const int t = static_cast<int>(c) + order[k];
        if (t < 0 || t >= static_cast<int>(n) || w[k] <= 0) continue;
        acc += w[k] / total;
        last = order[k];
        if (u < acc) return order[k];
    }
    return last;  // u within rounding of 1
}

// The relative drift (dynamics.drift_sigma_m): one displacement of the follower per sample,
// the same for every command and family (the air does not depend on the command), drawn from
// its own stream so that the other draws, and every table without drift, stay as they were.
void add_drift(const Config& config, SampleSet& s, uint32_t np)
{
    if (config.drift_sigma_m == 0) return;
    Rng rng(config.seed ^ 0x6472696674ull);  // "drift"
    const uint32_t n = s.commands();
    for (uint32_t i = 0; i < np; ++i) {
        const double dx = config.drift_sigma_m * rng.normal(), dy = config.drift_sigma_m * rng.normal();
        for (uint32_t c = 0; c < n; ++c) {
            for (int f = 0; f < 3; ++f) {
                StepOutcome& o = s.follower(i, c, static_cast<Family>(f));
                o.dx_m += dx;
                o.dy_m += dy;
            }
        }
    }
}

}  // namespace

std::vector<double> leader_probabilities(const Config& config)
{
    const uint32_t n = static_cast<uint32_t>(config.commands.count);
    std::vector<double> p(static_cast<size_t>(n) * 3, 0.0);
    for (uint32_t c = 0; c < n; ++c) {
        const std::vector<double>& w = config.leader_row(c);
        double total = 0;
        for (int k = 0; k < 3; ++k) {
            const int t = static_cast<int>(c) + k - 1;
            if (t >= 0 && t < static_cast<int>(n)) total += w[static_cast<size_t>(k)];
        }
        for (int k = 0; k < 3; ++k) {
            const int t = static_cast<int>(c) + k - 1;
            if (t >= 0 && t < static_cast<int>(n)) p[c * 3 + static_cast<size_t>(k)] = w[static_cast<size_t>(k)] / total;
        }
    }
    return p;
}

uint32_t leader_model_kind(const Config& config)
{
    if (!config.leader_transitions.empty()) return FLOCK_TBL_LEADER_ROWS;
    const std::vector<double>& w = config.leader_weights;
    return w.at(0) == w.at(1) && w.at(1) == w.at(2) ? FLOCK_TBL_LEADER_UNIFORM : FLOCK_TBL_LEADER_ONE_ROW;
}

uint64_t leader_model_hash(const Config& config)
{
    if (leader_model_kind(config) == FLOCK_TBL_LEADER_UNIFORM) return 0;
    const std::vector<double> p = leader_probabilities(config);
    std::vector<unsigned char> bytes;
    bytes.reserve(p.size() * 8);
    for (double v : p) {
        uint64_t u = 0;
        std::memcpy(&u, &v, sizeof u);
        for (int b = 0; b < 8; ++b) bytes.push_back(static_cast<unsigned char>(u >> (8 * b)));  // little-endian
    }
    return fnv1a64(bytes.data(), bytes.size());
}

SampleSet build_samples(const Config& config, const RollData& roll)
{
    const std::vector<double> cmd = config.command_values_rad();
    const uint32_t n = static_cast<uint32_t>(cmd.size());
    const uint32_t np = static_cast<uint32_t>(config.samples_np);
    SampleSet s(config.mirror ? 2 * np : np, n);
    s.set_mirrored(config.mirror);
    Rng rng(config.seed);
    const double floor_speed = 0.25 * config.airspeed_mean_mps;
    std::vector<double> u_next(np);
    for (uint32_t i = 0; i < np; ++i) {
        for (int a = 0; a < 2; ++a) {
            const double v = config.airspeed_mean_mps + config.airspeed_sigma_mps * rng.normal();
            s.airspeed_mps[i * 2 + a] = std::max(v, floor_speed);
        }
        for (int a = 0; a < 2; ++a)
            for (int f = 0; f < 3; ++f)
                s.trajectory[i * 6 + a * 3 + f] =
                    static_cast<uint32_t>(rng.index(roll.count(static_cast<Family>(f))));
        u_next[i] = rng.uniform01();
    }
    const size_t len = roll.samples();
    for (uint32_t i = 0; i < np; ++i) {
        for (uint32_t c = 0; c < n; ++c) {
            for (int f = 0; f < 3; ++f) {
                const Family fam = static_cast<Family>(f);
                const double* ef = roll.trajectory(fam, s.trajectory[i * 6 + 0 * 3 + f]);
                const double* el = roll.trajectory(fam, s.trajectory[i * 6 + 1 * 3 + f]);
                for (size_t j = 0; j < len; ++j)
                    if (std::fabs(cmd[c] + ef[j]) >= 1.5 || std::fabs(cmd[c] + el[j]) >= 1.5)
                        throw Error("roll data: command + error reaches 86 deg of roll; data do not fit the commands");
                s.follower(i, c, fam) = integrate_step(s.airspeed_mps[i * 2], cmd[c], ef, len, roll.dt_s(),
                                                       config.gravity_mps2);
                s.leader(i, c, fam) = integrate_step(s.airspeed_mps[i * 2 + 1], cmd[c], el, len, roll.dt_s(),
                                                     config.gravity_mps2);
            }
            s.leader_next(i, c) = leader_next_offset(config.leader_row(c), c, n, u_next[i]);
        }
    }
    add_drift(config, s, np);
    if (config.mirror) {
        auto mirror = [](const StepOutcome& o) {
            StepOutcome m = o;
            m.dy_m = -o.dy_m;
            m.dpsi_rad = -o.dpsi_rad;
            m.roll_end_rad = -o.roll_end_rad;
            return m;
        };
        for (uint32_t i = 0; i < np; ++i) {
            const uint32_t m = np + i;
            for (int a = 0; a < 2; ++a) s.airspeed_mps[m * 2 + a] = s.airspeed_mps[i * 2 + a];
            for (int k = 0; k < 6; ++k) s.trajectory[m * 6 + k] = s.trajectory[i * 6 + k];
            for (uint32_t c = 0; c < n; ++c) {
                for (int f = 0; f < 3; ++f) {
                    const Family fam = static_cast<Family>(f), mf = static_cast<Family>(2 - f);
                    s.follower(m, c, fam) = mirror(s.follower(i, n - 1 - c, mf));
                    s.leader(m, c, fam) = mirror(s.leader(i, n - 1 - c, mf));
                }
                s.leader_next(m, c) = static_cast<int8_t>(-s.leader_next(i, n - 1 - c));
            }
        }
    }
    return s;
}

}  // namespace flockgen

// table_fixture.hpp - synthetic policies for the table tests: small grids and
// F_0 arrays with the shape of real policies (large smooth regions with
// curved borders, some identical slices) plus adversarial ones (noise).
#ifndef FLOCK_TESTS_TABLE_FIXTURE_HPP
#define FLOCK_TESTS_TABLE_FIXTURE_HPP

#include <cmath>
#include <cstdint>
#include <vector>

#include "flock/model.h"
#include "flockgen/table_writer.hpp"

namespace fixture {

// A grid with n1 x n2 positions (step 10 m), n3 headings (wrapping) and nc commands (10 deg apart).
inline flock_grid_t small_grid(uint32_t n1, uint32_t n2, uint32_t n3, uint32_t nc)
{
    flock_grid_t g{};
    for (int i = 0; i < 2; ++i) {
        const uint32_t n = i == 0 ? n1 : n2;
        g.axis[i] = flock_axis_t{-5.0f * static_cast<float>(n - 1), 10.0f, n, 0u};
    }
    g.axis[FLOCK_Z3] = flock_axis_t{0.0f, FLOCK_TWO_PI_F / static_cast<float>(n3), n3, 1u};
    const float half = static_cast<float>((nc - 1) / 2);
    for (int i = FLOCK_Z4; i <= FLOCK_Z6; ++i) {
        g.axis[i] = flock_axis_t{-half * 10.0f * FLOCK_DEG_TO_RAD_F, 10.0f * FLOCK_DEG_TO_RAD_F, nc, 0u};
    }
    return g;
}

inline flockgen::TableMeta meta_for(const flock_grid_t& grid)
{
    flockgen::TableMeta m;
    m.grid = grid;
    m.cost = flock_cost_params_t{40.0f, 65.0f, 0.05f, 0.0f, 0.0f};
    m.airspeed_mean_mps = 18.0;
    m.airspeed_sigma_mps = 0.8;
    m.step_s = 2.0;
    m.gravity_mps2 = 9.81;
    m.horizon_k = 4;
    m.samples_np = 100;
    m.seed = 0x0123456789ABCDEFull;
    m.config_hash = 0xFEDCBA9876543210ull;
    return m;
}

inline uint32_t grid_size(const flock_grid_t& g)
{
    uint32_t n = 0;
    flock_grid_size(&g, &n);
    return n;
}

// Keeps an action on the command axis (no -1 at its first value, no +1 at its last).
inline int8_t legal(int8_t a, uint32_t i4, uint32_t n4)
{
    if (i4 == 0 && a < 0) {
        return 0;
    }
    if (i4 + 1 == n4 && a > 0) {
        return 0;
    }
    return a;
}

// Smooth policy: the sign of a curved field over (z1, z2) whose shape depends on
// z3 and z4 only (so slices repeat across z5, z6, as in real policies).
inline std::vector<int8_t> smooth_policy(const flock_grid_t& g)
{
    std::vector<int8_t> f(grid_size(g));
    uint32_t idx[FLOCK_DIMS];
    for (uint32_t flat = 0; flat < f.size(); ++flat) {
        flock_grid_unflatten(&g, flat, idx);
        const double x = static_cast<double>(idx[0]) - 0.5 * (g.axis[0].count - 1);
        const double y = static_cast<double>(idx[1]) - 0.5 * (g.axis[1].count - 1);
        const double th = 6.283185307179586 * idx[2] / g.axis[2].count;
        const double v = std::sin(th) * x + std::cos(th) * y + 0.05 * (x * x - y * y) +
                         3.0 * (static_cast<double>(idx[3]) - 0.5 * (g.axis[3].count - 1));
        int8_t a = v > 4.0 ? int8_t{1} : (v < -4.0 ? int8_t{-1} : int8_t{0});
        f[flat] = legal(a, idx[3], g.axis[3].count);
    }
    return f;
}

// Noise: every state independent (worst case for the codec).
inline std::vector<int8_t> noise_policy(const flock_grid_t& g, uint64_t seed)
{
    std::vector<int8_t> f(grid_size(g));
    uint32_t idx[FLOCK_DIMS];
    for (uint32_t flat = 0; flat < f.size(); ++flat) {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        flock_grid_unflatten(&g, flat, idx);
        f[flat] = legal(static_cast<int8_t>(static_cast<int>(seed % 3u) - 1), idx[3], g.axis[3].count);
    }
    return f;
}

}  // namespace fixture

#endif  // FLOCK_TESTS_TABLE_FIXTURE_HPP

// reference.cpp - plain per-state backup in double; see reference.hpp.
#include "flockgen/reference.hpp"

#include <algorithm>
#include <cmath>

namespace flockgen {

namespace {

float value_at(const flock_grid_t& grid, const float* v_next, const uint32_t idx[FLOCK_DIMS])
{
    uint32_t flat = 0;
    flock_grid_flat_index(&grid, idx, &flat);
    return v_next[flat];
}

}  // namespace

ReferenceBackup reference_backup(const flock_grid_t& grid, const flock_cost_params_t& cost, const SampleSet& samples,
                                 const float* v_next, const uint32_t idx[FLOCK_DIMS])
{
    ReferenceBackup r;
    float zf[FLOCK_DIMS];
    flock_grid_point(&grid, idx, zf);
    float g = 0;
    flock_cost(&cost, zf, &g, nullptr, nullptr);
    const double z1 = zf[0], z2 = zf[1], z3 = zf[2];
    flock_actions(&grid, idx[FLOCK_Z4], r.offset, &r.actions);
    const int dl = std::clamp(static_cast<int>(idx[FLOCK_Z6]) - static_cast<int>(idx[FLOCK_Z5]), -1, 1);
    const uint32_t n = samples.count();
    for (uint32_t a = 0; a < r.actions; ++a) {
        const uint32_t cf = static_cast<uint32_t>(static_cast<int>(idx[FLOCK_Z4]) + r.offset[a]);
        double sum = 0.0, slack = 0.0;
        for (uint32_t i = 0; i < n; ++i) {
            const StepOutcome& F = samples.follower(i, cf, family_of_offset(r.offset[a]));
            const StepOutcome& L = samples.leader(i, idx[FLOCK_Z6], family_of_offset(dl));
            // (z1', z2') = Rot(-dpsi_l) ((z1, z2) + Rot(z3) d_f - d_l)
            const double px = z1 + std::cos(z3) * F.dx_m - std::sin(z3) * F.dy_m - L.dx_m;
            const double py = z2 + std::sin(z3) * F.dx_m + std::cos(z3) * F.dy_m - L.dy_m;
            const double c = std::cos(L.dpsi_rad), s = std::sin(L.dpsi_rad);
            double zn[FLOCK_DIMS];
            zn[0] = c * px + s * py;
            zn[1] = -s * px + c * py;
            zn[2] = flock_wrap_angle_d(z3 + F.dpsi_rad - L.dpsi_rad);
            zn[3] = F.roll_end_rad;
            zn[4] = L.roll_end_rad;
            const uint32_t next6 = static_cast<uint32_t>(static_cast<int>(idx[FLOCK_Z6]) + samples.leader_next(i, idx[FLOCK_Z6]));
            float q[FLOCK_DIMS];
            for (int d = 0; d < 5; ++d) q[d] = static_cast<float>(zn[d]);
            {
                uint32_t ix[FLOCK_DIMS] = {0, 0, 0, 0, 0, next6};
                float zz[FLOCK_DIMS];
                flock_grid_point(&grid, ix, zz);
                q[5] = zz[5];
            }
            uint32_t qi[FLOCK_DIMS], mask = 0;
            flock_quantize(&grid, q, qi, &mask);
            qi[FLOCK_Z6] = next6;
            const float v = value_at(grid, v_next, qi);
            sum += v;
            // Boundary slack: an axis whose coordinate is within 1e-3 steps of a
            // rounding boundary may legitimately land on the other side.
            for (int d = 0; d < 5; ++d) {
                const flock_axis_t& ax = grid.axis[d];
                double u = (zn[d] - ax.first) / ax.step;
                const double frac = u - std::floor(u);
                if (std::fabs(frac - 0.5) >= 1e-4) continue;
                for (long step : {-1L, 1L}) {
                    long other = static_cast<long>(qi[d]) + step;
                    const long cnt = static_cast<long>(ax.count);
                    if (ax.wraps) other = (other % cnt + cnt) % cnt;
                    if (other < 0 || other >= cnt) continue;
                    uint32_t alt[FLOCK_DIMS];
                    std::copy(qi, qi + FLOCK_DIMS, alt);
                    alt[d] = static_cast<uint32_t>(other);
                    slack += std::fabs(static_cast<double>(value_at(grid, v_next, alt)) - v);
                }
            }
        }
        r.q[a] = sum / n;
        r.slack[a] = slack / n;
    }
    uint32_t best = 0;
    for (uint32_t a = 1; a < r.actions; ++a)
        if (r.q[a] < r.q[best]) best = a;
    r.v = static_cast<double>(g) + r.q[best];
    r.f = r.offset[best];
    return r;
}

}  // namespace flockgen

// Bellman audit: runs flockgen (a real process) on a small preset, then for a
// few thousand random states recomputes the backup from the V_1 and the sample
// set stored in policy.h5 with the plain per-state double-precision
// implementation (reference.hpp, the runtime's q) and compares with the stored
// V_0 and F_0.
//
//   test_bellman_audit FLOCKGEN WORKDIR [PRESET] [STATES] [SLOT_BEARING_DEG SLOT_WIDTH_DEG]
//
// With a slot the cost is the slot's (docs/model.md, "The cost"): the audit also checks that
// policy.h5 carries it and that V_0 >= g(z) holds with the slot's g.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "check.hpp"
#include "flockgen/error.hpp"
#include "flockgen/policy_h5.hpp"
#include "flockgen/reference.hpp"
#include "flockgen/rng.hpp"

using namespace flockgen;

int main(int argc, char** argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: test_bellman_audit FLOCKGEN WORKDIR [PRESET] [STATES]\n");
        return 2;
    }
    const std::string flockgen = argv[1], dir = argv[2];
    const std::string preset = argc > 3 ? argv[3] : "tiny";
    const int states = argc > 4 ? std::atoi(argv[4]) : 3000;
    const bool slot = argc > 6;
    const double slot_bearing_deg = slot ? std::atof(argv[5]) : 0.0, slot_width_deg = slot ? std::atof(argv[6]) : 0.0;
    const std::string out = dir + "/audit_" + preset + (slot ? "_slot_" : "_") + std::to_string(getpid()) + ".h5";
    std::string cmd = "'" + flockgen + "' --preset " + preset + " --seed 11 -q -o '" + out + "'";
    if (slot)
        cmd += std::string(" --set cost.slot_bearing_deg=") + argv[5] + " --set cost.slot_width_deg=" + argv[6];
    const int rc = std::system(cmd.c_str());
    CHECK(rc == 0, "'%s' exited with %d", cmd.c_str(), rc);
    if (rc != 0) return 1;
    try {
        const PolicyFile p = read_policy_h5(out);
        CHECK(p.v1.size() == p.v0.size() && !p.v1.empty(), "V1 missing");
        const double rad = 3.14159265358979323846 / 180.0;
        CHECK(p.cost.slot_bearing_rad == static_cast<float>(slot_bearing_deg * rad) &&
                  p.cost.slot_width_rad == static_cast<float>(slot_width_deg * rad),
              "policy.h5 slot (%g, %g rad), asked for (%g, %g) deg", p.cost.slot_bearing_rad, p.cost.slot_width_rad,
              slot_bearing_deg, slot_width_deg);
        Rng rng(2024);
        long checked = 0, v_bad = 0, f_bad = 0, f_tie = 0, with_slack = 0, below_g = 0;
        double worst = 0;
        for (int s = 0; s < states; ++s) {
            uint32_t idx[FLOCK_DIMS];
            for (int d = 0; d < FLOCK_DIMS; ++d) idx[d] = static_cast<uint32_t>(rng.index(p.grid.axis[d].count));
            uint32_t flat = 0;
            flock_grid_flat_index(&p.grid, idx, &flat);
            const ReferenceBackup r = reference_backup(p.grid, p.cost, p.samples, p.v1.data(), idx);
            uint32_t best = 0;
            for (uint32_t a = 1; a < r.actions; ++a)
                if (r.q[a] < r.q[best]) best = a;
            const double tol = 2e-5 * (1.0 + std::fabs(r.v));
            const double err = std::fabs(static_cast<double>(p.v0[flat]) - r.v);
            if (r.slack[best] > 0) ++with_slack;
            {
                float z[FLOCK_DIMS], g = 0.0f;
                flock_grid_point(&p.grid, idx, z);
                flock_cost(&p.cost, z, &g, nullptr, nullptr);
                if (p.v0[flat] < g * (1.0f - 1e-6f)) ++below_g;  // V_0 = g + E[V_1] >= g (V_1 >= 0)
            }
            worst = std::max(worst, err / (1.0 + std::fabs(r.v)));
            ++checked;
            if (err > tol + r.slack[best]) {
                if (v_bad++ < 5)
                    std::fprintf(stderr, "state %u: V0 %.7g, audit %.7g (slack %.3g)\n", flat, p.v0[flat], r.v,
                                 r.slack[best]);
            }
            if (p.f0[flat] != r.f) {
                // Allowed only where the two actions are within tolerance of each other.
                uint32_t stored = 0;
                while (stored < r.actions && r.offset[stored] != p.f0[flat]) ++stored;
                if (stored < r.actions &&
                    std::fabs(r.q[stored] - r.q[best]) <= tol + r.slack[stored] + r.slack[best]) {
                    ++f_tie;
                } else if (f_bad++ < 5) {
                    std::fprintf(stderr, "state %u: F0 %d, audit %d (q %.7g %.7g %.7g)\n", flat, p.f0[flat], r.f,
                                 r.q[0], r.q[1], r.q[2]);
                }
            }
        }
        CHECK(v_bad == 0, "%ld of %ld states: V0 differs from the audit", v_bad, checked);
        CHECK(below_g == 0, "%ld of %ld states: V0 below the cost g", below_g, checked);
        CHECK(f_bad == 0, "%ld of %ld states: F0 differs from the audit (not a tie)", f_bad, checked);
        std::printf("audit: %ld states, worst relative V0 error %.3g, %ld with boundary slack, %ld F0 ties\n", checked,
                    worst, with_slack, f_tie);
    } catch (const Error& e) {
        CHECK(false, "%s", e.what());
    }
    std::remove(out.c_str());
    std::remove((out.substr(0, out.size() - 3) + ".flkt").c_str());
    return flockgen_test::failures() ? 1 : 0;
}

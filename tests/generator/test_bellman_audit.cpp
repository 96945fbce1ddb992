// Bellman audit: runs flockgen (a real process) on a small preset, then for a
// few thousand random states recomputes the backup from the V_1 and the sample
// set stored in policy.h5 with the plain per-state double-precision
// implementation (reference.hpp, the runtime's q) and compares with the stored
// V_0 and F_0.
//
// With CONFIG (a TOML file given to flockgen with -c, e.g. a per-command leader
// model, docs/model.md "Leader command model"; "-" for none) it also checks the
// stored leader_next against the model the policy records: every offset drawn has
// probability > 0 in its command's row, and the offsets of one sample over all
// commands come from one u by the inverse CDF of each row. EXTRA: more flockgen
// arguments (the stationary mode, whose V_0 = g + min E V_1 holds for its last two
// iterates; the audit then also checks that V_0 - V_1 is constant within its tolerance).
//
//   test_bellman_audit FLOCKGEN WORKDIR [PRESET] [STATES] [CONFIG|-] [EXTRA|-] [SLOT_BEARING_DEG SLOT_WIDTH_DEG]
//   test_bellman_audit --file POLICY.h5 [STATES]
//
// --file audits a policy.h5 solved elsewhere (a study's table, e.g. one with a drift term) and keeps it.
// EXTRA: more flockgen options in one argument (e.g. "--solver average ..."). With a slot the
// cost is the slot's (docs/model.md, "The cost"): the audit also checks that policy.h5 carries
// it and that V_0 >= g(z) holds with the slot's g.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "check.hpp"
#include "flock/model.h"
#include "flockgen/error.hpp"
#include "flockgen/policy_file.hpp"
#include "flockgen/reference.hpp"
#include "flockgen/rng.hpp"
#include "flockgen/samples.hpp"

using namespace flockgen;

namespace {

// Checks samples.leader_next against the leader model of the policy's config.
void audit_leader(const PolicyFile& p)
{
    Config c;
    apply_toml_text(c, p.config, "policy.h5 /params/config");
    c.validate();
    const std::vector<double> prob = leader_probabilities(c);
    const uint32_t n = p.samples.commands();
    CHECK(!c.leader_transitions.empty(), "the policy records no per-command leader rows");
    long bad = 0, empty_u = 0;
    for (uint32_t i = 0; i < p.samples.count(); ++i) {
        double lo = 0, hi = 1;  // the u that gives every offset of sample i
        for (uint32_t cmd = 0; cmd < n; ++cmd) {
            const int o = p.samples.leader_next(i, cmd);
            if (o < -1 || o > 1 || prob[cmd * 3 + static_cast<uint32_t>(o + 1)] <= 0) {
                if (bad++ < 5) std::fprintf(stderr, "sample %u command %u: offset %d has probability 0\n", i, cmd, o);
                continue;
            }
            double below = 0;
            for (int k = 0; k < o + 1; ++k) below += prob[cmd * 3 + static_cast<uint32_t>(k)];
            lo = std::max(lo, below - 1e-12);
            hi = std::min(hi, below + prob[cmd * 3 + static_cast<uint32_t>(o + 1)] + 1e-12);
        }
        if (lo >= hi && empty_u++ < 5) std::fprintf(stderr, "sample %u: no one u gives its offsets\n", i);
    }
    CHECK(bad == 0, "%ld leader offsets outside their row's support", bad);
    CHECK(empty_u == 0, "%ld samples whose offsets no single u explains", empty_u);
    std::printf("audit: leader_next of %u samples x %u commands matches the per-command rows\n", p.samples.count(), n);
}

// Recomputes the backup of `states` random states of policy.h5 at path from its own V_1 and
// samples and compares with its V_0 and F_0 (the stationary mode: also V_0 - V_1 constant).
// check_leader: also the leader rows (audit_leader); check_slot: the slot the file carries.
void audit_policy(const std::string& path, int states, bool check_leader, bool check_slot, double slot_bearing_deg,
                  double slot_width_deg)
{
    try {
        const PolicyFile p = read_policy_file(path);
        CHECK(p.v1.size() == p.v0.size() && !p.v1.empty(), "V1 missing");
        if (check_leader) audit_leader(p);
        const double rad = FLOCK_PI / 180.0;
        if (check_slot)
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
        Config recorded;
        apply_toml_text(recorded, p.config, "policy.h5 /params/config");
        if (recorded.solver_mode == "average") {
            // The stationary mode's claim: V_0 - V_1 is constant within its tolerance.
            double lo = INFINITY, hi = -INFINITY;
            for (size_t i = 0; i < p.v0.size(); ++i) {
                lo = std::min(lo, static_cast<double>(p.v0[i]) - p.v1[i]);
                hi = std::max(hi, static_cast<double>(p.v0[i]) - p.v1[i]);
            }
            CHECK(hi - lo < recorded.tolerance_m, "stationary policy: span of V0 - V1 is %.3g m (tolerance %.3g m)",
                  hi - lo, recorded.tolerance_m);
            std::printf("audit: stationary, span of V0 - V1 %.3g m, average g per step %.4g m\n", hi - lo, 0.5 * (lo + hi));
        }
        CHECK(v_bad == 0, "%ld of %ld states: V0 differs from the audit", v_bad, checked);
        // V_0 >= g holds for the finite horizon (V_1 >= 0); the stationary mode's values are
        // relative (docs/model.md "The stationary policy") and may lie below g.
        if (recorded.solver_mode != "average")
            CHECK(below_g == 0, "%ld of %ld states: V0 below the cost g", below_g, checked);
        CHECK(f_bad == 0, "%ld of %ld states: F0 differs from the audit (not a tie)", f_bad, checked);
        std::printf("audit: %ld states, worst relative V0 error %.3g, %ld with boundary slack, %ld F0 ties\n", checked,
                    worst, with_slack, f_tie);
    } catch (const Error& e) {
        CHECK(false, "%s", e.what());
    }
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc >= 3 && std::string(argv[1]) == "--file") {  // audit a policy.h5 solved elsewhere, keep it
        audit_policy(argv[2], argc > 3 ? std::atoi(argv[3]) : 3000, false, false, 0.0, 0.0);
        return flockgen_test::failures() ? 1 : 0;
    }
    if (argc < 3) {
        std::fprintf(stderr, "usage: test_bellman_audit FLOCKGEN WORKDIR [PRESET] [STATES] [CONFIG] [EXTRA]\n"
                             "       test_bellman_audit --file POLICY.h5 [STATES]\n");
        return 2;
    }
    const std::string flockgen = argv[1], dir = argv[2];
    const std::string preset = argc > 3 ? argv[3] : "tiny";
    const int states = argc > 4 ? std::atoi(argv[4]) : 3000;
    auto arg = [&](int i) { return argc > i && std::string(argv[i]) != "-" ? std::string(argv[i]) : std::string(); };
    const std::string config = arg(5);
    const std::string extra = arg(6).empty() ? std::string() : " " + arg(6);
    const bool slot = argc > 8;
    const double slot_bearing_deg = slot ? std::atof(argv[7]) : 0.0, slot_width_deg = slot ? std::atof(argv[8]) : 0.0;
    const std::string out = dir + "/audit_" + preset + (slot ? "_slot_" : "_") + std::to_string(getpid()) + ".h5";
    std::string cmd = "'" + flockgen + "' --preset " + preset + " --seed 11 -q" + extra + " -o '" + out + "'" +
                      (config.empty() ? "" : " -c '" + config + "'");
    if (slot)
        cmd += std::string(" --set cost.slot_bearing_deg=") + argv[7] + " --set cost.slot_width_deg=" + argv[8];
    const int rc = std::system(cmd.c_str());
    CHECK(rc == 0, "'%s' exited with %d", cmd.c_str(), rc);
    if (rc != 0) return 1;
    audit_policy(out, states, !config.empty(), true, slot_bearing_deg, slot_width_deg);
    std::remove(out.c_str());
    std::remove((out.substr(0, out.size() - 3) + ".flkt").c_str());
    return flockgen_test::failures() ? 1 : 0;
}

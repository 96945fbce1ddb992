// Unit tests of the generator library: rng, kinematics, config, roll data,
// samples, the quantizer identity used by the hot loop, and the solver's
// determinism, fast-path identity, behaviour and mirror symmetry.
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <algorithm>
#include <functional>
#include <string>
#include <unistd.h>
#include <vector>

#include "flock/model.h"
#include "check.hpp"
#include "flockgen/config.hpp"
#include "flockgen/error.hpp"
#include "flockgen/kinematics.hpp"
#include "flockgen/rng.hpp"
#include "flockgen/roll_data.hpp"
#include "flockgen/samples.hpp"
#include "flockgen/solver.hpp"
#include "flockgen/sweep.hpp"
#if FLOCKGEN_MPI
#include "flockgen/distributed.hpp"
#endif

using namespace flockgen;

namespace {

constexpr double kDeg = FLOCK_PI / 180.0;

void test_rng()
{
    // The standard fixes mt19937_64: the 10000th output of a default-seeded engine.
    std::mt19937_64 e;
    e.discard(9999);
    CHECK(e() == 9981545732273789042ull, "mt19937_64 is not the standard engine");
    Rng a(42), b(42), c(43);
    bool same = true, differ = false;
    for (int i = 0; i < 100; ++i) {
        const double x = a.uniform01(), y = b.uniform01(), z = c.uniform01();
        same = same && x == y;
        differ = differ || x != z;
        CHECK(x >= 0.0 && x < 1.0, "uniform01 out of range: %g", x);
    }
    CHECK(same, "same seed gave different numbers");
    CHECK(differ, "different seeds gave the same numbers");
    Rng n(7);
    double s = 0, s2 = 0;
    const int count = 200000;
    for (int i = 0; i < count; ++i) {
        const double x = n.normal();
        s += x;
        s2 += x * x;
    }
    const double mean = s / count, var = s2 / count - mean * mean;
    CHECK(std::fabs(mean) < 0.01, "normal mean %g", mean);
    CHECK(std::fabs(var - 1.0) < 0.02, "normal variance %g", var);
    Rng k(9);
    int hist[3] = {0, 0, 0};
    for (int i = 0; i < 30000; ++i) ++hist[k.index(3)];
    for (int h : hist) CHECK(std::abs(h - 10000) < 500, "index(3) histogram %d", h);
}

void test_kinematics()
{
    std::vector<double> e(41, 0.0);
    StepOutcome o = integrate_step(18.0, 0.0, e.data(), e.size(), 0.05, 9.81);
    CHECK(std::fabs(o.dx_m - 36.0) < 1e-9 && std::fabs(o.dy_m) < 1e-12 && o.dpsi_rad == 0.0,
          "straight flight: %g %g %g", o.dx_m, o.dy_m, o.dpsi_rad);
    // Constant 20 deg roll: a right turn of radius s^2 / (g tan phi).
    const double phi = 20 * kDeg, s = 18.0, g = 9.81;
    o = integrate_step(s, phi, e.data(), e.size(), 0.05, g);
    const double rate = -g / s * std::tan(phi), dpsi = rate * 2.0, R = s / std::fabs(rate);
    CHECK(std::fabs(o.dpsi_rad - dpsi) < 1e-9, "heading change %g vs %g", o.dpsi_rad, dpsi);
    CHECK(std::fabs(o.dx_m - R * std::sin(std::fabs(dpsi))) < 1e-6, "dx %g", o.dx_m);
    CHECK(std::fabs(o.dy_m + R * (1 - std::cos(dpsi))) < 1e-6, "dy %g (right turn must go right)", o.dy_m);
    CHECK(o.dy_m < 0 && o.dpsi_rad < 0, "positive roll must turn right");
    CHECK(std::fabs(o.roll_end_rad - phi) < 1e-15, "final roll");
    // Error trajectory: roll ramps 0 -> 10 deg; the final roll is r + e(last).
    std::vector<double> ramp(41);
    for (size_t j = 0; j < ramp.size(); ++j) ramp[j] = -10 * kDeg * (1.0 - static_cast<double>(j) / 40.0);
    o = integrate_step(s, 10 * kDeg, ramp.data(), ramp.size(), 0.05, g);
    CHECK(std::fabs(o.roll_end_rad - 10 * kDeg) < 1e-15, "final roll of a ramp");
    // Linear roll => psi' = -(g/s) tan(phi(t)); integrate numerically finer.
    double psi = 0;
    const int fine = 200000;
    for (int i = 0; i < fine; ++i) {
        const double t = (i + 0.5) * 2.0 / fine;
        psi += -g / s * std::tan(10 * kDeg * t / 2.0) * 2.0 / fine;
    }
    CHECK(std::fabs(o.dpsi_rad - psi) < 1e-9, "ramp heading %g vs %g", o.dpsi_rad, psi);
    // apply_step: heading north, 36 m straight => 36 m north.
    const Pose p = apply_step({10, 20, FLOCK_PI / 2}, integrate_step(18.0, 0.0, e.data(), e.size(), 0.05, 9.81));
    CHECK(std::fabs(p.x_m - 10) < 1e-9 && std::fabs(p.y_m - 56) < 1e-9, "apply_step %g %g", p.x_m, p.y_m);
}

void expect_error(const std::function<void()>& f, const char* needle)
{
    try {
        f();
        CHECK(false, "expected an error containing '%s'", needle);
    } catch (const Error& e) {
        CHECK(std::strstr(e.what(), needle) != nullptr, "error '%s' does not mention '%s'", e.what(), needle);
    }
}

void test_config()
{
    for (const auto& name : Config::preset_names()) {
        Config c = Config::preset(name);
        c.validate();
        const flock_grid_t g = c.grid();
        CHECK(flock_grid_validate(&g) == FLOCK_OK, "preset %s grid invalid", name.c_str());
        // Canonical TOML round trip.
        Config d;
        apply_toml_text(d, c.canonical_toml(), "canonical");
        CHECK(d.canonical_toml() == c.canonical_toml(), "canonical round trip of %s", name.c_str());
        CHECK(d.hash() == c.hash(), "hash of %s", name.c_str());
    }
    // The paper preset is the runtime's paper grid, bit for bit.
    flock_grid_t paper;
    flock_grid_init_paper(&paper);
    const flock_grid_t g = Config::preset("paper").grid();
    CHECK(std::memcmp(&paper, &g, sizeof g) == 0, "paper preset grid differs from flock_grid_init_paper");
    CHECK(Config::preset("paper").hash() != Config::preset("quick").hash(), "hash ignores the preset");
    Config c = Config::preset("quick");
    apply_override(c, "solver.samples_np=17");
    apply_override(c, "grid.z1={first_m=-50.0,step_m=10.0,count=11}");
    CHECK(c.samples_np == 17 && c.z1.count == 11, "overrides not applied");
    expect_error([] { Config x; apply_override(x, "solver.nonsense=1"); }, "unknown key");
    expect_error([] { Config x; apply_toml_text(x, "[solver]\nsamples_np = \"many\"\n", "t"); }, "integer");
    expect_error([] { Config x; apply_toml_text(x, "[solver\n", "t"); }, "t:");
    expect_error([] { Config x = Config::preset("tiny"); x.z1.count = -3; x.validate(); }, "grid.z1.count");
    expect_error([] { Config x = Config::preset("tiny"); x.commands = {-25, 10, 6}; x.validate(); }, "0 deg");
    expect_error([] { Config x = Config::preset("tiny"); x.commands.count = 0; x.validate(); }, "empty");
    expect_error([] { Config x = Config::preset("tiny"); x.leader_weights = {0, 0, 0}; x.validate(); }, "empty");
    expect_error([] { Config x = Config::preset("tiny"); x.z3.count = 10; x.validate(); }, "360");
    expect_error([] { Config::preset("huge"); }, "unknown preset");
    // The slot: in the canonical text (and so the hash) only when set; degrees to radians in one rounding.
    {
        Config plain = Config::preset("tiny"), slot = plain;
        CHECK(plain.canonical_toml().find("slot_") == std::string::npos, "canonical text names an unset slot");
        apply_override(slot, "cost.slot_bearing_deg=-90");
        apply_override(slot, "cost.slot_width_deg=45");
        slot.validate();
        const std::string text = slot.canonical_toml();
        CHECK(text.find("beta_per_m = 0.050000000000000003\nslot_bearing_deg = -90.0\nslot_width_deg = 45.0\n") !=
                  std::string::npos,
              "canonical slot: %s", text.c_str());
        CHECK(slot.hash() != plain.hash(), "hash ignores the slot");
        Config back;
        apply_toml_text(back, text, "canonical");
        CHECK(back.canonical_toml() == text && back.hash() == slot.hash(), "slot canonical round trip");
        const flock_cost_params_t k = slot.cost();
        CHECK(k.slot_bearing_rad == -FLOCK_PI_F / 2.0f && k.slot_width_rad == FLOCK_PI_F / 4.0f, "slot in rad");
        CHECK(flock_cost_params_validate(&k) == FLOCK_OK, "slot rejected by the runtime");
        slot.slot_bearing_deg = 180.0;
        slot.slot_width_deg = 360.0;
        slot.validate();
        const flock_cost_params_t e = slot.cost();
        CHECK(e.slot_bearing_rad == FLOCK_PI_F && e.slot_width_rad == FLOCK_TWO_PI_F, "edge values in rad");
        CHECK(flock_cost_params_validate(&e) == FLOCK_OK, "180 / 360 deg rejected by the runtime");
        const flock_cost_params_t none = plain.cost();
        CHECK(none.slot_bearing_rad == 0.0f && none.slot_width_rad == 0.0f, "no slot is not zero");
    }
    expect_error([] { Config x = Config::preset("tiny"); x.slot_width_deg = 361; x.validate(); }, "slot_width_deg");
    expect_error([] { Config x = Config::preset("tiny"); x.slot_width_deg = -1; x.validate(); }, "slot_width_deg");
    expect_error([] { Config x = Config::preset("tiny"); x.slot_width_deg = 30; x.slot_bearing_deg = 190; x.validate(); },
                 "slot_bearing_deg must be in [-180, 180]");
    expect_error([] { Config x = Config::preset("tiny"); x.slot_bearing_deg = 90; x.validate(); }, "needs");
    expect_error([] { Config x; apply_toml_text(x, "[cost]\nslot_width_deg = \"wide\"\n", "t"); }, "t:");
}

void test_roll_data()
{
    const Config c = Config::preset("tiny");
    SyntheticRollParams p;
    p.windows = 900;
    const RollData d = SyntheticRollModel(p).collect(c.command_values_rad(), 2.0, 5);
    d.validate(2.0, "synthetic");
    CHECK(d.samples() == 41, "samples %u", d.samples());
    const uint32_t total = d.count(Family::decrease) + d.count(Family::hold) + d.count(Family::increase);
    CHECK(total == 900, "windows %u", total);
    for (int f = 0; f < 3; ++f) CHECK(d.count(static_cast<Family>(f)) > 200, "family %d too small", f);
    // A decrease starts ~one step above the new setpoint and settles near it.
    double e0 = 0, e2 = 0;
    const uint32_t n = d.count(Family::decrease);
    for (uint32_t j = 0; j < n; ++j) {
        e0 += d.trajectory(Family::decrease, j)[0];
        e2 += d.trajectory(Family::decrease, j)[40];
    }
    e0 /= n;
    e2 /= n;
    CHECK(std::fabs(e0 - 10 * kDeg) < 3 * kDeg, "decrease e(0) mean %g deg", e0 / kDeg);
    CHECK(std::fabs(e2) < 2 * kDeg, "decrease e(2) mean %g deg", e2 / kDeg);
    // Same seed, same data; file round trip keeps every value.
    const RollData again = SyntheticRollModel(p).collect(c.command_values_rad(), 2.0, 5);
    CHECK(again.values(Family::hold) == d.values(Family::hold), "synthetic data not deterministic");
    const std::string path = "test_gen_unit_roll_" + std::to_string(getpid()) + ".h5";
    write_roll_data(path, d);
    const RollData back = read_roll_data(path, 2.0);
    for (int f = 0; f < 3; ++f)
        CHECK(back.values(static_cast<Family>(f)) == d.values(static_cast<Family>(f)), "round trip family %d", f);
    CHECK(back.dt_s() == d.dt_s(), "dt");
    expect_error([&] { read_roll_data(path, 3.0); }, "step");
    std::remove(path.c_str());
    expect_error([] { read_roll_data("/nonexistent/roll.h5", 2.0); }, "cannot open");
}

void test_samples_mirror()
{
    Config c = Config::preset("tiny");
    c.mirror = true;
    c.samples_np = 10;
    c.validate();
    const RollData roll = SyntheticRollModel(c.roll_model).collect(c.command_values_rad(), c.step_s, 3);
    const SampleSet s = build_samples(c, roll);
    CHECK(s.count() == 20 && s.mirrored(), "mirrored count %u", s.count());
    const uint32_t n = s.commands();
    for (uint32_t i = 0; i < 10; ++i)
        for (uint32_t k = 0; k < n; ++k) {
            const StepOutcome& a = s.follower(i, k, Family::increase);
            const StepOutcome& m = s.follower(10 + i, n - 1 - k, Family::decrease);
            CHECK(a.dx_m == m.dx_m && a.dy_m == -m.dy_m && a.dpsi_rad == -m.dpsi_rad &&
                      a.roll_end_rad == -m.roll_end_rad,
                  "mirror sample %u %u", i, k);
            CHECK(s.leader_next(i, k) == -s.leader_next(10 + i, n - 1 - k), "mirror leader_next");
        }
    // Leader model: uniform over U(z6).
    Config u = Config::preset("tiny");
    u.samples_np = 3000;
    const SampleSet su = build_samples(u, roll);
    int hist[3] = {0, 0, 0};
    for (uint32_t i = 0; i < su.count(); ++i) ++hist[su.leader_next(i, 3) + 1];
    for (int h : hist) CHECK(std::abs(h - 1000) < 120, "leader next histogram %d", h);
    for (uint32_t i = 0; i < su.count(); ++i) CHECK(su.leader_next(i, 0) >= 0, "leader below the command set");
}

// dynamics.drift_sigma_m: one displacement per sample added to the follower's outcomes only, the
// same for every command and family; the other draws and the canonical text without it unchanged.
void test_samples_drift()
{
    Config c = Config::preset("tiny");
    c.samples_np = 400;
    c.validate();
    Config d = c;
    d.drift_sigma_m = 2.5;
    d.validate();
    CHECK(c.canonical_toml().find("drift_sigma_m") == std::string::npos, "no drift key without drift");
    CHECK(d.canonical_toml().find("drift_sigma_m = 2.5") != std::string::npos, "drift key when set");
    const RollData roll = SyntheticRollModel(c.roll_model).collect(c.command_values_rad(), c.step_s, 3);
    const SampleSet a = build_samples(c, roll), b = build_samples(d, roll);
    const uint32_t n = a.commands();
    double sx = 0, sxx = 0, sy = 0;
    for (uint32_t i = 0; i < a.count(); ++i) {
        CHECK(a.airspeed_mps[2 * i] == b.airspeed_mps[2 * i], "airspeed draws unchanged");
        const double nx = b.follower(i, 0, Family::hold).dx_m - a.follower(i, 0, Family::hold).dx_m;
        const double ny = b.follower(i, 0, Family::hold).dy_m - a.follower(i, 0, Family::hold).dy_m;
        for (uint32_t k = 0; k < n; ++k)
            for (int f = 0; f < 3; ++f) {
                const Family fam = static_cast<Family>(f);
                const StepOutcome &fa = a.follower(i, k, fam), &fb = b.follower(i, k, fam);
                CHECK(std::fabs(fb.dx_m - fa.dx_m - nx) < 1e-9 && std::fabs(fb.dy_m - fa.dy_m - ny) < 1e-9 &&
                          fb.dpsi_rad == fa.dpsi_rad && fb.roll_end_rad == fa.roll_end_rad,
                      "drift sample %u %u %d", i, k, f);
                const StepOutcome &la = a.leader(i, k, fam), &lb = b.leader(i, k, fam);
                CHECK(la.dx_m == lb.dx_m && la.dy_m == lb.dy_m && la.dpsi_rad == lb.dpsi_rad, "leader unchanged");
            }
        sx += nx;
        sxx += nx * nx;
        sy += ny;
    }
    const double m = sx / a.count(), sd = std::sqrt(sxx / a.count() - m * m);
    CHECK(std::fabs(m) < 0.4 && std::fabs(sy / a.count()) < 0.4 && std::fabs(sd - 2.5) < 0.3,
          "drift mean %g sd %g", m, sd);
    d.drift_sigma_m = -1;
    expect_error([&] { d.validate(); }, "drift_sigma_m");
}

// The identity the AVX-512 path relies on: for finite v and n in [1, 65536],
//   flock_axis_round(fl(v - 1/2), n, clamp) == floor(min(max(v, 0), n - 1/2)).
void test_round_identity()
{
    const uint32_t counts[] = {1, 2, 7, 121, 65536};
    long bad = 0, tried = 0;
    auto check = [&](float v) {
        for (uint32_t n : counts) {
            uint32_t cl = 0;
            const uint32_t a = flock_axis_round(v - 0.5f, n, 0u, &cl);
            const float c = std::fmin(std::fmax(v, 0.0f), static_cast<float>(n) - 0.5f);
            const uint32_t b = static_cast<uint32_t>(std::floor(c));
            ++tried;
            if (a != b && bad++ < 5) std::fprintf(stderr, "v = %.9g n = %u: %u vs %u\n", v, n, a, b);
        }
    };
    // Every float in [0.25, 4) and in (-2, -0.25], then +-4096 ulps around every half-integer and integer up to 130.
    for (float v = 0.25f; v < 4.0f; v = std::nextafter(v, 10.0f)) check(v);
    for (float v = -0.25f; v > -2.0f; v = std::nextafter(v, -10.0f)) check(v);
    for (float v = -0.25f; v < 0.25f; v += 1e-5f) check(v);
    for (int k = 0; k <= 260; ++k) {
        float v = 0.5f * static_cast<float>(k);
        for (int i = 0; i < 4096; ++i) v = std::nextafter(v, -1e9f);
        for (int i = 0; i < 8192; ++i, v = std::nextafter(v, 1e9f)) check(v);
    }
    Rng r(11);
    for (int i = 0; i < 200000; ++i) check(static_cast<float>((r.uniform01() - 0.3) * 2e5));
    CHECK(bad == 0, "%ld of %ld values differ", bad, tried);
}

struct Capture : StageSink {
    uint32_t want;
    std::vector<float> v;
    explicit Capture(uint32_t k) : want(k) {}
    void stage(uint32_t k, const float* values, const int8_t*) override
    {
        if (k == want) v.assign(values, values + count);
    }
    size_t count = 0;
};

// A test problem: a preset (tiny, or micro where the grid's extent is not the point) with
// mirrored samples or not, and a slot or none.
struct Problem {
    Config c;
    RollData roll;
    SampleSet samples;
    Problem(const char* preset, bool mirror, double slot_bearing_deg = 0.0, double slot_width_deg = 0.0)
    {
        c = Config::preset(preset);
        c.mirror = mirror;
        c.slot_bearing_deg = slot_bearing_deg;
        c.slot_width_deg = slot_width_deg;
        c.validate();
        roll = SyntheticRollModel(c.roll_model).collect(c.command_values_rad(), c.step_s, c.roll_seed);
        samples = build_samples(c, roll);
    }
};

uint32_t flat(const flock_grid_t& g, const uint32_t idx[6])
{
    uint32_t f = 0;
    flock_grid_flat_index(&g, idx, &f);
    return f;
}

void test_solver_determinism_and_fast_path()
{
    Problem t("tiny", false);
    const flock_grid_t g = t.c.grid();
    Solver solver(g, t.c.cost(), t.samples);
    solver.set_kernel(Kernel::reference);  // the merged kernel: test_gen_kernel.cpp
    omp_set_num_threads(1);
    const Solution one = solver.solve(2, nullptr, nullptr);
    omp_set_num_threads(2);
    const Solution two = solver.solve(2, nullptr, nullptr);
    CHECK(std::memcmp(one.v0.data(), two.v0.data(), one.v0.size() * 4) == 0, "V0 depends on the thread count");
    CHECK(one.f0 == two.f0, "F0 depends on the thread count");
    solver.set_fast_path(false);
    const Solution plain = solver.solve(2, nullptr, nullptr);
    CHECK(std::memcmp(one.v0.data(), plain.v0.data(), one.v0.size() * 4) == 0,
          "fast path and flock_axis_round path differ");
    CHECK(one.f0 == plain.f0, "fast path and flock_axis_round path give different F0");
    // Behaviour: same heading, wings level, far to the leader's left => turn right (+1).
    const uint32_t zr = 3;  // 0 deg on the 7-value command axis
    const uint32_t left[6] = {10, 18, 0, zr, zr, zr}, right[6] = {10, 2, 0, zr, zr, zr};
    CHECK(one.f0[flat(g, left)] == 1, "far left: F0 = %d, expected +1 (right turn)", one.f0[flat(g, left)]);
    CHECK(one.f0[flat(g, right)] == -1, "far right: F0 = %d, expected -1 (left turn)", one.f0[flat(g, right)]);
    // Behind and to the left, heading 90 deg off to the left (z3 = +90): turn right.
    const uint32_t away[6] = {10, 14, 3, zr, zr, zr};
    CHECK(one.f0[flat(g, away)] == 1, "heading away to the left: F0 = %d", one.f0[flat(g, away)]);
    // Values: at least g, and inside the annulus with the same heading cheaper than far out.
    const uint32_t inside[6] = {10, 13, 0, zr, zr, zr};  // z2 = 60 m
    CHECK(one.v0[flat(g, inside)] < one.v0[flat(g, left)], "annulus not cheaper than far away");
}

void test_mirror_symmetry()
{
    Problem t("micro", true);
    const flock_grid_t g = t.c.grid();
    Solver solver(g, t.c.cost(), t.samples);
    Capture cap(1);
    cap.count = solver.points();
    const Solution sol = solver.solve(3, &cap, nullptr);
    const uint32_t n1 = g.axis[0].count, n2 = g.axis[1].count, n3 = g.axis[2].count, nc = g.axis[3].count;
    const uint32_t n12 = n1 * n2;
    std::vector<float> q(3ull * n12), qm(3ull * n12);
    long compared = 0, off = 0, f_mismatch = 0, f_compared = 0, v_off = 0;
    float worst = 0;
    Rng r(5);
    for (int trial = 0; trial < 120; ++trial) {
        uint32_t i3 = static_cast<uint32_t>(r.index(n3)), i4 = static_cast<uint32_t>(r.index(nc)),
                 i5 = static_cast<uint32_t>(r.index(nc)), i6 = static_cast<uint32_t>(r.index(nc));
        const uint32_t s = i3 + n3 * (i4 + nc * (i5 + nc * i6));
        const uint32_t m3 = (n3 - i3) % n3;
        const uint32_t ms = m3 + n3 * ((nc - 1 - i4) + nc * ((nc - 1 - i5) + nc * (nc - 1 - i6)));
        int8_t oa[3], ob[3];
        uint32_t na = 0, nb = 0;
        solver.slice_q(s, cap.v.data(), q.data(), oa, &na);
        solver.slice_q(ms, cap.v.data(), qm.data(), ob, &nb);
        CHECK(na == nb, "action counts differ under mirroring");
        for (uint32_t a = 0; a < na; ++a) {
            uint32_t b = 0;
            while (b < nb && ob[b] != -oa[a]) ++b;
            CHECK(b < nb, "mirrored action missing");
            for (uint32_t j2 = 0; j2 < n2; ++j2)
                for (uint32_t j1 = 0; j1 < n1; ++j1) {
                    const float x = q[a * n12 + j2 * n1 + j1];
                    const float y = qm[b * n12 + (n2 - 1 - j2) * n1 + j1];
                    ++compared;
                    if (std::fabs(x - y) > 1e-4f * (1.0f + std::fabs(x))) {
                        ++off;
                    }
                }
        }
        for (uint32_t j2 = 0; j2 < n2; ++j2)
            for (uint32_t j1 = 0; j1 < n1; ++j1) {
                const int8_t f = sol.f0[static_cast<size_t>(s) * n12 + j2 * n1 + j1];
                const int8_t fm = sol.f0[static_cast<size_t>(ms) * n12 + (n2 - 1 - j2) * n1 + j1];
                const float v = sol.v0[static_cast<size_t>(s) * n12 + j2 * n1 + j1];
                const float vm = sol.v0[static_cast<size_t>(ms) * n12 + (n2 - 1 - j2) * n1 + j1];
                ++f_compared;
                if (f != -fm) ++f_mismatch;
                const float rel = std::fabs(v - vm) / (1.0f + std::fabs(v));
                if (rel > 1e-3f) ++v_off;
                worst = std::max(worst, rel);
            }
    }
    // A sample whose z' lies within float error of a rounding boundary may land
    // on different sides in a state and its mirror image (the float arithmetic
    // is not exactly odd), shifting that Q by one cell's value / N; that touches
    // well under 1% of the values. A sign error anywhere breaks most of them.
    CHECK(off <= compared / 100, "%ld of %ld Q-values not mirror-symmetric", off, compared);
    CHECK(f_mismatch <= f_compared / 100, "%ld of %ld F0 entries not antisymmetric", f_mismatch, f_compared);
    CHECK(v_off <= f_compared / 100, "%ld of %ld V0 values not symmetric", v_off, f_compared);
    CHECK(worst < 0.02f, "worst relative V0 asymmetry %g", worst);
    std::printf("  mirror: %ld/%ld Q off, %ld/%ld F0 off, %ld V0 off, worst V0 %.2g\n", off, compared, f_mismatch,
                f_compared, v_off, worst);
}

// Slots at +theta and -theta with mirrored samples: each policy is the other's mirror image
// (docs/generator.md, "One flock, several tables"). The cost is mirrored exactly (test_model);
// the transitions are mirrored only to float rounding, as in test_mirror_symmetry.
void test_mirrored_slot_pair()
{
    Problem a("micro", true, 60.0, 70.0), b("micro", true, -60.0, 70.0);
    CHECK(a.samples.count() == b.samples.count(), "sample sets differ");
    const flock_grid_t g = a.c.grid();
    Solver sa(g, a.c.cost(), a.samples), sb(g, b.c.cost(), b.samples);
    Capture ca(1), cb(1);
    ca.count = cb.count = sa.points();
    const Solution A = sa.solve(3, &ca, nullptr), B = sb.solve(3, &cb, nullptr);
    const uint32_t n1 = g.axis[0].count, n2 = g.axis[1].count, n3 = g.axis[2].count, nc = g.axis[3].count;
    const uint32_t n12 = n1 * n2, slices = n3 * nc * nc * nc;
    long f_off = 0, f_exact = 0, v_off = 0, q_off = 0, q_compared = 0, asym = 0;
    float worst = 0;
    std::vector<float> q(3ull * n12), qm(3ull * n12);
    for (uint32_t s = 0; s < slices; ++s) {
        const uint32_t i3 = s % n3, i4 = s / n3 % nc, i5 = s / n3 / nc % nc, i6 = s / n3 / nc / nc;
        const uint32_t ms = (n3 - i3) % n3 + n3 * ((nc - 1 - i4) + nc * ((nc - 1 - i5) + nc * (nc - 1 - i6)));
        for (uint32_t j2 = 0; j2 < n2; ++j2)
            for (uint32_t j1 = 0; j1 < n1; ++j1) {
                const size_t x = static_cast<size_t>(s) * n12 + j2 * n1 + j1;
                const size_t y = static_cast<size_t>(ms) * n12 + (n2 - 1 - j2) * n1 + j1;
                if (A.f0[x] != -B.f0[y]) ++f_off;
                if (A.f0[x] == -B.f0[y] && A.v0[x] == B.v0[y]) ++f_exact;
                const float rel = std::fabs(A.v0[x] - B.v0[y]) / (1.0f + std::fabs(A.v0[x]));
                if (rel > 1e-3f) ++v_off;
                worst = std::max(worst, rel);
                // The slot does break the symmetry within one table: A against its own mirror image.
                if (A.f0[x] != -A.f0[y]) ++asym;
            }
        if (s % 7 != 0) continue;  // Q on every seventh slice pair
        int8_t oa[3], ob[3];
        uint32_t na = 0, nb = 0;
        sa.slice_q(s, ca.v.data(), q.data(), oa, &na);
        sb.slice_q(ms, cb.v.data(), qm.data(), ob, &nb);
        CHECK(na == nb, "action counts differ under mirroring");
        for (uint32_t k = 0; k < na; ++k) {
            uint32_t m = 0;
            while (m < nb && ob[m] != -oa[k]) ++m;
            CHECK(m < nb, "mirrored action missing");
            for (uint32_t j2 = 0; j2 < n2; ++j2)
                for (uint32_t j1 = 0; j1 < n1; ++j1) {
                    const float x = q[k * n12 + j2 * n1 + j1], y = qm[m * n12 + (n2 - 1 - j2) * n1 + j1];
                    ++q_compared;
                    if (std::fabs(x - y) > 1e-4f * (1.0f + std::fabs(x))) ++q_off;
                }
        }
    }
    const long n = static_cast<long>(slices) * n12;
    // Same bound as test_mirror_symmetry: float rounding moves well under 1%; a wrong sign or a slot
    // drawn on the wrong side breaks most of them (the slot makes A itself far from symmetric).
    CHECK(q_off <= q_compared / 100, "%ld of %ld Q-values of the pair not mirrored", q_off, q_compared);
    CHECK(f_off <= n / 100, "%ld of %ld F0 entries of the pair not mirrored", f_off, n);
    CHECK(v_off <= n / 100, "%ld of %ld V0 values of the pair not mirrored", v_off, n);
    CHECK(worst < 0.02f, "worst relative V0 difference of the pair %g", worst);
    CHECK(asym > n / 20, "a slot at 60 deg left the policy mirror-symmetric (%ld of %ld differ)", asym, n);
    std::printf("  slot pair +-60 deg: %ld/%ld Q off, %ld/%ld F0 off, %ld V0 off, worst V0 %.2g, %ld/%ld (F0, V0) "
                "exact; one table against its own mirror: %ld F0 differ\n",
                q_off, q_compared, f_off, n, v_off, worst, f_exact, n, asym);
}


// A StageExchange that computes each stage's representatives in two halves in
// a changing order (as two ranks would) in its own arrays: solve() must give
// the single-process result bit for bit.
class SplitStages : public StageExchange {
public:
    SplitStages(const Solver& s) : v_{std::vector<float>(s.points()), std::vector<float>(s.points())}, f_(s.points())
    {
        s.terminal(v_[0].data());
    }
    float* values(int which) override { return v_[which].data(); }
    int8_t* policy() override { return f_.data(); }
    void stage(const Solver& solver, uint32_t k, const std::vector<uint32_t>& reps, const std::vector<uint32_t>& copies,
               const float* v_next, float* v_cur, int8_t* f_cur, Progress* progress) override
    {
        std::vector<uint32_t> part[2];
        for (size_t i = 0; i < reps.size(); ++i) part[(i * 7 + k) % 3 == 0 ? 0 : 1].push_back(reps[i]);
        std::vector<double> seconds(solver.slices(), -1.0);
        solver.backup_slices(part[1], v_next, v_cur, f_cur, progress, 1.0, seconds.data());
        solver.backup_slices(part[0], v_next, v_cur, f_cur, progress, 1.0, seconds.data());
        for (uint32_t s : reps) CHECK(seconds[s] >= 0.0, "slice %u has no measured time", s);
        solver.copy_slices(copies, v_cur, f_cur);
        ++stages;
    }
    void staged(uint32_t) override {}
    void finish(const float* v0, const int8_t* f0, Solution& sol) override
    {
        sol.v0.assign(v0, v0 + f_.size());
        sol.f0.assign(f0, f0 + f_.size());
    }
    int stages = 0;

private:
    std::vector<float> v_[2];
    std::vector<int8_t> f_;
};

void test_stage_exchange()
{
    Problem t("micro", false);
    const flock_grid_t g = t.c.grid();
    Solver solver(g, t.c.cost(), t.samples);
    const Solution one = solver.solve(3, nullptr, nullptr);
    SplitStages split(solver);
    const Solution two = solver.solve(3, nullptr, nullptr, &split);
    CHECK(split.stages == 3, "exchange saw %d stages, expected 3", split.stages);
    CHECK(two.v0.size() == one.v0.size() && std::memcmp(one.v0.data(), two.v0.data(), one.v0.size() * 4) == 0,
          "V0 depends on how the slices are split");
    CHECK(one.f0 == two.f0, "F0 depends on how the slices are split");
    uint64_t work = 0;
    for (uint32_t s = 0; s < solver.slices(); ++s) work += solver.slice_work(s);
    CHECK(work * 3 == solver.work(3), "slice_work sums to %llu per stage, work() says %llu",
          static_cast<unsigned long long>(work), static_cast<unsigned long long>(solver.work(3) / 3));
}

void test_sweep_list()
{
    const auto e = parse_sweep_list("# comment\n\n  a preset=tiny solver.seed=7  # why\nb config=x.toml\n", "l.txt", "dir");
    CHECK(e.size() == 2, "%zu entries, expected 2", e.size());
    CHECK(e[0].name == "a" && e[0].preset == "tiny" && e[0].overrides.size() == 1 && e[0].line == 3, "entry a");
    CHECK(e[1].name == "b" && e[1].preset == "flock" && e[1].config == "dir/x.toml" && e[1].line == 4, "entry b");
    CHECK(parse_sweep_list("c config=/abs.toml\n", "l", "dir")[0].config == "/abs.toml", "absolute config path");
    const Config c = e[0].build("l.txt");
    CHECK(c.seed == 7 && c.preset_name == "tiny", "built config");
    expect_error([] { parse_sweep_list("# nothing\n", "l.txt", ""); }, "no configs");
    expect_error([] { parse_sweep_list("a/b preset=tiny\n", "l.txt", ""); }, "config name 'a/b'");
    expect_error([] { parse_sweep_list(".x\n", "l.txt", ""); }, "config name");
    expect_error([] { parse_sweep_list("a\na\n", "l.txt", ""); }, "l.txt line 2: config name 'a' also on line 1");
    expect_error([] { parse_sweep_list("a seed\n", "l.txt", ""); }, "'seed' is not KEY=VALUE");
    expect_error([] { parse_sweep_list("a preset=tiny preset=quick\n", "l.txt", ""); }, "preset given twice");
    expect_error([] { parse_sweep_list("a grid.z1.count=0\n", "l.txt", "")[0].build("l.txt"); },
                 "l.txt line 1 (a): grid.z1.count must be >= 1");
    expect_error([] { parse_sweep_list("a preset=nope\n", "l.txt", "")[0].build("l.txt"); }, "unknown preset 'nope'");
}

#if FLOCKGEN_MPI
void test_partition()
{
    // Contiguous, ordered, covering; each part within one slice's weight of the even share.
    const std::vector<double> w = {5, 0, 0, 1, 1, 1, 1, 0, 3, 3, 0, 0, 2, 2, 0, 4};
    double total = 0, biggest = 0;
    for (double x : w) total += x, biggest = std::max(biggest, x);
    for (int parts = 1; parts <= 5; ++parts) {
        const std::vector<uint32_t> cut = MpiStages::partition(w, parts);
        CHECK(cut.size() == static_cast<size_t>(parts) + 1 && cut.front() == 0 && cut.back() == w.size(), "cut ends");
        for (int p = 0; p < parts; ++p) {
            CHECK(cut[p] <= cut[p + 1], "cut not ordered");
            double sum = 0;
            for (uint32_t s = cut[p]; s < cut[p + 1]; ++s) sum += w[s];
            CHECK(std::fabs(sum - total / parts) <= biggest, "%d parts: part %d has %g of %g", parts, p, sum, total);
        }
    }
    // By cost, not by count: one heavy slice in front gets a part of its own.
    const std::vector<uint32_t> cut = MpiStages::partition({9, 1, 1, 1, 1, 1, 1, 1, 1, 1}, 2);
    CHECK(cut[1] == 1, "heavy first slice: cut at %u, expected 1", cut[1]);
    CHECK(MpiStages::partition(std::vector<double>(3, 0.0), 4).back() == 3, "all zero weights");
}
#endif

}  // namespace

int main()
{
    RUN(test_rng);
    RUN(test_kinematics);
    RUN(test_config);
    RUN(test_roll_data);
    RUN(test_samples_mirror);
    RUN(test_samples_drift);
    RUN(test_round_identity);
    RUN(test_solver_determinism_and_fast_path);
    RUN(test_mirror_symmetry);
    RUN(test_mirrored_slot_pair);
    RUN(test_stage_exchange);
    RUN(test_sweep_list);
#if FLOCKGEN_MPI
    RUN(test_partition);
#endif
    return flockgen_test::failures() ? 1 : 0;
}

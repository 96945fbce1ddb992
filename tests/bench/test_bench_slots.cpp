// test_bench_slots.cpp - flock-bench's slots (tools/bench/slots.hpp) and the flock-geometry
// metrics of its analysis: --slots parsing and its refusals (one line each), slots taken from
// the tables and checked against --slots, the time in a follower's own slot and the pairwise
// separation figures, on vectors and on a synthetic log fed to LogAnalyzer event by event.
#include <cmath>
#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
#include <cmocka.h>
}

#include "flock/model.h"
#include "analysis.hpp"
#include "flock/flock_aircraft_state_t.h"
#include "flock/flock_bench_flock_t.h"
#include "flock/flock_bench_info_t.h"
#include "flock/flock_target_state_t.h"
#include "runner.hpp"
#include "slots.hpp"

using namespace flockbench;

namespace {

constexpr double kDeg = FLOCK_PI / 180.0;
constexpr int64_t kT0 = 1600000000000000LL;

/// The one-line message the call throws; "" if it does not throw.
template <class F>
std::string refusal(F&& f)
{
    try {
        f();
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

bool one_line_with(const std::string& msg, const char* what)
{
    return !msg.empty() && msg.find('\n') == std::string::npos && msg.find(what) != std::string::npos;
}

flock_cost_params_t cost(double bearing_deg, double width_deg)
{
    flock_cost_params_t c{};
    c.a_m = 40.0f;
    c.b_m = 65.0f;
    c.beta_per_m = 0.05f;
    c.slot_bearing_rad = static_cast<float>(bearing_deg * kDeg);
    c.slot_width_rad = static_cast<float>(width_deg * kDeg);
    return c;
}

void test_parse_slots(void**)
{
    assert_true(parse_slot_bearings("", 2).empty());
    assert_true((parse_slot_bearings("90,-90", 2) == std::vector<double>{90.0, -90.0}));
    assert_true((parse_slot_bearings("0,120,-120", 3) == std::vector<double>{0.0, 120.0, -120.0}));
    assert_true((parse_slot_bearings("180,-180", 2) == std::vector<double>{180.0, -180.0}));
    // count mismatch, NaN, out of range, not a number, empty item: one line each
    assert_true(one_line_with(refusal([] { parse_slot_bearings("90,-90", 3); }), "2 bearing(s) for 3 follower(s)"));
    assert_true(one_line_with(refusal([] { parse_slot_bearings("0,120,-120", 2); }), "3 bearing(s) for 2"));
    assert_true(one_line_with(refusal([] { parse_slot_bearings("nan,90", 2); }), "'nan' is not a bearing in -180..180"));
    assert_true(one_line_with(refusal([] { parse_slot_bearings("90,inf", 2); }), "'inf' is not a bearing"));
    assert_true(one_line_with(refusal([] { parse_slot_bearings("90,-180.5", 2); }), "'-180.5' is not a bearing"));
    assert_true(one_line_with(refusal([] { parse_slot_bearings("200,0", 2); }), "'200' is not a bearing"));
    assert_true(one_line_with(refusal([] { parse_slot_bearings("90deg,0", 2); }), "'90deg' is not a bearing"));
    assert_true(one_line_with(refusal([] { parse_slot_bearings("90,,0", 3); }), "'' is not a bearing"));
    assert_true(one_line_with(refusal([] { parse_slot_bearings("90,", 2); }), "'' is not a bearing"));
    // check_config refuses a bad --slots before anything is loaded, and a --table count
    RunConfig c;
    c.table_path = "t.flkt";
    c.n_followers = 2;
    c.slots = "90";
    assert_true(one_line_with(refusal([&] { check_config(c); }), "1 bearing(s) for 2 follower(s)"));
    c.slots = "90,-90";
    check_config(c);
    c.follower_tables = {"a.flkt", "b.flkt", "c.flkt"};
    assert_true(one_line_with(refusal([&] { check_config(c); }), "--table given 3 times for 2 follower(s)"));
}

void test_resolve_slots(void**)
{
    const std::vector<flock_cost_params_t> shared{cost(0, 0), cost(0, 0)};
    // no --slots, no slot in the tables: none
    std::vector<Slot> s = resolve_slots({}, -1.0, shared);
    assert_int_equal(s.size(), 2);
    assert_true(s[0].width_rad == 0.0 && s[1].width_rad == 0.0 && !s[0].in_cost);
    // --slots with a shared table: for the analysis only, the default width or the one given
    s = resolve_slots({90.0, -90.0}, -1.0, shared);
    assert_true(std::fabs(s[0].bearing_rad - FLOCK_PI / 2) < 1e-12 && std::fabs(s[1].bearing_rad + FLOCK_PI / 2) < 1e-12);
    assert_true(std::fabs(s[0].width_rad - kDefaultSlotWidthDeg * kDeg) < 1e-12 && !s[0].in_cost && !s[1].in_cost);
    s = resolve_slots({90.0, -90.0}, 90.0, shared);
    assert_true(std::fabs(s[1].width_rad - FLOCK_PI / 2) < 1e-12);
    // slots from the tables: their own floats, in the cost
    const std::vector<flock_cost_params_t> slotted{cost(90, 60), cost(-90, 60)};
    s = resolve_slots({}, -1.0, slotted);
    assert_true(s[0].in_cost && s[1].in_cost);
    assert_true(s[0].bearing_rad == static_cast<double>(slotted[0].slot_bearing_rad));
    assert_true(s[1].width_rad == static_cast<double>(slotted[1].slot_width_rad));
    // --slots that agree (also across +-180: the same bearing), and that disagree: one line
    s = resolve_slots({90.0, -90.0}, 60.0, slotted);
    assert_true(s[0].in_cost && s[0].bearing_rad == static_cast<double>(slotted[0].slot_bearing_rad));
    resolve_slots({180.0}, -1.0, {cost(-180, 60)});
    assert_true(one_line_with(refusal([&] { resolve_slots({-90.0, 90.0}, -1.0, slotted); }),
                              "follower 1's slot (-90 deg, width 60 deg) disagrees with its table's (90 deg, width 60 deg)"));
    assert_true(one_line_with(refusal([&] { resolve_slots({90.0, -90.0}, 45.0, slotted); }), "disagrees with its table's"));
    // a table without a slot next to one with a slot: --slots may name both
    s = resolve_slots({90.0, 0.0}, -1.0, {cost(90, 60), cost(0, 0)});
    assert_true(s[0].in_cost && !s[1].in_cost);
    // widths
    assert_true(one_line_with(refusal([&] { resolve_slots({}, 60.0, shared); }), "--slot-width-deg needs --slots"));
    assert_true(one_line_with(refusal([&] { resolve_slots({90.0, -90.0}, 0.0, shared); }), "must be in (0, 360)"));
    assert_true(one_line_with(refusal([&] { resolve_slots({90.0, -90.0}, 360.0, shared); }), "must be in (0, 360)"));
    assert_true(one_line_with(refusal([&] { resolve_slots({90.0, -90.0}, NAN, shared); }), "must be in (0, 360)"));
    // the cost the analysis measures a follower with
    const flock_cost_params_t fc = follower_cost(40.0, 65.0, 0.05, s[0]);
    assert_true(fc.slot_width_rad == slotted[0].slot_width_rad && fc.a_m == 40.0f);
    const flock_cost_params_t plain = follower_cost(40.0, 65.0, 0.05, Slot{1.0, 1.0, false});
    assert_true(plain.slot_width_rad == 0.0f && plain.slot_bearing_rad == 0.0f);
}

std::vector<int64_t> instants(int n)
{
    std::vector<int64_t> t;
    for (int k = 0; k < n; ++k) t.push_back(kT0 + k * 2000000LL);
    return t;
}

void test_summarize_pair_and_slot(void**)
{
    const std::vector<int64_t> t = instants(10);
    const std::vector<double> sep{100, 50, 35, 25, 15, NAN, 45, 30, 29.9, 60};
    PairMetrics p;
    summarize_pair(sep, t, 10.0, &p);  // from k = 5 on: NaN, 45, 30, 29.9, 60
    assert_true(p.min_m == 15.0);
    assert_true(p.below_20_s == 2.0);          // 15
    assert_true(p.below_40_s == 5.0 * 2.0);    // 35, 25, 15, 30, 29.9
    assert_true(std::fabs(p.share_30_after_recovery - 3.0 / 4.0) < 1e-12);
    PairMetrics never;
    summarize_pair(sep, t, -1.0, &never);
    assert_true(never.share_30_after_recovery < 0.0 && never.min_m == 15.0);
    PairMetrics none;
    summarize_pair(std::vector<double>(10, NAN), t, 0.0, &none);
    assert_true(std::isnan(none.min_m) && none.below_20_s == 0.0 && none.share_30_after_recovery < 0.0);

    const std::vector<double> d{30, 10, 0, 0, 5, 0, NAN, 0, 0, 2};
    FollowerMetrics fm;
    fm.recovery_s = 8.0;  // from k = 4 on: 5, 0, NaN, 0, 0, 2
    summarize_slot(d, t, &fm);
    assert_true(std::fabs(fm.slot_share - 5.0 / 9.0) < 1e-12);
    assert_true(std::fabs(fm.slot_share_after_recovery - 3.0 / 5.0) < 1e-12);
    FollowerMetrics lost;
    summarize_slot(d, t, &lost);  // never recovered
    assert_true(lost.slot_share_after_recovery < 0.0 && std::fabs(lost.slot_share - 5.0 / 9.0) < 1e-12);
}

// ---- a synthetic log: the leader at the origin heading east (+x), two followers ----

template <class M, class Enc, class Size>
void feed(LogAnalyzer& an, const std::string& ch, M& m, Enc enc, Size size)
{
    const int n = size(&m);
    std::vector<uint8_t> b(static_cast<size_t>(n));
    assert_int_equal(enc(b.data(), 0, n, &m), n);
    an.add(ch, b.data(), b.size());
}

void feed_info(LogAnalyzer& an)
{
    int32_t ids[3] = {0, 1, 2};
    float alt[3] = {170.0f, 200.0f, 230.0f};
    int8_t sim[3] = {1, 1, 1};
    flock_bench_info_t m;
    std::memset(&m, 0, sizeof m);
    m.utime = kT0;
    m.seed = 1;
    m.step_s = 2.0f;
    m.duration_s = 18.0f;
    m.lockstep = 1;
    char table[] = "t.flkt", faults[] = "", controller[] = "table", roll[] = "r", plant[] = "kinematic", turb[] = "off";
    m.controller = controller;
    m.roll_data = roll;
    m.table = table;
    m.faults = faults;
    m.a_m = 40.0f;
    m.b_m = 65.0f;
    m.beta_per_m = 0.05f;
    m.recover_g_m = 40.0f;
    m.recover_hold_s = 4.0f;
    m.for_min_rad = static_cast<float>(FLOCK_BENCH_INFO_T_FOR_MIN_DEG * kDeg);
    m.for_max_rad = static_cast<float>(FLOCK_BENCH_INFO_T_FOR_MAX_DEG * kDeg);
    m.sensor_sigma_rad = static_cast<float>(1.9 * kDeg);
    m.leader_id = 0;
    m.n_aircraft = 3;
    m.aircraft_id = ids;
    m.altitude_m = alt;
    m.simulated = sim;
    m.plant = plant;
    m.turbulence = turb;
    feed(an, "FLOCK_BENCH_INFO", m, flock_bench_info_t_encode, flock_bench_info_t_encoded_size);
}

void feed_flock(LogAnalyzer& an, float width_deg)
{
    int32_t ids[2] = {1, 2};
    float bearing[2] = {static_cast<float>(90 * kDeg), static_cast<float>(-90 * kDeg)};
    float width[2] = {static_cast<float>(width_deg * kDeg), static_cast<float>(width_deg * kDeg)};
    int8_t in_cost[2] = {1, 1};
    char tables[] = "a.flkt\nb.flkt";
    flock_bench_flock_t m;
    m.utime = kT0;
    m.tables = tables;
    m.n_followers = 2;
    m.follower_id = ids;
    m.slot_bearing_rad = bearing;
    m.slot_width_rad = width;
    m.slot_in_cost = in_cost;
    feed(an, "FLOCK_BENCH_FLOCK", m, flock_bench_flock_t_encode, flock_bench_flock_t_encoded_size);
}

void feed_state(LogAnalyzer& an, int id, int64_t t, double x, double y, float alt)
{
    flock_aircraft_state_t m;
    std::memset(&m, 0, sizeof m);
    m.utime = t;
    m.aircraft_id = id;
    m.x_m = x;
    m.y_m = y;
    m.altitude_m = alt;
    m.airspeed_mps = 18.0f;
    m.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    feed(an, "FLOCK_TRUTH_" + std::to_string(id), m, flock_aircraft_state_t_encode,
         flock_aircraft_state_t_encoded_size);
}

/// 10 instants: follower 1 50 m on the leader's left (+y, bearing +90 deg) throughout;
/// follower 2 50 m on its right (-90 deg) for k < 6, then 10 m from follower 1 on the left.
LogAnalyzer synthetic_log(bool with_flock)
{
    LogAnalyzer an;
    feed_info(an);
    if (with_flock) feed_flock(an, 60.0f);
    for (int k = 0; k < 10; ++k) {
        const int64_t t = kT0 + k * 2000000LL;
        flock_target_state_t tg;
        std::memset(&tg, 0, sizeof tg);
        tg.utime = t;
        tg.y_m = 200.0;
        feed(an, "FLOCK_TARGET", tg, flock_target_state_t_encode, flock_target_state_t_encoded_size);
        feed_state(an, 0, t, 0.0, 0.0, 170.0f);
        feed_state(an, 1, t, 0.0, 50.0, 200.0f);
        if (k < 6) {
            feed_state(an, 2, t, 0.0, -50.0, 230.0f);
        } else {
            feed_state(an, 2, t, 10.0, 50.0, 230.0f);
        }
    }
    return an;
}

void test_synthetic_log(void**)
{
    LogAnalyzer an = synthetic_log(true);
    const RunMetrics m = an.finish();
    assert_int_equal(m.instants, 10);
    assert_int_equal(m.followers.size(), 2);
    const FollowerMetrics& f1 = m.followers[0];
    const FollowerMetrics& f2 = m.followers[1];
    assert_true(f1.id == 1 && f2.id == 2);
    assert_true(f1.slot.in_cost && std::fabs(f1.slot.bearing_rad - FLOCK_PI / 2) < 1e-6);
    // both in their own slot from the start, so recovered at 0 s (g = 0 with the slot cost)
    assert_true(f1.recovery_s == 0.0 && f1.final_g == 0.0);
    assert_true(f1.slot_share == 1.0 && f1.slot_share_after_recovery == 1.0);
    // follower 2 leaves its slot for follower 1's at k = 6: in its own 6 of 10 instants, and its
    // g there is the distance to its own slot (not 0, although it is in the annulus)
    assert_true(std::fabs(f2.slot_share - 0.6) < 1e-12);
    assert_true(f2.annulus_share == 1.0 && f2.final_g > 40.0 && f2.recovery_s == 0.0);
    assert_true(std::fabs(f2.slot_share_after_recovery - 0.6) < 1e-12);
    assert_int_equal(m.pairs.size(), 1);
    const PairMetrics& p = m.pairs[0];
    assert_true(p.id_a == 1 && p.id_b == 2);
    assert_true(std::fabs(p.min_m - 10.0) < 1e-9);
    assert_true(p.below_20_s == 8.0 && p.below_40_s == 8.0);  // k = 6..9
    assert_true(std::fabs(p.share_30_after_recovery - 0.6) < 1e-12);
    const std::string text = format_metrics(m);
    assert_true(text.find("separation 1-2: min 10.0 m, below 20 m 8 s, below 40 m 8 s, >= 30 m 60.0%") !=
                std::string::npos);
    assert_true(text.find("follower 2 slot: -90 deg, width 60 deg; in it 60% of the time, 60.0% after recovery") !=
                std::string::npos);

    // Without FLOCK_BENCH_FLOCK (a shared table, or an older log): no slots, the annulus cost,
    // the same separation.
    LogAnalyzer plain = synthetic_log(false);
    const RunMetrics q = plain.finish();
    assert_true(q.followers[0].slot.width_rad == 0.0 && q.followers[1].final_g == 0.0);
    assert_true(q.pairs.size() == 1 && std::fabs(q.pairs[0].min_m - 10.0) < 1e-9);
    assert_true(format_metrics(q).find(" slot: ") == std::string::npos);

    // A damaged flock message (a width beyond 2 pi) is not taken: no slots.
    LogAnalyzer bad;
    feed_info(bad);
    feed_flock(bad, 400.0f);
    for (int k = 0; k < 3; ++k) {
        const int64_t t = kT0 + k * 2000000LL;
        flock_target_state_t tg;
        std::memset(&tg, 0, sizeof tg);
        tg.utime = t;
        feed(bad, "FLOCK_TARGET", tg, flock_target_state_t_encode, flock_target_state_t_encoded_size);
        feed_state(bad, 0, t, 0.0, 0.0, 170.0f);
        feed_state(bad, 1, t, 0.0, 50.0, 200.0f);
        feed_state(bad, 2, t, 0.0, -50.0, 230.0f);
    }
    const RunMetrics r = bad.finish();
    assert_true(r.followers[0].slot.width_rad == 0.0 && r.followers[1].slot.width_rad == 0.0);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_slots),
        cmocka_unit_test(test_resolve_slots),
        cmocka_unit_test(test_summarize_pair_and_slot),
        cmocka_unit_test(test_synthetic_log),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}

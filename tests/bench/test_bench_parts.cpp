// test_bench_parts.cpp - the parts of flock-bench on their own, without processes or
// sockets: the fault schedule (leader message fates, kills and restarts, injections, the
// attacks on signed state, and that every implausible message is one the follower rejects),
// the followers' command line, the scenario set-up, and the analysis parts (sensing, fused
// covariance, recovery, command and event counters).
#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
#include <cmocka.h>
}

#include "flock/model.h"
#include "analysis.hpp"
#include "faults.hpp"
#include "fleet.hpp"
#include "runner.hpp"
#include "flock/flock_bench_event_t.h"
#include "flock/flock_bench_info_t.h"
#include "flock/flock_roll_command_t.h"
#include "follower_core.h"
#include "scenario.hpp"

using namespace flockbench;

namespace {

constexpr double kDeg = FLOCK_PI / 180.0;
constexpr int64_t kT0 = 1600000000000000LL;

std::vector<Fault> faults_of(const std::vector<std::string>& specs)
{
    std::vector<Fault> f;
    for (const auto& s : specs) f.push_back(parse_fault(s));
    return f;
}

flock_aircraft_state_t leader_msg(int64_t utime, double x)
{
    flock_aircraft_state_t m;
    std::memset(&m, 0, sizeof m);
    m.utime = utime;
    m.aircraft_id = 0;
    m.seq = 7;
    m.x_m = x;
    m.altitude_m = 170.0f;
    m.airspeed_mps = 18.0f;
    m.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    return m;
}

void test_parse_fault(void**)
{
    const Fault f = parse_fault("loss:0.3@10-40");
    assert_true(f.kind == Fault::Kind::loss);
    assert_true(f.value == 0.3 && f.t0_s == 10.0 && f.t1_s == 40.0);
    assert_true(f.active(10.0) && f.active(39.9) && !f.active(40.0) && !f.active(9.9));
    for (const char* bad : {"loss@1-2", "loss:2@1-2", "silent:1@1-2", "kill:1.5@1-2", "garbage:0@1-2", "delay:4@5-5",
                            "nothing@1-2", "loss:0.1", "loss:0.1@a-2"}) {
        bool threw = false;
        try {
            parse_fault(bad);
        } catch (const std::invalid_argument&) {
            threw = true;
        }
        assert_true(threw);
    }
    assert_string_equal(describe_faults(faults_of({"silent@1-2", "kill:1@3-4"})).c_str(), "silent@1-2;kill:1@3-4");
}

/// The attacks on signed state (faults.hpp): parsed without values, one injection per step
/// and fault in order, numbered, the tamper fault's byte drawn; the forged state is plausible
/// on its own and further off each step.
void test_attacks(void**)
{
    for (const char* bad : {"spoof:1@1-2", "replay:3@1-2", "tamper:x@1-2", "unsigned:1@1-2"}) {
        bool threw = false;
        try {
            parse_fault(bad);
        } catch (const std::invalid_argument&) {
            threw = true;
        }
        assert_true(threw);
    }
    FaultSchedule s(faults_of({"spoof@10-14", "tamper@10-12", "replay@12-14", "unsigned@20-22"}), 3, 2.0);
    const flock_aircraft_state_t m = leader_msg(kT0, 100.0);
    std::vector<std::string> kinds;
    std::vector<int64_t> numbers;
    for (double t = 0.0; t < 30.0; t += 2.0) {
        for (const Injection& inj : s.injections(t, m, {})) {
            assert_true(inj.kind == Injection::Kind::attack);
            kinds.push_back(attack_name(inj.attack));
            numbers.push_back(inj.n);
        }
    }
    const std::vector<std::string> want{"spoof", "tamper", "spoof", "replay", "unsigned"};
    assert_true(kinds == want);
    assert_true((numbers == std::vector<int64_t>{0, 0, 1, 0, 0}));
    follower_config_t cfg;
    follower_config_default(&cfg);
    double prev = 0.0;
    for (int n = 0; n < 3; ++n) {
        const flock_aircraft_state_t f = forged_message(m, n);
        assert_int_equal(follower_check_state(&cfg, &f, 0, kT0), FOLLOWER_ACCEPTED);
        const double off = std::hypot(f.x_m - m.x_m, f.y_m - m.y_m);
        assert_true(std::fabs(off - 20.0 * (n + 1)) < 1e-6 && off > prev);
        assert_true(f.utime == m.utime + 1 && f.seq == -1);
        prev = off;
    }
    assert_true(is_attack(Fault::Kind::replay) && !is_attack(Fault::Kind::implausible));
    // spoof, replay and tamper need --sign; unsigned does not (it is the control)
    RunConfig c;
    c.table_path = "t.flkt";
    for (const char* spec : {"spoof@1-2", "replay@1-2", "tamper@1-2"}) {
        c.sign = false;
        c.faults = faults_of({spec});
        bool threw = false;
        try {
            check_config(c);
        } catch (const std::runtime_error&) {
            threw = true;
        }
        assert_true(threw);
        c.sign = true;
        check_config(c);
    }
    c.sign = false;
    c.faults = faults_of({"unsigned@1-2"});
    check_config(c);
}

void test_leader_fate(void**)
{
    FaultSchedule s(faults_of({"silent@10-20", "loss:1@30-40", "delay:4@50-60"}), 3, 2.0);
    for (int k = 0; k <= 40; ++k) {
        const double t = 2.0 * k;
        const LeaderFate f = s.leader_fate(t);
        assert_int_equal(f.silent, t >= 10 && t < 20);
        assert_int_equal(f.silent_changed, t == 10 || t == 20);
        assert_int_equal(f.dropped, t >= 30 && t < 40);
        assert_int_equal(f.delayed, t >= 50 && t < 60);
        assert_int_equal(f.delay_steps, (t >= 50 && t < 60) ? 2 : 0);
    }
    // Overlapping delays: the longest; a delay under half a step is zero steps, still "delayed".
    FaultSchedule d(faults_of({"delay:2@0-10", "delay:6@4-10", "delay:0.5@20-30"}), 3, 2.0);
    assert_int_equal(d.leader_fate(0.0).delay_steps, 1);
    assert_int_equal(d.leader_fate(4.0).delay_steps, 3);
    const LeaderFate small = d.leader_fate(20.0);
    assert_true(small.delayed);
    assert_int_equal(small.delay_steps, 0);
}

void test_loss_is_seeded(void**)
{
    const auto spec = faults_of({"loss:0.5@0-2000"});
    FaultSchedule a(spec, 11, 2.0), b(spec, 11, 2.0), c(spec, 12, 2.0);
    int dropped = 0, same_ab = 0, same_ac = 0;
    const int n = 1000;
    for (int k = 0; k < n; ++k) {
        const bool da = a.leader_fate(2.0 * k).dropped;
        const bool db = b.leader_fate(2.0 * k).dropped;
        const bool dc = c.leader_fate(2.0 * k).dropped;
        dropped += da;
        same_ab += da == db;
        same_ac += da == dc;
    }
    assert_int_equal(same_ab, n);  // the same seed: the same messages lost
    assert_true(same_ac < n);      // another seed: others
    assert_true(dropped > 420 && dropped < 580);
}

void test_kills_and_restarts(void**)
{
    FaultSchedule s(faults_of({"loss:0.1@0-5", "kill:1@10-20", "kill:2@10-14"}), 1, 2.0);
    assert_true(s.kills_due(8.0).empty());
    auto due = s.kills_due(10.0);
    assert_int_equal(due.size(), 2);
    assert_int_equal(due[0].first, 1);
    assert_int_equal(due[0].second, 1);
    assert_int_equal(due[1].first, 2);
    assert_int_equal(due[1].second, 2);
    // Not carried out (the follower was not running): still due at the next step.
    assert_int_equal(s.kills_due(12.0).size(), 2);
    s.killed(2);
    due = s.kills_due(12.0);
    assert_int_equal(due.size(), 1);
    assert_int_equal(due[0].second, 1);
    s.killed(1);
    assert_true(s.kills_due(14.0).empty());
    assert_true(s.restarts_due(12.0).empty());
    auto r = s.restarts_due(14.0);
    assert_int_equal(r.size(), 1);
    assert_int_equal(r[0], 2);
    assert_true(s.restarts_due(16.0).empty());
    r = s.restarts_due(30.0);
    assert_int_equal(r.size(), 1);
    assert_int_equal(r[0], 1);
    assert_true(s.restarts_due(32.0).empty());
}

void test_injections(void**)
{
    FaultSchedule s(faults_of({"implausible@0-100", "garbage:3@0-4"}), 5, 2.0);
    const std::vector<std::string> chans{"FLOCK_TICK", "FLOCK_STATE_0", "FLOCK_STATE_1", "FLOCK_CMD_1"};
    const flock_aircraft_state_t lm = leader_msg(kT0, 100.0);
    std::vector<Injection> inj = s.injections(0.0, lm, chans);
    assert_int_equal(inj.size(), 2);
    // In the order given: the implausible message, then the garbage burst.
    assert_true(inj[0].kind == Injection::Kind::implausible);
    assert_true(inj[1].kind == Injection::Kind::garbage);
    assert_int_equal(inj[1].junk.size(), 3 * chans.size());
    for (size_t i = 0; i < inj[1].junk.size(); ++i) {
        assert_string_equal(inj[1].junk[i].first.c_str(), chans[i % chans.size()].c_str());
        assert_true(!inj[1].junk[i].second.empty() && inj[1].junk[i].second.size() <= 200);
    }
    assert_int_equal(s.injections(4.0, lm, chans).size(), 1);  // the garbage window is over
    assert_true(s.injections(100.0, lm, chans).empty());

    // The implausible messages cycle through every kind, one per step; a follower that has
    // the plausible message rejects each, each for its own reason.
    const int expect[kImplausibleKinds] = {
        FLOCK_ROLL_COMMAND_T_REJECT_NONFINITE, FLOCK_ROLL_COMMAND_T_REJECT_JUMP, FLOCK_ROLL_COMMAND_T_REJECT_TIME,
        FLOCK_ROLL_COMMAND_T_REJECT_TIME,      FLOCK_ROLL_COMMAND_T_REJECT_ID,   FLOCK_ROLL_COMMAND_T_REJECT_RANGE};
    FaultSchedule imp(faults_of({"implausible@0-100"}), 5, 2.0);
    std::set<std::string> whats;
    for (int k = 0; k < 2 * kImplausibleKinds; ++k) {
        const flock_aircraft_state_t m = leader_msg(kT0 + k * 2000000LL, 36.0 * k);
        inj = imp.injections(2.0 * k, m, chans);
        assert_int_equal(inj.size(), 1);
        const flock_aircraft_state_t& bad = inj[0].message;
        assert_int_equal(bad.seq, -1);
        whats.insert(inj[0].what);
        follower_t f;
        follower_config_t cfg;
        follower_config_default(&cfg);
        cfg.controller = FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT;
        assert_int_equal(follower_init(&f, &cfg, nullptr), FLOCK_OK);
        uint8_t buf[256];
        int n = flock_aircraft_state_t_encode(buf, 0, sizeof buf, &m);
        assert_int_equal(follower_on_state(&f, FOLLOWER_SRC_LEADER, buf, static_cast<size_t>(n), m.utime),
                         FOLLOWER_ACCEPTED);
        n = flock_aircraft_state_t_encode(buf, 0, sizeof buf, &bad);
        const int rc = follower_on_state(&f, FOLLOWER_SRC_LEADER, buf, static_cast<size_t>(n), m.utime);
        assert_int_equal(rc, FOLLOWER_REJECTED(expect[k % kImplausibleKinds]));
    }
    assert_int_equal(whats.size(), kImplausibleKinds);
}

void test_follower_argv(void**)
{
    RunConfig cfg;
    cfg.table_path = "t.flkt";
    cfg.controller = "pursuit";
    cfg.duration_s = 100.0;
    cfg.follower_args = {"--pursuit-gain=1"};
    std::vector<std::string> a = follower_argv(cfg, "/x/flock-follower", 2, 0);
    const std::vector<std::string> want{"/x/flock-follower", "--id", "2", "--leader", "0", "--table", "t.flkt",
                                        "--controller", "pursuit", "--lcm-url", cfg.lcm_url, "--max-runtime-s",
                                        "1000", "--lockstep", "--allow-unsigned", "--pursuit-gain=1"};
    assert_true(a == want);
    cfg.lockstep = false;
    a = follower_argv(cfg, "/x/flock-follower", 2, 0);
    for (const auto& s : a) assert_true(s != "--lockstep");
    // --sign: the leader's key on the leader's channel, its own on its own, a replay state
    cfg.sign = true;
    cfg.log_path = "/r/run.lcmlog";
    a = follower_argv(cfg, "/x/flock-follower", 2, 0);
    const std::vector<std::string> keys{"--trust", "/r/run.lcmlog.keys/aircraft0.pub", "--own-trust",
                                        "/r/run.lcmlog.keys/aircraft2.pub", "--replay-state",
                                        "/r/run.lcmlog.keys/follower2.replay"};
    assert_true(std::search(a.begin(), a.end(), keys.begin(), keys.end()) != a.end());
    assert_true(std::find(a.begin(), a.end(), "--allow-unsigned") == a.end());
}

void test_scenario(void**)
{
    RunConfig cfg;
    cfg.seed = 9;
    cfg.n_followers = 3;
    const Scenario a(cfg, 18.0), b(cfg, 18.0);
    cfg.seed = 10;
    const Scenario c(cfg, 18.0);
    assert_int_equal(a.ids.size(), 4);
    assert_int_equal(a.ids[0], a.leader_id);
    bool differs = false;
    for (size_t i = 0; i < a.ids.size(); ++i) {
        assert_true(a.aircraft[i].x_m == b.aircraft[i].x_m && a.aircraft[i].heading_rad == b.aircraft[i].heading_rad);
        differs = differs || a.aircraft[i].x_m != c.aircraft[i].x_m;
    }
    assert_true(differs);
    // The leader on its standoff circle, flying the counter-clockwise tangent.
    const AircraftState& l = a.aircraft[0];
    const double bearing = std::atan2(l.y_m - a.target.y_m(), l.x_m - a.target.x_m());
    assert_true(std::fabs(std::hypot(l.x_m - a.target.x_m(), l.y_m - a.target.y_m()) - cfg.standoff_m) < 1e-6);
    assert_true(std::fabs(flock_wrap_angle_d(l.heading_rad - bearing - FLOCK_PI / 2)) < 1e-9);
    assert_true(l.altitude_m == cfg.leader_altitude_m && l.airspeed_mps == 18.0);
    for (size_t i = 1; i < a.ids.size(); ++i) {
        const AircraftState& f = a.aircraft[i];
        const double r = std::hypot(f.x_m - l.x_m, f.y_m - l.y_m);
        assert_true(r >= cfg.start_min_range_m - 1e-9 && r <= cfg.start_max_range_m + 1e-9);
        const double off = std::fabs(flock_wrap_angle_d(f.heading_rad - l.heading_rad)) / kDeg;
        assert_true(off >= cfg.start_min_heading_deg - 1e-6 && off <= 180.0 + 1e-6);
        assert_true(f.altitude_m == cfg.follower_altitude_m + cfg.follower_altitude_step_m * (i - 1));
    }
    assert_false(a.is_external(1));
}

// The paper's field of regard (bench_info_t.lcm), 2 deg angular error.
const SensorModel kSensor{FLOCK_BENCH_INFO_T_FOR_MIN_DEG * kDeg, FLOCK_BENCH_INFO_T_FOR_MAX_DEG * kDeg, 2.0 * kDeg};

void test_sight(void**)
{
    // Heading north, the target 100 m to the west: on the left, az = -90 deg, seen.
    Sighting s = sight(kSensor, 0.0, 0.0, 100.0, FLOCK_PI / 2, -100.0, 0.0);
    assert_true(std::fabs(s.azimuth_rad + FLOCK_PI / 2) < 1e-12);
    assert_true(std::fabs(s.range_m - 100.0) < 1e-12);
    assert_true(s.sees);
    const double L = std::sqrt(2.0) * 100.0, sc = L * kSensor.sigma_rad, sa = sc * L / 100.0;
    assert_true(std::fabs(s.trace_m2 - (sa * sa + sc * sc)) < 1e-9 * s.trace_m2);
    // On the right (az = +90 deg): outside the field of regard.
    s = sight(kSensor, 0.0, 0.0, 100.0, FLOCK_PI / 2, 100.0, 0.0);
    assert_false(s.sees);
    assert_true(std::isinf(s.trace_m2));
    // On the ground: blind.
    assert_false(sight(kSensor, 0.0, 0.0, 0.5, FLOCK_PI / 2, -100.0, 0.0).sees);
    // No state: nothing.
    const Sighting none;
    assert_false(none.sees);
    assert_true(std::isnan(none.azimuth_rad) && std::isinf(none.trace_m2));
}

void test_fused_information(void**)
{
    FusedInformation none;
    assert_false(none.any());
    assert_true(std::isinf(none.trace()));
    const Sighting a = sight(kSensor, 0.0, 0.0, 150.0, FLOCK_PI / 2, -120.0, 0.0);   // looks east-west
    const Sighting b = sight(kSensor, 0.0, -120.0, 200.0, 0.0, 0.0, 0.0);      // looks south-north
    const Sighting blind = sight(kSensor, 0.0, 0.0, 100.0, FLOCK_PI / 2, 100.0, 0.0);
    assert_true(a.sees && b.sees && !blind.sees);
    FusedInformation one;
    one.add(kSensor, a);
    one.add(kSensor, blind);  // adds nothing
    assert_true(one.any());
    assert_true(std::fabs(one.trace() - a.trace_m2) < 1e-9 * a.trace_m2);
    FusedInformation two = one;
    two.add(kSensor, b);
    assert_true(two.trace() < std::min(a.trace_m2, b.trace_m2));
    FusedInformation twice = one;
    twice.add(kSensor, a);  // the same view twice: half the covariance
    assert_true(std::fabs(twice.trace() - 0.5 * a.trace_m2) < 1e-9 * a.trace_m2);
}

void test_summarize_flocking(void**)
{
    std::vector<int64_t> t;
    for (int k = 0; k < 10; ++k) t.push_back(kT0 + k * 2000000LL);
    const std::vector<double> g{100, 50, 30, 20, 45, 30, 20, 10, 30, 35};
    const std::vector<double> rho{10, 20, 40, 50, 65, 66, NAN, 50, 50, 50};
    FollowerMetrics fm;
    // Recovered: g < 40 for 4 s (instants k .. k + 2), first from k = 5 (10 s).
    summarize_flocking(g, rho, t, FlockingThresholds{40.0, 65.0, 40.0, 4.0}, &fm);
    assert_true(std::fabs(fm.recovery_s - 10.0) < 1e-12);
    assert_true(std::fabs(fm.mean_g_after_recovery - (30 + 20 + 10 + 30 + 35) / 5.0) < 1e-12);
    assert_true(std::fabs(fm.mean_g - 370.0 / 10.0) < 1e-12);
    assert_true(fm.final_g == 35.0);
    assert_true(std::fabs(fm.annulus_share - 6.0 / 10.0) < 1e-12);  // 40, 50, 65, 50, 50, 50
    // A run shorter than the hold: recovered if g stays below to the end.
    FollowerMetrics late;
    summarize_flocking(g, rho, t, FlockingThresholds{40.0, 65.0, 40.0, 100.0}, &late);
    assert_true(std::fabs(late.recovery_s - 10.0) < 1e-12);
    FollowerMetrics never;
    summarize_flocking(g, rho, t, FlockingThresholds{40.0, 65.0, 5.0, 4.0}, &never);
    assert_true(never.recovery_s < 0.0 && never.mean_g_after_recovery < 0.0);
}

LogAnalyzer::Cmd cmd(int mode, double roll_deg, std::vector<int64_t> by_reason)
{
    int64_t total = 0;
    for (int64_t v : by_reason) total += v;
    return LogAnalyzer::Cmd{0, mode, roll_deg * kDeg, 0.0, total, by_reason, 0, 0};
}

void test_count_commands(void**)
{
    const std::vector<int64_t> zero(FOLLOWER_N_REJECT, 0);
    std::vector<int64_t> r1 = zero, r2 = zero, r3 = zero;
    r1[FLOCK_ROLL_COMMAND_T_REJECT_TIME] = 2;
    r2[FLOCK_ROLL_COMMAND_T_REJECT_TIME] = 3;
    r2[FLOCK_ROLL_COMMAND_T_REJECT_ID] = 1;
    r3[FLOCK_ROLL_COMMAND_T_REJECT_DECODE] = 4;
    const std::vector<LogAnalyzer::Cmd> cs{
        cmd(FLOCK_ROLL_COMMAND_T_MODE_STARTING, 0, zero),
        cmd(FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 0, zero),
        cmd(FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 10, r1),
        cmd(FLOCK_ROLL_COMMAND_T_MODE_LEADER_STALE, 20, r2),
        // killed and restarted: its counters begin again
        cmd(FLOCK_ROLL_COMMAND_T_MODE_STARTING, 20, zero),
        cmd(FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE, -30, zero),  // not an instruction: no step
        cmd(FLOCK_ROLL_COMMAND_T_MODE_FLOCK, 10, r3),
    };
    FollowerMetrics fm;
    count_commands(cs, &fm);
    assert_int_equal(fm.decisions, 5);
    assert_int_equal(fm.modes[FLOCK_ROLL_COMMAND_T_MODE_FLOCK], 3);
    assert_int_equal(fm.stale_decisions, 1);
    assert_true(std::fabs(fm.max_cmd_step_deg - 10.0) < 1e-9);
    assert_int_equal(fm.rejected_by_reason.size(), FOLLOWER_N_REJECT);
    assert_int_equal(fm.rejected_by_reason[FLOCK_ROLL_COMMAND_T_REJECT_TIME], 3);
    assert_int_equal(fm.rejected_by_reason[FLOCK_ROLL_COMMAND_T_REJECT_ID], 1);
    assert_int_equal(fm.rejected_by_reason[FLOCK_ROLL_COMMAND_T_REJECT_DECODE], 4);
    assert_int_equal(fm.rejected, 8);
}

void test_count_events(void**)
{
    std::vector<LogAnalyzer::Event> ev;
    for (int k : {FLOCK_BENCH_EVENT_T_KIND_RUN_START, FLOCK_BENCH_EVENT_T_KIND_COMMAND_MISSED,
                  FLOCK_BENCH_EVENT_T_KIND_COMMAND_MISSED, FLOCK_BENCH_EVENT_T_KIND_LEADER_DROPPED,
                  FLOCK_BENCH_EVENT_T_KIND_LEADER_DELAYED, FLOCK_BENCH_EVENT_T_KIND_SILENT_START,
                  FLOCK_BENCH_EVENT_T_KIND_SILENT_END, FLOCK_BENCH_EVENT_T_KIND_PROCESS_KILLED,
                  FLOCK_BENCH_EVENT_T_KIND_PROCESS_STARTED, FLOCK_BENCH_EVENT_T_KIND_GARBAGE_SENT,
                  FLOCK_BENCH_EVENT_T_KIND_RUN_END}) {
        ev.push_back(LogAnalyzer::Event{0, k, -1, ""});
    }
    RunMetrics m;
    count_events(ev, &m);
    assert_int_equal(m.events_missed, 2);
    assert_int_equal(m.events_dropped, 1);
    assert_int_equal(m.events_delayed, 1);
    assert_int_equal(m.silent_intervals, 1);
    assert_int_equal(m.events_restarts, 1);
    assert_int_equal(m.events_garbage, 1);
    // attack messages, by the fault name that starts their text
    ev.clear();
    for (const char* t : {"spoof: a", "replay: b", "spoof: c", "tamper: d"}) {
        ev.push_back(LogAnalyzer::Event{0, FLOCK_BENCH_EVENT_T_KIND_ATTACK_SENT, 0, t});
    }
    count_events(ev, &m);
    assert_true((m.attacks == std::map<std::string, int64_t>{{"replay", 1}, {"spoof", 2}, {"tamper", 1}}));
}

void test_count_auth(void**)
{
    // two processes: counters 0, 3, 5 (refused 1, 2), then a restart: 1, 4 (refused 3)
    using A = LogAnalyzer::Auth;
    const std::vector<A> st{A{1, 0, 0, 0, {0, 0, 0, 0, 0, 0}}, A{1, 3, 0, 1, {0, 1, 0, 0, 0, 0}},
                            A{1, 5, 0, 2, {0, 1, 0, 1, 0, 0}}, A{1, 1, 0, 0, {0, 0, 0, 0, 0, 0}},
                            A{1, 4, 0, 3, {0, 0, 3, 0, 0, 0}}};
    FollowerMetrics fm;
    count_auth(st, &fm);
    assert_true(fm.have_auth && fm.signing == 1);
    assert_int_equal(fm.signed_ok, 9);
    assert_true((fm.auth_rejected == std::vector<int64_t>{0, 1, 3, 1, 0, 0}));
    FollowerMetrics none;
    count_auth({}, &none);
    assert_false(none.have_auth);
}

}  // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_fault),      cmocka_unit_test(test_leader_fate),
        cmocka_unit_test(test_attacks),          cmocka_unit_test(test_count_auth),
        cmocka_unit_test(test_loss_is_seeded),   cmocka_unit_test(test_kills_and_restarts),
        cmocka_unit_test(test_injections),       cmocka_unit_test(test_follower_argv),
        cmocka_unit_test(test_scenario),         cmocka_unit_test(test_sight),
        cmocka_unit_test(test_fused_information), cmocka_unit_test(test_summarize_flocking),
        cmocka_unit_test(test_count_commands),   cmocka_unit_test(test_count_events),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}

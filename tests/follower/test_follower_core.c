/*
 * test_follower_core.c - the follower's decision logic, black-box through
 * follower_core.h: plausibility checks, staleness fallback and return,
 * dead reckoning, the rate limit, restarts, out-of-grid fallback, the return
 * codes (bad arguments apart from every reject reason), the stateless
 * plausibility check the bench shares, and where the model parameters come from.
 * Optional argument: a policy table (.flkt) for the table-controller cases.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "follower_core.h"

#define DEG FLOCK_DEG_TO_RAD_F
#define T0 1600000000000000LL
#define SEC 1000000LL

static const char *g_table_path = NULL;

static flock_aircraft_state_t state(int32_t id, int64_t utime, double x, double y, float psi)
{
    flock_aircraft_state_t s;
    memset(&s, 0, sizeof s);
    s.utime = utime;
    s.aircraft_id = id;
    s.x_m = x;
    s.y_m = y;
    s.altitude_m = 200.0f;
    s.heading_rad = psi;
    s.airspeed_mps = 18.0f;
    s.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    return s;
}

static int offer(follower_t *f, int src, const flock_aircraft_state_t *s, int64_t now)
{
    uint8_t buf[256];
    const int n = flock_aircraft_state_t_encode(buf, 0, (int)sizeof buf, s);
    assert_true(n > 0);
    return follower_on_state(f, src, buf, (size_t)n, now);
}

static void make_lead(follower_t *f, int controller, const flock_table_t *table, float drift_lead_s)
{
    follower_config_t cfg;
    follower_config_default(&cfg);
    cfg.self_id = 1;
    cfg.leader_id = 0;
    cfg.controller = controller;
    cfg.drift_lead_s = drift_lead_s;
    assert_int_equal(follower_init(f, &cfg, table), FLOCK_OK);
}

static void make(follower_t *f, int controller, const flock_table_t *table)
{
    make_lead(f, controller, table, 0.0f);
}

/* The reason of a rejection; a rejection is always > 0 (FLOCK_EINVAL < 0, accepted 0). */
static int reason(int rc)
{
    assert_true(rc > 0);
    return FOLLOWER_REJECT_REASON(rc);
}

static void test_accepts_plausible_and_counts_nothing(void **st)
{
    follower_t f;
    flock_aircraft_state_t l = state(0, T0, 0, 0, 0);
    (void)st;
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0), FOLLOWER_ACCEPTED);
    l.utime += 2 * SEC;
    l.x_m += 36.0;
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0 + 2 * SEC), FOLLOWER_ACCEPTED);
    assert_int_equal(f.n_rejected, 0);
}

static void test_rejects_each_reason_and_counts(void **st)
{
    follower_t f;
    flock_aircraft_state_t l = state(0, T0, 0, 0, 0), b;
    uint8_t junk[40];
    uint8_t buf[256];
    int n;
    size_t i;
    (void)st;
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0), FOLLOWER_ACCEPTED);

    for (i = 0; i < sizeof junk; ++i) junk[i] = (uint8_t)(i * 37u + 11u);
    assert_int_equal(reason(follower_on_state(&f, FOLLOWER_SRC_LEADER, junk, sizeof junk, T0)),
                     FLOCK_ROLL_COMMAND_T_REJECT_DECODE);
    /* A valid message cut short does not decode either. */
    b = l;
    b.utime += SEC;
    n = flock_aircraft_state_t_encode(buf, 0, (int)sizeof buf, &b);
    assert_int_equal(reason(follower_on_state(&f, FOLLOWER_SRC_LEADER, buf, (size_t)n - 3, T0)),
                     FLOCK_ROLL_COMMAND_T_REJECT_DECODE);
    assert_int_equal(reason(follower_on_state(&f, FOLLOWER_SRC_LEADER, NULL, 0, T0)),
                     FLOCK_ROLL_COMMAND_T_REJECT_DECODE);

    b = l; b.utime += SEC; b.aircraft_id = 7;
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC)), FLOCK_ROLL_COMMAND_T_REJECT_ID);
    b = l; b.utime += SEC; b.x_m = NAN;
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC)), FLOCK_ROLL_COMMAND_T_REJECT_NONFINITE);
    b = l; b.utime += SEC; b.heading_rad = INFINITY;
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC)), FLOCK_ROLL_COMMAND_T_REJECT_NONFINITE);
    b = l; b.utime += SEC; b.valid = FLOCK_AIRCRAFT_STATE_T_VALID_POSITION; /* heading etc. not valid */
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC)), FLOCK_ROLL_COMMAND_T_REJECT_NONFINITE);
    b = l; b.utime += SEC; b.airspeed_mps = 400.0f;
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC)), FLOCK_ROLL_COMMAND_T_REJECT_RANGE);
    b = l; b.utime += SEC; b.roll_rad = 85.0f * DEG;
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC)), FLOCK_ROLL_COMMAND_T_REJECT_RANGE);
    b = l; b.utime = T0 + 3600 * SEC;
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC)), FLOCK_ROLL_COMMAND_T_REJECT_TIME);
    b = l; b.utime = T0 - 3600 * SEC;
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, -1)), FLOCK_ROLL_COMMAND_T_REJECT_TIME);
    b = l; /* same timestamp again: not newer */
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC)), FLOCK_ROLL_COMMAND_T_REJECT_TIME);
    b = l; b.utime += 2 * SEC; b.x_m += 200.0; /* 100 m/s */
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + 2 * SEC)), FLOCK_ROLL_COMMAND_T_REJECT_JUMP);

    assert_int_equal(f.rejected[FLOCK_ROLL_COMMAND_T_REJECT_DECODE], 3);
    assert_int_equal(f.rejected[FLOCK_ROLL_COMMAND_T_REJECT_ID], 1);
    assert_int_equal(f.rejected[FLOCK_ROLL_COMMAND_T_REJECT_NONFINITE], 3);
    assert_int_equal(f.rejected[FLOCK_ROLL_COMMAND_T_REJECT_RANGE], 2);
    assert_int_equal(f.rejected[FLOCK_ROLL_COMMAND_T_REJECT_TIME], 3);
    assert_int_equal(f.rejected[FLOCK_ROLL_COMMAND_T_REJECT_JUMP], 1);
    assert_int_equal(f.n_rejected, 13);
    /* None of them was used. */
    assert_int_equal(f.leader.last.utime, T0);
    assert_true(f.leader.last.x_m == 0.0);
    /* The own channel wants the own id. */
    b = state(0, T0, 0, 0, 0);
    assert_int_equal(reason(offer(&f, FOLLOWER_SRC_OWN, &b, T0)), FLOCK_ROLL_COMMAND_T_REJECT_ID);
}

static void test_jump_reference_expires(void **st)
{
    follower_t f;
    flock_aircraft_state_t l = state(0, T0, 0, 0, 0);
    (void)st;
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0), FOLLOWER_ACCEPTED);
    /* 20 s later, 2 km away: the old fix is older than the leader timeout, so it no longer vetoes. */
    l.utime += 20 * SEC;
    l.x_m += 2000.0;
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0 + 20 * SEC), FOLLOWER_ACCEPTED);
}

static void test_no_own_state_holds(void **st)
{
    follower_t f;
    flock_roll_command_t c;
    (void)st;
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    assert_int_equal(follower_decide(&f, T0, 0, &c), FLOCK_OK);
    assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE);
    assert_true(fabsf(c.roll_cmd_rad) < 1e-6f);
    assert_int_equal(c.leader_age_us, -1);
    /* That was no instruction: once the own state shows the autopilot at +30 deg, the first
     * command is one step from +30, not from the 0 said before. */
    {
        flock_aircraft_state_t own = state(1, T0 + 2 * SEC, 0.0, 0.0, 0.0f);
        own.roll_cmd_rad = 30.0f * DEG;
        own.roll_rad = 30.0f * DEG;
        assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &own, own.utime), FOLLOWER_ACCEPTED);
        assert_int_equal(follower_decide(&f, own.utime, 1, &c), FLOCK_OK);
        assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_LEADER_STALE);
        assert_float_equal(c.roll_cmd_rad, 20.0f * DEG, 1e-5);
        /* Own state lost again: keep the setpoint, repeating the last instruction (20). */
        assert_int_equal(follower_decide(&f, own.utime + 5 * SEC, 2, &c), FLOCK_OK);
        assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE);
        assert_float_equal(c.roll_cmd_rad, 20.0f * DEG, 1e-5);
    }
}

static void test_stale_fallback_steps_and_recovers(void **st)
{
    follower_t f;
    flock_roll_command_t c;
    flock_aircraft_state_t own = state(1, T0, -52.0, 0.0, 0.0f);
    flock_aircraft_state_t l = state(0, T0, 0.0, 0.0, 0.0f);
    const float expect_deg[] = {20, 10, 0, -10, -10};
    int k;
    (void)st;
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    own.roll_cmd_rad = 30.0f * DEG; /* autopilot flies +30 deg when the node starts */
    own.roll_rad = 30.0f * DEG;
    for (k = 0; k < 5; ++k) {
        own.utime = T0 + k * 2 * SEC;
        own.x_m = -52.0 + 36.0 * k;
        assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &own, own.utime), FOLLOWER_ACCEPTED);
        assert_int_equal(follower_decide(&f, own.utime, k, &c), FLOCK_OK);
        assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_LEADER_STALE);
        assert_float_equal(c.roll_cmd_rad, expect_deg[k] * DEG, 1e-4);
        assert_int_equal(c.step, k);
    }
    assert_int_equal(c.n_stale, 5);
    /* The leader comes back: flocking resumes at the next decision. */
    l.utime = T0 + 10 * SEC;
    l.x_m = 36.0 * 5;
    own.utime = T0 + 10 * SEC;
    own.x_m = 36.0 * 5 - 52.0;
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &own, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(follower_decide(&f, own.utime, 5, &c), FLOCK_OK);
    assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_FLOCK);
    assert_int_equal(c.leader_age_us, 0);
    assert_float_equal(c.z[0], -52.0f, 1e-3);
    assert_float_equal(c.z[1], 0.0f, 1e-3);
    /* Inside the annulus and aligned: cost 0. */
    assert_float_equal(c.cost_g, 0.0f, 1e-4);
    /* Never more than one step from the previous command (-10 deg). */
    assert_true(fabsf(c.roll_cmd_rad - (-10.0f * DEG)) <= 10.0f * DEG + 1e-5f);
    /* Leader silent again for longer than the timeout: stale. */
    own.utime = T0 + 17 * SEC;
    own.x_m += 7 * 18.0;
    assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &own, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(follower_decide(&f, own.utime, 6, &c), FLOCK_OK);
    assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_LEADER_STALE);
    assert_int_equal(c.leader_age_us, 7 * SEC);
}

/* The node's clock stepped back (GPS time arriving): the last states are then "from the
 * future"; by their age alone they would look fresh until the clock caught up with them. */
static void test_clock_stepped_back_is_stale(void **st)
{
    follower_t f;
    flock_roll_command_t c;
    flock_aircraft_state_t own = state(1, T0, -52.0, 0.0, 0.0f);
    flock_aircraft_state_t l = state(0, T0, 0.0, 0.0, 0.0f);
    (void)st;
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0), FOLLOWER_ACCEPTED);
    assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &own, T0), FOLLOWER_ACCEPTED);
    assert_int_equal(follower_decide(&f, T0 + SEC, 0, &c), FLOCK_OK);
    assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_FLOCK);
    /* up to max_future_us (2.5 s) behind: still usable, as a timestamp that far ahead is */
    assert_int_equal(follower_decide(&f, T0 - 2 * SEC, 1, &c), FLOCK_OK);
    assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_FLOCK);
    /* 30 s back: the own state counts as missing, as if 30 s old */
    assert_int_equal(follower_decide(&f, T0 - 30 * SEC, 2, &c), FLOCK_OK);
    assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE);
}

static void test_dead_reckoning(void **st)
{
    flock_aircraft_state_t s = state(0, T0, 100.0, 50.0, 0.5f * FLOCK_PI_F), o;
    const double g = 9.81;
    double period;
    (void)st;
    /* Straight north at 18 m/s for 4 s: 72 m north. */
    follower_dead_reckon(&s, T0 + 4 * SEC, g, &o);
    assert_float_equal(o.x_m, 100.0, 1e-3);
    assert_float_equal(o.y_m, 50.0 + 72.0, 1e-3);
    assert_int_equal(o.utime, T0 + 4 * SEC);
    /* Banked 30 deg right: a full turn (20 s) brings it back where it started. */
    s.roll_rad = 30.0f * DEG;
    period = 2.0 * FLOCK_PI * 18.0 / (9.81 * tan(30.0 * FLOCK_PI / 180.0));
    follower_dead_reckon(&s, T0 + (int64_t)(period * 1e6), g, &o);
    assert_float_equal(o.x_m, 100.0, 0.05);
    assert_float_equal(o.y_m, 50.0, 0.05);
    /* Half a turn: right turn from heading north ends 2R to the east, heading south. */
    follower_dead_reckon(&s, T0 + (int64_t)(period * 0.5e6), g, &o);
    assert_float_equal(o.x_m, 100.0 + 2.0 * 18.0 * 18.0 / (9.81 * tan(30.0 * FLOCK_PI / 180.0)), 0.05);
    assert_float_equal(fabsf(o.heading_rad), 0.5f * FLOCK_PI_F, 1e-4);
    assert_true(o.heading_rad < 0.0f);
    /* The turn rate is g / s tan(phi): with twice the gravity, half the period closes the circle
     * and the half turn there ends half as far east. */
    follower_dead_reckon(&s, T0 + (int64_t)(period * 0.5e6), 2.0 * g, &o);
    assert_float_equal(o.x_m, 100.0, 0.05);
    assert_float_equal(o.y_m, 50.0, 0.05);
    follower_dead_reckon(&s, T0 + (int64_t)(period * 0.25e6), 2.0 * g, &o);
    assert_float_equal(o.x_m, 100.0 + 18.0 * 18.0 / (9.81 * tan(30.0 * FLOCK_PI / 180.0)), 0.05);
}

static void test_limit(void **st)
{
    flock_grid_t g;
    (void)st;
    flock_grid_init_paper(&g);
    assert_float_equal(follower_limit(&g, 0.0f, 30.0f * DEG), 10.0f * DEG, 1e-5);
    assert_float_equal(follower_limit(&g, 0.0f, -30.0f * DEG), -10.0f * DEG, 1e-5);
    assert_float_equal(follower_limit(&g, 20.0f * DEG, 14.0f * DEG), 10.0f * DEG, 1e-5);
    assert_float_equal(follower_limit(&g, 30.0f * DEG, 90.0f * DEG), 30.0f * DEG, 1e-5);
    assert_float_equal(follower_limit(&g, 10.0f * DEG, NAN), 10.0f * DEG, 1e-5);
    /* An off-grid previous value is first put on the grid. */
    assert_float_equal(follower_limit(&g, 13.0f * DEG, -30.0f * DEG), 0.0f, 1e-5);
}

static void test_pursuit_turns_towards_slot(void **st)
{
    flock_aircraft_t l = {0.0f, 0.0f, 0.5f * FLOCK_PI_F, 0.0f, 18.0f, 0.0f};
    flock_aircraft_t me = {0.0f, -52.5f, 0.5f * FLOCK_PI_F, 0.0f, 18.0f, 0.0f};
    float r;
    (void)st;
    /* In the slot, aligned: no roll. */
    r = follower_pursuit_roll(&l, &me, -52.5f, 0.0f, 1.0f, 4.0f, 60.0f);
    assert_float_equal(r, 0.0f, 1e-4);
    /* 150 m east of the leader, both heading north: turn left (negative roll), towards it. */
    me.x_m = 150.0f;
    r = follower_pursuit_roll(&l, &me, -52.5f, 0.0f, 1.0f, 4.0f, 60.0f);
    assert_true(r < -5.0f * DEG);
    /* West of it: turn right. */
    me.x_m = -150.0f;
    r = follower_pursuit_roll(&l, &me, -52.5f, 0.0f, 1.0f, 4.0f, 60.0f);
    assert_true(r > 5.0f * DEG);
    assert_true(r <= 30.0f * DEG + 1e-6f);
}

/* Leader flying east at 18 m/s through still air, the follower 60 m south of it, heading east,
 * carried north by drift_n m/s more than its airspeed explains: steps of 2 s. */
static void fly_drift(follower_t *f, int steps, double drift_n, flock_roll_command_t *out)
{
    int k;
    for (k = 0; k < steps; ++k) {
        const int64_t t = T0 + (int64_t)k * 2 * SEC;
        const flock_aircraft_state_t l = state(0, t, 36.0 * k, 0.0, 0.0f);
        const flock_aircraft_state_t me = state(1, t, 36.0 * k, -60.0 + drift_n * 2.0 * k, 0.0f);
        assert_int_equal(offer(f, FOLLOWER_SRC_LEADER, &l, t), FOLLOWER_ACCEPTED);
        assert_int_equal(offer(f, FOLLOWER_SRC_OWN, &me, t), FOLLOWER_ACCEPTED);
        assert_int_equal(follower_decide(f, t, k, out), FLOCK_OK);
    }
}

static void test_drift_feedback(void **st)
{
    follower_t f, off;
    follower_config_t cfg;
    flock_roll_command_t a, b;
    flock_aircraft_state_t l = state(0, T0, 0.0, 0.0, 0.0f), l2;
    (void)st;
    /* Without feedback (the default) no estimate is made. */
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    fly_drift(&f, 3, 3.0, &a);
    assert_false(f.drift.have_estimate);
    /* Still air: the chord along the heading (straight and on a turn) explains all motion. */
    make_lead(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL, 10.0f);
    fly_drift(&f, 3, 0.0, &a);
    assert_true(f.drift.have_estimate);
    assert_float_equal(f.drift.x_mps, 0.0, 1e-6);
    assert_float_equal(f.drift.y_mps, 0.0, 1e-6);
    /* A relative drift of 3 m/s north: measured at once, then smoothed (it stays 3). */
    make_lead(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL, 10.0f);
    fly_drift(&f, 5, 3.0, &a);
    assert_float_equal(f.drift.x_mps, 0.0, 1e-6);
    assert_float_equal(f.drift.y_mps, 3.0, 1e-6);
    /* Off by default: the same flight decides the same with and without the estimate... */
    follower_config_default(&cfg);
    cfg.controller = FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT;
    assert_int_equal(follower_init(&off, &cfg, NULL), FLOCK_OK);
    fly_drift(&off, 5, 0.0, &b);
    /* ...and with drift_lead_s the follower decides from 3 m/s x 10 s further north: it is
     * then north of where the slot wants it relative to the heading, so it turns less left
     * or right than without (the decision differs). */
    cfg.drift_lead_s = 10.0f;
    assert_int_equal(follower_init(&off, &cfg, NULL), FLOCK_OK);
    fly_drift(&off, 5, 3.0, &b);
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    fly_drift(&f, 5, 3.0, &a);
    assert_true(b.roll_cmd_rad != a.roll_cmd_rad);
    /* The 60 m south follower wants to turn left (north) without feedback; the drift already
     * carries it north, so with feedback it turns right of that. */
    assert_true(b.roll_cmd_rad > a.roll_cmd_rad);
    /* A turn: a 90 deg arc of radius 36 / (pi / 4) m in 2 s has its chord along 45 deg. */
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    {
        const double r = 36.0 / (0.5 * acos(-1.0));
        const int64_t t1 = T0 + 2 * SEC;
        flock_aircraft_state_t me = state(1, T0, 0.0, -60.0, 0.0f), me2;
        l2 = l;
        l2.utime = t1;
        l2.x_m = 36.0;
        me2 = me;
        me2.utime = t1;
        me2.x_m = r;
        me2.y_m = -60.0 + r;
        me2.heading_rad = 0.5f * FLOCK_PI_F;
        assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0), FOLLOWER_ACCEPTED);
        assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &me, T0), FOLLOWER_ACCEPTED);
        follower_drift_update(&f);
        assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l2, t1), FOLLOWER_ACCEPTED);
        assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &me2, t1), FOLLOWER_ACCEPTED);
        follower_drift_update(&f);
        assert_true(f.drift.have_estimate);
        assert_float_equal(f.drift.x_mps, 0.0, 1e-3);
        assert_float_equal(f.drift.y_mps, 0.0, 1e-3);
        /* a gap of 20 s between states is no measurement: the estimate restarts */
        l2.utime += 20 * SEC;
        me2.utime += 20 * SEC;
        me2.x_m += 10.0;
        l2.x_m += 10.0;
        assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l2, l2.utime), FOLLOWER_ACCEPTED);
        assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &me2, me2.utime), FOLLOWER_ACCEPTED);
        follower_drift_update(&f);
        assert_false(f.drift.have_estimate);
    }
}

/* The AR(1) drift estimate: its forecast over the lead, its filter and the same decision as the
 * smoothed estimate led by that forecast when the drift is steady. */
static void test_drift_ar1(void **st)
{
    follower_t f, g;
    follower_config_t cfg;
    flock_roll_command_t a, b;
    (void)st;
    follower_config_default(&cfg);
    cfg.controller = FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT;
    cfg.drift_rho = 0.8f;
    cfg.drift_lead_s = 4.0f; /* two steps: rho + rho^2 of a step's drift */
    assert_int_equal(follower_init(&f, &cfg, NULL), FLOCK_OK);
    assert_float_equal(f.drift_forecast_s, 2.0 * (0.8 + 0.64), 1e-6);
    cfg.drift_lead_s = 3.0f; /* a step and a half: the second counts half */
    assert_int_equal(follower_init(&f, &cfg, NULL), FLOCK_OK);
    assert_float_equal(f.drift_forecast_s, 2.0 * (0.8 + 0.5 * 0.64), 1e-6);
    /* Without measurement noise the estimate is the last measurement: a steady 3 m/s. */
    cfg.drift_lead_s = 4.0f;
    cfg.drift_noise_m = 0.0f;
    assert_int_equal(follower_init(&f, &cfg, NULL), FLOCK_OK);
    fly_drift(&f, 5, 3.0, &a);
    assert_float_equal(f.drift.y_mps, 3.0, 1e-9);
    assert_float_equal(f.drift.x_mps, 0.0, 1e-9);
    /* ...so it decides as the smoothed estimate led by the same forecast does. */
    cfg.drift_rho = 0.0f;
    cfg.drift_lead_s = (float)(2.0 * (0.8 + 0.64));
    assert_int_equal(follower_init(&g, &cfg, NULL), FLOCK_OK);
    fly_drift(&g, 5, 3.0, &b);
    assert_float_equal(a.roll_cmd_rad, b.roll_cmd_rad, 0.0);
    /* With noise as large as the drift's spread the filter trusts its forecast (rho x) too: the
     * estimate of a steady drift stays between 0 and the drift, and its variance below the
     * measurement's. */
    cfg.drift_rho = 0.8f;
    cfg.drift_lead_s = 4.0f;
    cfg.drift_sigma_m = 3.0f;
    cfg.drift_noise_m = 3.0f;
    assert_int_equal(follower_init(&f, &cfg, NULL), FLOCK_OK);
    fly_drift(&f, 8, 3.0, &a);
    assert_true(f.drift.y_mps > 1.0 && f.drift.y_mps < 3.0);
    assert_true(f.drift.var_mps2 < 9.0 / 4.0);
    /* Out of range: refused. */
    cfg.drift_rho = 1.0f;
    assert_int_equal(follower_init(&f, &cfg, NULL), FLOCK_EINVAL);
    cfg.drift_rho = 0.5f;
    cfg.drift_noise_m = -1.0f;
    assert_int_equal(follower_init(&f, &cfg, NULL), FLOCK_EINVAL);
}

/* Advances one aircraft by a 2 s step of a constant-rate turn through the air (chord along the
 * mean heading, in double) plus drift (m/s). */
static void turn_step(double *x, double *y, double *psi, double turn, const double drift[2])
{
    const double chord = 36.0 * (fabs(turn) > 0.0 ? sin(0.5 * turn) / (0.5 * turn) : 1.0);
    *x += chord * cos(*psi + 0.5 * turn) + 2.0 * drift[0];
    *y += chord * sin(*psi + 0.5 * turn) + 2.0 * drift[1];
    *psi = atan2(sin(*psi + turn), cos(*psi + turn));
}

/* The estimate is made in single precision (but the positions' difference): on turns, kilometres
 * from the origin, it gives the true relative drift to 1e-4 m/s (0.2 mm a step). */
static void test_drift_single_precision(void **st)
{
    follower_t f;
    follower_config_t cfg;
    double xl = 5.0e4, yl = -3.0e4, hl = 0.3, xo = 5.0e4 - 50.0, yo = -3.0e4 - 20.0, ho = 0.2;
    int k;
    (void)st;
    follower_config_default(&cfg);
    cfg.controller = FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT;
    cfg.drift_lead_s = 2.0f;
    cfg.drift_rho = 0.5f;
    cfg.drift_noise_m = 0.0f; /* the estimate is the last measurement */
    assert_int_equal(follower_init(&f, &cfg, NULL), FLOCK_OK);
    for (k = 0; k < 40; ++k) {
        const int64_t t = T0 + (int64_t)k * 2 * SEC;
        const double dl[2] = {1.5 * sin(0.3 * k), -0.8}, dof[2] = {-1.0, 2.0 * cos(0.2 * k)};
        const flock_aircraft_state_t l = state(0, t, xl, yl, (float)hl), me = state(1, t, xo, yo, (float)ho);
        assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, t), FOLLOWER_ACCEPTED);
        assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &me, t), FOLLOWER_ACCEPTED);
        follower_drift_update(&f);
        if (k > 0) {
            const double pl[2] = {1.5 * sin(0.3 * (k - 1)), -0.8}, po[2] = {-1.0, 2.0 * cos(0.2 * (k - 1))};
            assert_true(f.drift.have_estimate);
            assert_float_equal(f.drift.x_mps, po[0] - pl[0], 1e-4);
            assert_float_equal(f.drift.y_mps, po[1] - pl[1], 1e-4);
        }
        /* the headings as the states carry them (float), then a turn of up to 0.4 rad a step */
        hl = (double)(float)hl;
        ho = (double)(float)ho;
        turn_step(&xl, &yl, &hl, 0.4 * sin(0.5 * k), dl);
        turn_step(&xo, &yo, &ho, -0.3 * cos(0.4 * k), dof);
    }
}

static void test_null_apart_from_every_reason(void **st)
{
    follower_t f;
    flock_aircraft_state_t l = state(0, T0, 0, 0, 0), b;
    uint8_t junk[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    int rc[FOLLOWER_N_REJECT];
    int i, j;
    (void)st;
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    /* Bad arguments: FLOCK_EINVAL, nothing counted. */
    assert_int_equal(follower_on_state(NULL, FOLLOWER_SRC_LEADER, junk, sizeof junk, T0), FLOCK_EINVAL);
    assert_int_equal(follower_on_state(&f, FOLLOWER_SRC_LEADER, NULL, 5, T0), FLOCK_EINVAL);
    assert_int_equal(f.n_rejected, 0);
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0), FOLLOWER_ACCEPTED);
    /* One real rejection per reason. */
    rc[FLOCK_ROLL_COMMAND_T_REJECT_DECODE] = follower_on_state(&f, FOLLOWER_SRC_LEADER, junk, sizeof junk, T0);
    b = l; b.utime += SEC; b.aircraft_id = 3;
    rc[FLOCK_ROLL_COMMAND_T_REJECT_ID] = offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC);
    b = l; b.utime += SEC; b.y_m = NAN;
    rc[FLOCK_ROLL_COMMAND_T_REJECT_NONFINITE] = offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC);
    b = l; b.utime += SEC; b.airspeed_mps = 1.0f;
    rc[FLOCK_ROLL_COMMAND_T_REJECT_RANGE] = offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC);
    b = l; b.utime = 0;
    rc[FLOCK_ROLL_COMMAND_T_REJECT_TIME] = offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC);
    b = l; b.utime += SEC; b.y_m = 500.0;
    rc[FLOCK_ROLL_COMMAND_T_REJECT_JUMP] = offer(&f, FOLLOWER_SRC_LEADER, &b, T0 + SEC);
    for (i = 0; i < FOLLOWER_N_REJECT; ++i) {
        assert_int_equal(rc[i], FOLLOWER_REJECTED(i));
        assert_int_equal(FOLLOWER_REJECT_REASON(rc[i]), i);
        assert_true(rc[i] != FLOCK_EINVAL);
        assert_true(rc[i] != FOLLOWER_ACCEPTED);
        for (j = 0; j < i; ++j) {
            assert_true(rc[i] != rc[j]);
        }
        assert_int_equal(f.rejected[i], 1);
    }
    assert_int_equal(f.n_rejected, FOLLOWER_N_REJECT);
    /* The counters are the message's: one per reason, the reasons of roll_command_t. */
    assert_int_equal(FOLLOWER_N_REJECT, (int)(sizeof f.rejected / sizeof f.rejected[0]));
    assert_int_equal(FOLLOWER_N_REJECT, FLOCK_ROLL_COMMAND_T_REJECT_ID + 1);
}

static void test_check_state_alone(void **st)
{
    follower_config_t cfg;
    flock_aircraft_state_t s = state(4, T0, 10.0, 20.0, 1.0f), b;
    (void)st;
    follower_config_default(&cfg);
    assert_int_equal(follower_check_state(NULL, &s, 4, T0), FLOCK_EINVAL);
    assert_int_equal(follower_check_state(&cfg, NULL, 4, T0), FLOCK_EINVAL);
    assert_int_equal(follower_check_state(&cfg, &s, 4, T0), FOLLOWER_ACCEPTED);
    assert_int_equal(follower_check_state(&cfg, &s, 4, -1), FOLLOWER_ACCEPTED);
    /* The same message twice is fine here: monotonicity and jumps need history. */
    assert_int_equal(follower_check_state(&cfg, &s, 4, T0), FOLLOWER_ACCEPTED);
    assert_int_equal(reason(follower_check_state(&cfg, &s, 5, T0)), FLOCK_ROLL_COMMAND_T_REJECT_ID);
    b = s; b.roll_rad = NAN;
    assert_int_equal(reason(follower_check_state(&cfg, &b, 4, T0)), FLOCK_ROLL_COMMAND_T_REJECT_NONFINITE);
    b = s; b.roll_cmd_rad = INFINITY;
    assert_int_equal(reason(follower_check_state(&cfg, &b, 4, T0)), FLOCK_ROLL_COMMAND_T_REJECT_NONFINITE);
    b.valid &= ~FLOCK_AIRCRAFT_STATE_T_VALID_ROLL_CMD; /* not marked valid: not used, not checked */
    assert_int_equal(follower_check_state(&cfg, &b, 4, T0), FOLLOWER_ACCEPTED);
    b = s; b.x_m = 2.0e6;
    assert_int_equal(reason(follower_check_state(&cfg, &b, 4, T0)), FLOCK_ROLL_COMMAND_T_REJECT_RANGE);
    b = s; b.heading_rad = 70.0f;
    assert_int_equal(reason(follower_check_state(&cfg, &b, 4, T0)), FLOCK_ROLL_COMMAND_T_REJECT_RANGE);
    b = s; b.airspeed_mps = 61.0f;
    assert_int_equal(reason(follower_check_state(&cfg, &b, 4, T0)), FLOCK_ROLL_COMMAND_T_REJECT_RANGE);
    cfg.max_airspeed_mps = 70.0f; /* the limits are the config's */
    assert_int_equal(follower_check_state(&cfg, &b, 4, T0), FOLLOWER_ACCEPTED);
    follower_config_default(&cfg);
    b = s; b.utime = -5;
    assert_int_equal(reason(follower_check_state(&cfg, &b, 4, -1)), FLOCK_ROLL_COMMAND_T_REJECT_TIME);
    b = s; b.utime = T0 + 3 * SEC;
    assert_int_equal(reason(follower_check_state(&cfg, &b, 4, T0)), FLOCK_ROLL_COMMAND_T_REJECT_TIME);
    assert_int_equal(follower_check_state(&cfg, &b, 4, -1), FOLLOWER_ACCEPTED); /* clock unknown */
    b = s; b.utime = T0 - 61 * SEC;
    assert_int_equal(reason(follower_check_state(&cfg, &b, 4, T0)), FLOCK_ROLL_COMMAND_T_REJECT_TIME);
}

static void test_model_parameters_without_table(void **st)
{
    follower_t f, g2;
    flock_grid_t paper;
    flock_roll_command_t c1, c2;
    flock_aircraft_state_t l = state(0, T0, 0.0, 0.0, 0.0f), own = state(1, T0 + 4 * SEC, -60.0, 10.0, 0.0f);
    (void)st;
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT, NULL);
    flock_grid_init_paper(&paper);
    assert_memory_equal(&f.grid, &paper, sizeof paper);
    assert_float_equal(f.cost.a_m, FOLLOWER_DEFAULT_COST_A_M, 0.0);
    assert_float_equal(f.cost.b_m, FOLLOWER_DEFAULT_COST_B_M, 0.0);
    assert_float_equal(f.cost.beta_per_m, FOLLOWER_DEFAULT_COST_BETA_PER_M, 0.0);
    assert_true(f.gravity_mps2 == FOLLOWER_DEFAULT_GRAVITY_MPS2);
    /* Dead reckoning in decide() uses the follower's gravity: a banked leader 4 s old. */
    l.roll_rad = 20.0f * DEG;
    g2 = f;
    g2.gravity_mps2 = 2.0 * f.gravity_mps2;
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &own, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(offer(&g2, FOLLOWER_SRC_LEADER, &l, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(offer(&g2, FOLLOWER_SRC_OWN, &own, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(follower_decide(&f, own.utime, 0, &c1), FLOCK_OK);
    assert_int_equal(follower_decide(&g2, own.utime, 0, &c2), FLOCK_OK);
    {
        flock_aircraft_state_t dr;
        flock_aircraft_t la, fa;
        float z[FLOCK_DIMS];
        follower_dead_reckon(&l, own.utime, 2.0 * FOLLOWER_DEFAULT_GRAVITY_MPS2, &dr);
        follower_to_aircraft(&dr, &la);
        follower_to_aircraft(&own, &fa);
        assert_int_equal(flock_relative_state(&la, &fa, z), FLOCK_OK);
        assert_float_equal(c2.z[0], z[0], 1e-3);
        assert_float_equal(c2.z[2], z[2], 1e-5);
    }
    assert_true(fabsf(c1.z[2] - c2.z[2]) > 0.1f); /* the leader turned twice as far */
}


static void *load(const char *path, size_t *n)
{
    FILE *fp = fopen(path, "rb");
    void *b;
    long len;
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    len = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    b = malloc((size_t)len);
    assert_int_equal(fread(b, 1, (size_t)len, fp), (size_t)len);
    fclose(fp);
    *n = (size_t)len;
    return b;
}

static void test_table_controller(void **st)
{
    flock_table_t t;
    follower_t f;
    flock_roll_command_t c;
    flock_decision_t d;
    flock_aircraft_t la, fa;
    size_t n;
    void *bytes;
    float span;
    flock_aircraft_state_t l = state(0, T0, 0.0, 0.0, 0.0f);
    flock_aircraft_state_t own = state(1, T0, -30.0, 40.0, 0.3f);
    (void)st;
    if (g_table_path == NULL) {
        skip();
    }
    bytes = load(g_table_path, &n);
    assert_int_equal(flock_table_open(&t, bytes, n), FLOCK_OK);
    make(&f, FLOCK_ROLL_COMMAND_T_CONTROLLER_TABLE, &t);
    /* With a table, its own model parameters. */
    assert_memory_equal(&f.grid, &t.grid, sizeof t.grid);
    assert_memory_equal(&f.cost, &t.cost, sizeof t.cost);
    assert_true(f.gravity_mps2 == t.gravity_mps2);
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, T0), FOLLOWER_ACCEPTED);
    assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &own, T0), FOLLOWER_ACCEPTED);
    assert_int_equal(follower_decide(&f, T0, 0, &c), FLOCK_OK);
    assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_FLOCK);
    assert_int_equal(c.controller, FLOCK_ROLL_COMMAND_T_CONTROLLER_TABLE);
    assert_true((uint64_t)c.table_config_hash == t.config_hash);
    /* The command is the table's decision for the same states. */
    follower_to_aircraft(&l, &la);
    follower_to_aircraft(&own, &fa);
    assert_true(flock_table_decide(&t, &la, &fa, 0.0f, &d) >= 0);
    assert_float_equal(c.roll_cmd_rad, d.roll_cmd_rad, 1e-6);
    assert_float_equal(c.z[0], d.z[0], 1e-4);
    assert_int_equal(c.clamped_mask, 0);

    /* Far outside the grid (beyond the z1 axis): fallback that steers towards the leader. */
    span = t.grid.axis[0].first + (float)t.grid.axis[0].count * t.grid.axis[0].step;
    own.utime = T0 + 2 * SEC;
    l.utime = T0 + 2 * SEC;
    l.x_m = 36.0;
    own.x_m = 36.0;
    own.y_m = -(double)span - 300.0; /* far to the right (south) of a leader flying east */
    own.heading_rad = 0.0f;
    f.own.have = 0; /* new own fix, no jump test */
    assert_int_equal(offer(&f, FOLLOWER_SRC_LEADER, &l, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(offer(&f, FOLLOWER_SRC_OWN, &own, own.utime), FOLLOWER_ACCEPTED);
    assert_int_equal(follower_decide(&f, own.utime, 1, &c), FLOCK_OK);
    assert_int_equal(c.mode, FLOCK_ROLL_COMMAND_T_MODE_OUT_OF_GRID);
    assert_true((c.clamped_mask & 2) != 0);
    /* The leader is to its left: one step further left than the previous command (or -30). */
    assert_float_equal(c.roll_cmd_rad, fmaxf(d.roll_cmd_rad - 10.0f * DEG, -30.0f * DEG), 1e-5);
    free(bytes);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_accepts_plausible_and_counts_nothing),
        cmocka_unit_test(test_clock_stepped_back_is_stale),
        cmocka_unit_test(test_rejects_each_reason_and_counts),
        cmocka_unit_test(test_jump_reference_expires),
        cmocka_unit_test(test_no_own_state_holds),
        cmocka_unit_test(test_stale_fallback_steps_and_recovers),
        cmocka_unit_test(test_dead_reckoning),
        cmocka_unit_test(test_limit),
        cmocka_unit_test(test_pursuit_turns_towards_slot),
        cmocka_unit_test(test_drift_feedback),
        cmocka_unit_test(test_drift_ar1),
        cmocka_unit_test(test_drift_single_precision),
        cmocka_unit_test(test_null_apart_from_every_reason),
        cmocka_unit_test(test_check_state_alone),
        cmocka_unit_test(test_model_parameters_without_table),
        cmocka_unit_test(test_table_controller),
    };
    if (argc > 1) {
        g_table_path = argv[1];
    }
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* Black-box tests of the model core (flock/model.h): relative state, cost, grid, quantizer, actions. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "flock/model.h"

#define DEG(x) ((float)(x) * FLOCK_DEG_TO_RAD_F)

static flock_grid_t paper_grid(void)
{
    flock_grid_t grid;
    assert_int_equal(flock_grid_init_paper(&grid), FLOCK_OK);
    return grid;
}

static flock_aircraft_t aircraft(float x, float y, float heading, float roll, float cmd)
{
    flock_aircraft_t a;
    a.x_m = x;
    a.y_m = y;
    a.heading_rad = heading;
    a.roll_rad = roll;
    a.airspeed_mps = 18.0f;
    a.roll_cmd_rad = cmd;
    return a;
}

/* Deterministic xorshift generator so the property tests are reproducible. */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static float uniform(float lo, float hi)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return lo + (hi - lo) * (float)((double)(rng_state >> 40) / (double)(1ull << 24));
}

/* ---- relative state ---------------------------------------------------- */

static void test_relative_state_leader_north_follower_east(void **state)
{
    (void)state;
    flock_aircraft_t leader = aircraft(0.0f, 0.0f, DEG(90), DEG(5), DEG(10));
    flock_aircraft_t follower = aircraft(50.0f, 0.0f, 0.0f, DEG(-20), 0.0f);
    float z[FLOCK_DIMS];
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_OK);
    assert_float_equal(z[FLOCK_Z1], 0.0f, 1e-4f);
    assert_float_equal(z[FLOCK_Z2], -50.0f, 1e-4f);
    assert_float_equal(z[FLOCK_Z3], -FLOCK_PI_F / 2.0f, 1e-6f);
    assert_float_equal(z[FLOCK_Z4], DEG(-20), 0.0f);
    assert_float_equal(z[FLOCK_Z5], DEG(5), 0.0f);
    assert_float_equal(z[FLOCK_Z6], DEG(10), 0.0f);
}

static void test_relative_state_ahead_and_left(void **state)
{
    (void)state;
    /* Leader heading east at (100, 100); follower 10 m east and 20 m north = 10 ahead, 20 left. */
    flock_aircraft_t leader = aircraft(100.0f, 100.0f, 0.0f, 0.0f, 0.0f);
    flock_aircraft_t follower = aircraft(110.0f, 120.0f, DEG(90), 0.0f, 0.0f);
    float z[FLOCK_DIMS];
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_OK);
    assert_float_equal(z[FLOCK_Z1], 10.0f, 1e-4f);
    assert_float_equal(z[FLOCK_Z2], 20.0f, 1e-4f);
    assert_float_equal(z[FLOCK_Z3], DEG(90), 1e-6f);
}

static void test_relative_state_heading_wraps(void **state)
{
    (void)state;
    /* Leader at 170 deg, follower at -170 deg: the follower is 20 deg to the left (CCW). */
    flock_aircraft_t leader = aircraft(0.0f, 0.0f, DEG(170), 0.0f, 0.0f);
    flock_aircraft_t follower = aircraft(0.0f, 60.0f, DEG(-170), 0.0f, 0.0f);
    float z[FLOCK_DIMS];
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_OK);
    assert_float_equal(z[FLOCK_Z3], DEG(20), 1e-5f);
    /* Headings given as many turns still give the same z3. */
    leader.heading_rad = DEG(170 + 3 * 360);
    follower.heading_rad = DEG(-170 - 2 * 360);
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_OK);
    assert_float_equal(z[FLOCK_Z3], DEG(20), 1e-4f);
}

static void test_relative_state_rejects_bad_input(void **state)
{
    (void)state;
    const float sentinel = 12345.0f;
    flock_aircraft_t leader = aircraft(0.0f, 0.0f, 0.0f, 0.0f, 0.0f);
    flock_aircraft_t follower = aircraft(10.0f, 0.0f, 0.0f, 0.0f, 0.0f);
    float z[FLOCK_DIMS];
    int i;
    for (i = 0; i < FLOCK_DIMS; ++i) {
        z[i] = sentinel;
    }
    assert_int_equal(flock_relative_state(NULL, &follower, z), FLOCK_EINVAL);
    assert_int_equal(flock_relative_state(&leader, NULL, z), FLOCK_EINVAL);
    assert_int_equal(flock_relative_state(&leader, &follower, NULL), FLOCK_EINVAL);
    follower.x_m = NAN;
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_ENONFINITE);
    follower.x_m = 10.0f;
    leader.heading_rad = INFINITY;
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_ENONFINITE);
    leader.heading_rad = 0.0f;
    follower.y_m = 2.0e6f;
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_ERANGE);
    follower.y_m = 0.0f;
    follower.roll_rad = DEG(95); /* beyond knife edge: not a flying aircraft */
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_ERANGE);
    follower.roll_rad = 0.0f;
    leader.airspeed_mps = -1.0f;
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_ERANGE);
    leader.airspeed_mps = 18.0f;
    leader.heading_rad = 100.0f; /* more than ten turns */
    assert_int_equal(flock_relative_state(&leader, &follower, z), FLOCK_ERANGE);
    for (i = 0; i < FLOCK_DIMS; ++i) {
        assert_true(z[i] == sentinel); /* nothing half-written */
    }
}

static void test_wrap_angle(void **state)
{
    (void)state;
    float w = 0.0f;
    assert_int_equal(flock_wrap_angle(FLOCK_PI_F, &w), FLOCK_OK);
    assert_true(w >= -FLOCK_PI_F && w < FLOCK_PI_F);
    assert_float_equal(w, -FLOCK_PI_F, 1e-6f);
    assert_int_equal(flock_wrap_angle(-FLOCK_PI_F, &w), FLOCK_OK);
    assert_float_equal(w, -FLOCK_PI_F, 1e-6f);
    assert_int_equal(flock_wrap_angle(DEG(350), &w), FLOCK_OK);
    assert_float_equal(w, DEG(-10), 1e-5f);
    assert_int_equal(flock_wrap_angle(NAN, &w), FLOCK_ENONFINITE);
    assert_int_equal(flock_wrap_angle(65.0f, &w), FLOCK_ERANGE);
    assert_int_equal(flock_wrap_angle(0.0f, NULL), FLOCK_EINVAL);
}

/* ---- cost ----------------------------------------------------------- */

static const flock_cost_params_t paper_cost = {40.0f, 65.0f, 0.05f, 0.0f, 0.0f};

static float cost_at(float z1, float z2, float z3, float *d, float *rho)
{
    float z[FLOCK_DIMS] = {0};
    float g = -1.0f;
    z[FLOCK_Z1] = z1;
    z[FLOCK_Z2] = z2;
    z[FLOCK_Z3] = z3;
    assert_int_equal(flock_cost(&paper_cost, z, &g, d, rho), FLOCK_OK);
    return g;
}

static void test_cost_inside_annulus_aligned_is_zero(void **state)
{
    (void)state;
    float d, rho;
    assert_float_equal(cost_at(30.0f, 40.0f, 0.0f, &d, &rho), 0.0f, 0.0f);
    assert_float_equal(d, 0.0f, 0.0f);
    assert_float_equal(rho, 50.0f, 1e-5f);
}

static void test_cost_inside_inner_radius(void **state)
{
    (void)state;
    float d, rho;
    /* rho = 20 < a: d = 20; aligned heading: g = d. */
    assert_float_equal(cost_at(0.0f, 20.0f, 0.0f, &d, &rho), 20.0f, 1e-5f);
    assert_float_equal(d, 20.0f, 1e-5f);
    /* Opposite heading: a*pi/(pi*(1 + 0.05*20)) = 40/2 = 20 = d, still 20. */
    assert_float_equal(cost_at(0.0f, 20.0f, FLOCK_PI_F, NULL, NULL), 20.0f, 1e-4f);
    /* At the leader's position d = a = 40; heading term 40/3 < 40. */
    assert_float_equal(cost_at(0.0f, 0.0f, FLOCK_PI_F, &d, NULL), 40.0f, 1e-5f);
}

static void test_cost_outside_outer_radius(void **state)
{
    (void)state;
    float d;
    /* rho = 100 > b: d = 35. */
    assert_float_equal(cost_at(-60.0f, 80.0f, 0.0f, &d, NULL), 35.0f, 1e-4f);
    assert_float_equal(d, 35.0f, 1e-4f);
    /* rho = 70: d = 5; reversed heading term 40/(1.25) = 32 dominates. */
    assert_float_equal(cost_at(70.0f, 0.0f, -FLOCK_PI_F, &d, NULL), 32.0f, 1e-4f);
    assert_float_equal(d, 5.0f, 1e-4f);
}

static void test_cost_heading_term_in_annulus(void **state)
{
    (void)state;
    /* d = 0: g = a |z3| / pi, e.g. 90 deg off gives 20. */
    assert_float_equal(cost_at(50.0f, 0.0f, DEG(90), NULL, NULL), 20.0f, 1e-4f);
    assert_float_equal(cost_at(50.0f, 0.0f, DEG(-45), NULL, NULL), 10.0f, 1e-4f);
}

static void test_cost_rejects_bad_input(void **state)
{
    (void)state;
    float z[FLOCK_DIMS] = {50.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    float g = 7.0f;
    flock_cost_params_t bad = {70.0f, 65.0f, 0.05f, 0.0f, 0.0f}; /* a > b */
    assert_int_equal(flock_cost(&bad, z, &g, NULL, NULL), FLOCK_EPARAM);
    bad.a_m = 40.0f;
    bad.beta_per_m = -0.1f;
    assert_int_equal(flock_cost(&bad, z, &g, NULL, NULL), FLOCK_EPARAM);
    bad.beta_per_m = NAN;
    assert_int_equal(flock_cost(&bad, z, &g, NULL, NULL), FLOCK_EPARAM);
    assert_int_equal(flock_cost(NULL, z, &g, NULL, NULL), FLOCK_EINVAL);
    assert_int_equal(flock_cost(&paper_cost, NULL, &g, NULL, NULL), FLOCK_EINVAL);
    z[FLOCK_Z2] = NAN;
    assert_int_equal(flock_cost(&paper_cost, z, &g, NULL, NULL), FLOCK_ENONFINITE);
    z[FLOCK_Z2] = 0.0f;
    z[FLOCK_Z3] = 4.0f; /* not wrapped */
    assert_int_equal(flock_cost(&paper_cost, z, &g, NULL, NULL), FLOCK_ERANGE);
    assert_true(g == 7.0f);
}

/* ---- slot (docs/model.md, "The cost") -------------------------------- */

static flock_cost_params_t slot_cost(float bearing_deg, float width_deg)
{
    flock_cost_params_t p = paper_cost;
    p.slot_bearing_rad = DEG(bearing_deg);
    p.slot_width_rad = DEG(width_deg);
    return p;
}

/* Slot distance of the point rho at bearing_deg, in polar form. */
static float slot_d(const flock_cost_params_t *p, double rho, double bearing_deg)
{
    const double t = bearing_deg * FLOCK_PI / 180.0;
    float d = -1.0f;
    assert_int_equal(flock_slot_distance(p, (float)(rho * cos(t)), (float)(rho * sin(t)), &d), FLOCK_OK);
    return d;
}

/* Distance between the points (r1, t1 deg) and (r2, t2 deg), in double. */
static double polar_dist(double r1, double t1_deg, double r2, double t2_deg)
{
    const double dt = (t1_deg - t2_deg) * FLOCK_PI / 180.0;
    return sqrt(r1 * r1 + r2 * r2 - 2.0 * r1 * r2 * cos(dt));
}

static void test_slot_inside_and_on_the_edges(void **state)
{
    /* Slot at 90 deg (the leader's left), 60 deg wide: bearings 60..120, radii 40..65. */
    const flock_cost_params_t p = slot_cost(90.0f, 60.0f);
    (void)state;
    assert_float_equal(slot_d(&p, 50.0, 90.0), 0.0f, 0.0f);
    assert_float_equal(slot_d(&p, 50.0, 70.0), 0.0f, 0.0f);
    assert_float_equal(slot_d(&p, 40.0, 110.0), 0.0f, 1e-4f);
    assert_float_equal(slot_d(&p, 65.0, 65.0), 0.0f, 1e-4f);
    /* on the radial edges, and at their four corners */
    assert_float_equal(slot_d(&p, 50.0, 60.0), 0.0f, 1e-4f);
    assert_float_equal(slot_d(&p, 50.0, 120.0), 0.0f, 1e-4f);
    assert_float_equal(slot_d(&p, 40.0, 60.0), 0.0f, 1e-4f);
    assert_float_equal(slot_d(&p, 65.0, 60.0), 0.0f, 1e-4f);
    assert_float_equal(slot_d(&p, 40.0, 120.0), 0.0f, 1e-4f);
    assert_float_equal(slot_d(&p, 65.0, 120.0), 0.0f, 1e-4f);
    /* inside the bearings, off the radii: the radial distance, as eq. (5) */
    assert_float_equal(slot_d(&p, 10.0, 90.0), 30.0f, 1e-4f);
    assert_float_equal(slot_d(&p, 0.0, 0.0), 40.0f, 1e-4f); /* the leader itself: a away from everything */
    assert_float_equal(slot_d(&p, 100.0, 100.0), 35.0f, 1e-4f);
}

static void test_slot_beyond_each_edge(void **state)
{
    const flock_cost_params_t p = slot_cost(90.0f, 60.0f);
    const double across = 50.0 * sin(10.0 * FLOCK_PI / 180.0); /* 10 deg off an edge at 50 m */
    (void)state;
    /* beyond the edge at 60 deg and the one at 120 deg, within the radii: the distance across the edge */
    assert_float_equal(slot_d(&p, 50.0, 50.0), (float)across, 1e-4f);
    assert_float_equal(slot_d(&p, 50.0, 130.0), (float)across, 1e-4f);
    /* 0.1 deg beyond: about 0.087 m, not 0 */
    assert_float_equal(slot_d(&p, 50.0, 59.9), (float)(50.0 * sin(0.1 * FLOCK_PI / 180.0)), 2e-4f);
    /* near the corners, rho < a and rho > b: the distance to the corner */
    assert_float_equal(slot_d(&p, 30.0, 50.0), (float)polar_dist(30.0, 50.0, 40.0, 60.0), 1e-4f);
    assert_float_equal(slot_d(&p, 30.0, 130.0), (float)polar_dist(30.0, 130.0, 40.0, 120.0), 1e-4f);
    assert_float_equal(slot_d(&p, 80.0, 50.0), (float)polar_dist(80.0, 50.0, 65.0, 60.0), 1e-4f);
    assert_float_equal(slot_d(&p, 80.0, 130.0), (float)polar_dist(80.0, 130.0, 65.0, 120.0), 1e-4f);
    /* straight behind the slot (bearing -90): both edges alike, the nearer corner (40 m at 60 or 120 deg) */
    assert_float_equal(slot_d(&p, 50.0, -90.0), (float)polar_dist(50.0, -90.0, 40.0, 120.0), 1e-4f);
    /* ahead of the leader, in the annulus but not in the slot: no longer 0 */
    assert_true(slot_d(&p, 50.0, 0.0) > 40.0f);
}

static void test_slot_wraps_at_180(void **state)
{
    /* A slot centred on 180 deg (behind the leader), 40 wide: bearings 160..200 = -160. */
    const flock_cost_params_t p = slot_cost(180.0f, 40.0f);
    const flock_cost_params_t q = slot_cost(-180.0f, 40.0f);
    const double across = 50.0 * sin(10.0 * FLOCK_PI / 180.0);
    (void)state;
    assert_float_equal(slot_d(&p, 50.0, 179.0), 0.0f, 0.0f);
    assert_float_equal(slot_d(&p, 50.0, -179.0), 0.0f, 0.0f);
    assert_float_equal(slot_d(&p, 50.0, 180.0), 0.0f, 0.0f);
    assert_float_equal(slot_d(&p, 50.0, 161.0), 0.0f, 0.0f);
    assert_float_equal(slot_d(&p, 50.0, -161.0), 0.0f, 0.0f);
    /* just beyond either edge, the same distance on both sides */
    assert_float_equal(slot_d(&p, 50.0, 150.0), (float)across, 1e-4f);
    assert_float_equal(slot_d(&p, 50.0, -150.0), (float)across, 1e-4f);
    assert_float_equal(slot_d(&p, 30.0, -150.0), (float)polar_dist(30.0, -150.0, 40.0, -160.0), 1e-4f);
    /* -180 is the same slot */
    assert_float_equal(slot_d(&q, 50.0, 150.0), (float)across, 1e-4f);
    assert_float_equal(slot_d(&q, 50.0, -179.0), 0.0f, 0.0f);
    assert_float_equal(slot_d(&q, 50.0, 179.0), 0.0f, 0.0f);
}

/* Reference distance to the sector in double: 0 inside, else the nearest of many boundary points. */
static double sector_reference(double a, double b, double theta, double w, double x, double y)
{
    const double rho = sqrt(x * x + y * y);
    const double off = atan2(sin(atan2(y, x) - theta), cos(atan2(y, x) - theta));
    const int n = 4000;
    double best = 1e300;
    int i;
    if (rho >= a && rho <= b && fabs(off) <= 0.5 * w) {
        return 0.0;
    }
    for (i = 0; i <= n; i++) {
        const double u = (double)i / n;
        const double t = theta - 0.5 * w + u * w;      /* along the arcs */
        const double r = a + u * (b - a);              /* along the radial edges */
        const double e1 = theta - 0.5 * w, e2 = theta + 0.5 * w;
        const double c[4][2] = {{a * cos(t), a * sin(t)}, {b * cos(t), b * sin(t)},
                                {r * cos(e1), r * sin(e1)}, {r * cos(e2), r * sin(e2)}};
        int k;
        for (k = 0; k < 4; k++) {
            const double d = hypot(x - c[k][0], y - c[k][1]);
            best = d < best ? d : best;
        }
    }
    return best;
}

static void test_slot_matches_a_sampled_reference(void **state)
{
    unsigned seed = 12345u;
    int i;
    (void)state;
    for (i = 0; i < 400; i++) {
        flock_cost_params_t p = paper_cost;
        float x, y, d = -1.0f;
        double ref, spacing;
        seed = seed * 1103515245u + 12345u;
        p.slot_bearing_rad = ((float)(seed >> 8) / 16777216.0f * 2.0f - 1.0f) * FLOCK_PI_F;
        seed = seed * 1103515245u + 12345u;
        p.slot_width_rad = (float)(seed >> 8) / 16777216.0f * FLOCK_TWO_PI_F;
        seed = seed * 1103515245u + 12345u;
        x = (float)(seed >> 8) / 16777216.0f * 240.0f - 120.0f;
        seed = seed * 1103515245u + 12345u;
        y = (float)(seed >> 8) / 16777216.0f * 240.0f - 120.0f;
        if (!(p.slot_width_rad > 0.0f)) {
            continue;
        }
        assert_int_equal(flock_slot_distance(&p, x, y, &d), FLOCK_OK);
        ref = sector_reference(p.a_m, p.b_m, p.slot_bearing_rad, p.slot_width_rad, x, y);
        /* the samples lie at most `spacing` apart: the reference is high by less than that */
        spacing = p.b_m * p.slot_width_rad / 4000.0 + (p.b_m - p.a_m) / 4000.0;
        if (!(d <= ref + 1e-3 && d >= ref - spacing - 1e-3)) {
            fail_msg("slot (%g rad, %g rad), point (%g, %g): d = %g, reference %g", (double)p.slot_bearing_rad,
                     (double)p.slot_width_rad, (double)x, (double)y, (double)d, ref);
        }
    }
}

static void test_slot_cost_uses_the_slot_distance(void **state)
{
    const flock_cost_params_t p = slot_cost(-90.0f, 60.0f); /* the leader's right */
    float z[FLOCK_DIMS] = {0};
    float g, d, rho, ds;
    (void)state;
    /* on the left, in the annulus: d = distance to the slot's edge at -60 deg */
    z[FLOCK_Z1] = 0.0f;
    z[FLOCK_Z2] = 50.0f;
    z[FLOCK_Z3] = DEG(90);
    assert_int_equal(flock_cost(&p, z, &g, &d, &rho), FLOCK_OK);
    assert_int_equal(flock_slot_distance(&p, z[FLOCK_Z1], z[FLOCK_Z2], &ds), FLOCK_OK);
    assert_true(d == ds);
    assert_float_equal(d, (float)polar_dist(50.0, 90.0, 40.0, -60.0), 1e-4f);
    assert_float_equal(rho, 50.0f, 1e-5f);
    /* heading term as today, with the slot's d: a |z3| / (pi (1 + beta d)) is below d here */
    assert_true(g == d);
    /* in the slot, heading off by 90 deg: d = 0, g = a / 2 */
    z[FLOCK_Z2] = -50.0f;
    assert_int_equal(flock_cost(&p, z, &g, &d, NULL), FLOCK_OK);
    assert_float_equal(d, 0.0f, 0.0f);
    assert_float_equal(g, 20.0f, 1e-4f);
    /* 10 deg outside the slot, heading off by 180: the heading term, weighted by the slot's d */
    z[FLOCK_Z1] = 50.0f * cosf(DEG(-50));
    z[FLOCK_Z2] = 50.0f * sinf(DEG(-50));
    z[FLOCK_Z3] = -FLOCK_PI_F;
    assert_int_equal(flock_cost(&p, z, &g, &d, NULL), FLOCK_OK);
    assert_float_equal(d, 50.0f * sinf(DEG(10)), 1e-4f);
    assert_float_equal(g, 40.0f / (1.0f + 0.05f * d), 1e-4f);
}

static int same_bits(float x, float y)
{
    return memcmp(&x, &y, sizeof x) == 0;
}

static void test_no_slot_is_the_paper_cost_bit_for_bit(void **state)
{
    /* Width 0 (whatever the bearing) and width 2 pi: eq. (5)-(6) as written in docs/model.md, to the bit. */
    flock_cost_params_t none = paper_cost, full = paper_cost;
    unsigned seed = 99u;
    int i;
    (void)state;
    none.slot_bearing_rad = 1.0f;
    full.slot_width_rad = FLOCK_TWO_PI_F;
    for (i = 0; i < 20000; i++) {
        float z[FLOCK_DIMS] = {0};
        float g0, g1, g2, d0, d1, d2, ds, rho, dref, href, gref;
        seed = seed * 1103515245u + 12345u;
        z[FLOCK_Z1] = (float)(seed >> 8) / 16777216.0f * 600.0f - 300.0f;
        seed = seed * 1103515245u + 12345u;
        z[FLOCK_Z2] = (float)(seed >> 8) / 16777216.0f * 600.0f - 300.0f;
        seed = seed * 1103515245u + 12345u;
        z[FLOCK_Z3] = (float)(seed >> 8) / 16777216.0f * 2.0f * FLOCK_PI_F - FLOCK_PI_F;
        assert_int_equal(flock_cost(&paper_cost, z, &g0, &d0, &rho), FLOCK_OK);
        assert_int_equal(flock_cost(&none, z, &g1, &d1, NULL), FLOCK_OK);
        assert_int_equal(flock_cost(&full, z, &g2, &d2, NULL), FLOCK_OK);
        assert_int_equal(flock_slot_distance(&none, z[FLOCK_Z1], z[FLOCK_Z2], &ds), FLOCK_OK);
        dref = 0.0f;
        if (40.0f - rho > dref) dref = 40.0f - rho;
        if (rho - 65.0f > dref) dref = rho - 65.0f;
        href = 40.0f * fabsf(z[FLOCK_Z3]) / (FLOCK_PI_F * (1.0f + 0.05f * dref));
        gref = dref > href ? dref : href;
        assert_true(same_bits(g0, gref) && same_bits(d0, dref));
        assert_true(same_bits(g1, g0) && same_bits(d1, d0) && same_bits(g2, g0) && same_bits(d2, d0));
        assert_true(same_bits(ds, d0));
    }
}

static void test_mirrored_slots_give_mirrored_costs_exactly(void **state)
{
    /* Slot at theta and at -theta: g(z1, z2, z3) = g(z1, -z2, -z3) to the bit (what the solver's mirror relies on). */
    unsigned seed = 7u;
    int i;
    (void)state;
    for (i = 0; i < 20000; i++) {
        flock_cost_params_t p = paper_cost, m;
        float z[FLOCK_DIMS] = {0}, zm[FLOCK_DIMS] = {0};
        float g, gm, d, dm;
        seed = seed * 1103515245u + 12345u;
        p.slot_bearing_rad = i % 4 == 0 ? DEG(90) : ((float)(seed >> 8) / 16777216.0f * 2.0f - 1.0f) * FLOCK_PI_F;
        seed = seed * 1103515245u + 12345u;
        p.slot_width_rad = i % 4 == 0 ? DEG(60) : (float)(seed >> 8) / 16777216.0f * FLOCK_TWO_PI_F;
        m = p;
        m.slot_bearing_rad = -p.slot_bearing_rad;
        seed = seed * 1103515245u + 12345u;
        z[FLOCK_Z1] = (float)((int)(seed >> 8) % 121 - 60) * 5.0f; /* grid points and points between */
        seed = seed * 1103515245u + 12345u;
        z[FLOCK_Z2] = i % 2 ? (float)((int)(seed >> 8) % 121 - 60) * 5.0f : (float)(seed >> 8) / 16777216.0f * 600.0f - 300.0f;
        seed = seed * 1103515245u + 12345u;
        z[FLOCK_Z3] = (float)((int)(seed >> 8) % 24 - 12) * DEG(15);
        if (i % 8 == 1) {
            z[FLOCK_Z2] = 0.0f; /* on the axis of symmetry */
        }
        zm[FLOCK_Z1] = z[FLOCK_Z1];
        zm[FLOCK_Z2] = -z[FLOCK_Z2];
        zm[FLOCK_Z3] = -z[FLOCK_Z3];
        assert_int_equal(flock_cost(&p, z, &g, &d, NULL), FLOCK_OK);
        assert_int_equal(flock_cost(&m, zm, &gm, &dm, NULL), FLOCK_OK);
        if (!same_bits(g, gm) || !same_bits(d, dm)) {
            fail_msg("slot (%.9g, %.9g) at (%.9g, %.9g): d %.9g vs %.9g", (double)p.slot_bearing_rad,
                     (double)p.slot_width_rad, (double)z[FLOCK_Z1], (double)z[FLOCK_Z2], (double)d, (double)dm);
        }
    }
}

static void test_slot_validation(void **state)
{
    flock_cost_params_t p = paper_cost;
    float z[FLOCK_DIMS] = {50.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    float d = 7.0f, g = 7.0f;
    (void)state;
    p.slot_width_rad = FLOCK_TWO_PI_F; /* the whole annulus: allowed */
    p.slot_bearing_rad = FLOCK_PI_F;
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_OK);
    p.slot_bearing_rad = -FLOCK_PI_F;
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_OK);
    p.slot_width_rad = nextafterf(FLOCK_TWO_PI_F, 10.0f);
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_EPARAM);
    p.slot_width_rad = -0.01f;
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_EPARAM);
    p.slot_width_rad = NAN;
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_EPARAM);
    p.slot_width_rad = INFINITY;
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_EPARAM);
    p.slot_width_rad = 1.0f;
    p.slot_bearing_rad = nextafterf(FLOCK_PI_F, 10.0f);
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_EPARAM);
    p.slot_bearing_rad = -3.5f;
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_EPARAM);
    p.slot_bearing_rad = NAN;
    assert_int_equal(flock_cost_params_validate(&p), FLOCK_EPARAM);
    assert_int_equal(flock_cost(&p, z, &g, NULL, NULL), FLOCK_EPARAM);
    assert_int_equal(flock_slot_distance(&p, 50.0f, 0.0f, &d), FLOCK_EPARAM);
    p.slot_bearing_rad = 0.0f;
    assert_int_equal(flock_slot_distance(NULL, 50.0f, 0.0f, &d), FLOCK_EINVAL);
    assert_int_equal(flock_slot_distance(&p, 50.0f, 0.0f, NULL), FLOCK_EINVAL);
    assert_int_equal(flock_slot_distance(&p, NAN, 0.0f, &d), FLOCK_ENONFINITE);
    assert_int_equal(flock_slot_distance(&p, 0.0f, -INFINITY, &d), FLOCK_ENONFINITE);
    assert_int_equal(flock_slot_distance(&p, 0.0f, 2.0e6f, &d), FLOCK_ERANGE);
    assert_true(d == 7.0f && g == 7.0f);
    assert_int_equal(flock_slot_distance(&p, 50.0f, 0.0f, &d), FLOCK_OK);
    assert_float_equal(d, 0.0f, 0.0f);
}

/* ---- grid ----------------------------------------------------------- */

static void test_paper_grid_size(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    uint32_t n = 0;
    uint32_t zero = 99;
    assert_int_equal(flock_grid_validate(&grid), FLOCK_OK);
    assert_int_equal(flock_grid_size(&grid, &n), FLOCK_OK);
    assert_int_equal(n, 120524712u);
    assert_int_equal(flock_grid_zero_roll_index(&grid, &zero), FLOCK_OK);
    assert_int_equal(zero, 3u);
}

static void test_grid_validate_rejects(void **state)
{
    (void)state;
    const flock_grid_t good = paper_grid();
    flock_grid_t g;
    uint32_t n = 77;

    assert_int_equal(flock_grid_validate(NULL), FLOCK_EINVAL);
    g = good;
    g.axis[FLOCK_Z1].step = 0.0f;
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z2].first = NAN;
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z1].count = 0u;
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z3].count = 23u; /* no longer spans a full turn */
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z3].wraps = 0u; /* heading must wrap */
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z1].wraps = 1u;
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z5].count = 5u; /* roll axes must all be the command set */
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    for (n = FLOCK_Z4; n <= FLOCK_Z6; ++n) {
        g.axis[n].first = DEG(-25); /* values -25, -15, ..., 35: no wings-level command */
    }
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z1].count = 60000u;
    g.axis[FLOCK_Z2].count = 60000u; /* 3.6e9 * 24 * 343 points: too many for uint32 indices */
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    n = 77;
    assert_int_equal(flock_grid_size(&g, &n), FLOCK_EGRID);
    assert_int_equal(n, 77u);
}

/* Each rule documented at flock_grid_validate() and flock_cost_params_validate(), at its edge. */
static void test_validate_documented_rules(void **state)
{
    (void)state;
    const flock_grid_t good = paper_grid();
    flock_grid_t g;
    uint32_t i;
    flock_cost_params_t c;

    g = good;
    g.axis[FLOCK_Z1].first = -1.0e6f; /* |first| <= 1e6 */
    assert_int_equal(flock_grid_validate(&g), FLOCK_OK);
    g.axis[FLOCK_Z1].first = -1.01e6f;
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z2].step = INFINITY;
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z1].count = FLOCK_MAX_AXIS_COUNT; /* 65536 x 121 x 24 x 343 < 2^32 */
    g.axis[FLOCK_Z2].count = 1u;
    assert_int_equal(flock_grid_validate(&g), FLOCK_OK);
    g.axis[FLOCK_Z1].count = FLOCK_MAX_AXIS_COUNT + 1u;
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z1].wraps = 2u; /* wraps is 0 or 1 */
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z3].first = -FLOCK_TWO_PI_F; /* wrapping: |first| <= 2 pi */
    assert_int_equal(flock_grid_validate(&g), FLOCK_OK);
    g.axis[FLOCK_Z3].first = -7.0f;
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z3].step *= 1.00002f; /* span 2 pi to 1e-5 relative */
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z1].count = 11u;
    g.axis[FLOCK_Z2].count = 11u;
    for (i = FLOCK_Z4; i <= FLOCK_Z6; ++i) { /* a wrapping command axis (36 x 10 deg) is refused */
        g.axis[i].first = DEG(-180);
        g.axis[i].step = DEG(10);
        g.axis[i].count = 36u;
        g.axis[i].wraps = 1u;
    }
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    g.axis[FLOCK_Z6].first = DEG(-20); /* axes 4..6 must be identical (-20..40 deg alone is fine) */
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    for (i = FLOCK_Z4; i <= FLOCK_Z6; ++i) { /* zero within 1e-3 of a step of a value: accepted */
        g.axis[i].first = DEG(-30) + 0.0005f * DEG(10);
    }
    assert_int_equal(flock_grid_validate(&g), FLOCK_OK);
    for (i = FLOCK_Z4; i <= FLOCK_Z6; ++i) {
        g.axis[i].first = DEG(-30) + 0.002f * DEG(10);
    }
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);
    g = good;
    for (i = FLOCK_Z4; i <= FLOCK_Z6; ++i) { /* zero one step past the last value: not a value */
        g.axis[i].first = DEG(-70);
    }
    assert_int_equal(flock_grid_validate(&g), FLOCK_EGRID);

    c = paper_cost;
    c.a_m = 0.0f; /* a = 0 and beta = 0 are allowed */
    c.beta_per_m = 0.0f;
    assert_int_equal(flock_cost_params_validate(&c), FLOCK_OK);
    c.a_m = c.b_m; /* a = b too */
    assert_int_equal(flock_cost_params_validate(&c), FLOCK_OK);
    c.a_m = -1.0f;
    assert_int_equal(flock_cost_params_validate(&c), FLOCK_EPARAM);
    c = paper_cost;
    c.b_m = FLOCK_MAX_ABS_POSITION_M;
    assert_int_equal(flock_cost_params_validate(&c), FLOCK_OK);
    c.b_m = 1.01e6f;
    assert_int_equal(flock_cost_params_validate(&c), FLOCK_EPARAM);
    c = paper_cost;
    c.b_m = INFINITY;
    assert_int_equal(flock_cost_params_validate(&c), FLOCK_EPARAM);
    assert_int_equal(flock_cost_params_validate(NULL), FLOCK_EINVAL);
}

static void test_flat_index_round_trip_full_paper_grid(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    uint32_t idx[FLOCK_DIMS];
    uint32_t back[FLOCK_DIMS];
    uint32_t expected = 0;
    uint32_t flat = 0;
    uint32_t mismatches = 0;
    for (idx[5] = 0; idx[5] < 7; ++idx[5])
        for (idx[4] = 0; idx[4] < 7; ++idx[4])
            for (idx[3] = 0; idx[3] < 7; ++idx[3])
                for (idx[2] = 0; idx[2] < 24; ++idx[2])
                    for (idx[1] = 0; idx[1] < 121; ++idx[1])
                        for (idx[0] = 0; idx[0] < 121; ++idx[0]) {
                            if (flock_grid_flat_index(&grid, idx, &flat) != FLOCK_OK || flat != expected ||
                                flock_grid_unflatten(&grid, flat, back) != FLOCK_OK ||
                                memcmp(idx, back, sizeof idx) != 0) {
                                ++mismatches;
                            }
                            ++expected;
                        }
    assert_int_equal(mismatches, 0u);
    assert_int_equal(expected, 120524712u);
    assert_int_equal(flock_grid_unflatten(&grid, expected, back), FLOCK_EINVAL);
    idx[0] = 121;
    assert_int_equal(flock_grid_flat_index(&grid, idx, &flat), FLOCK_EINVAL);
}

static void test_grid_point_values(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    uint32_t idx[FLOCK_DIMS] = {0, 120, 12, 0, 3, 6};
    float z[FLOCK_DIMS];
    assert_int_equal(flock_grid_point(&grid, idx, z), FLOCK_OK);
    assert_float_equal(z[FLOCK_Z1], -300.0f, 0.0f);
    assert_float_equal(z[FLOCK_Z2], 300.0f, 0.0f);
    assert_float_equal(z[FLOCK_Z3], -FLOCK_PI_F, 1e-6f); /* 180 deg is reported as -180 */
    assert_float_equal(z[FLOCK_Z4], DEG(-30), 1e-6f);
    assert_float_equal(z[FLOCK_Z5], 0.0f, 1e-6f);
    assert_float_equal(z[FLOCK_Z6], DEG(30), 1e-6f);
    idx[2] = 23;
    assert_int_equal(flock_grid_point(&grid, idx, z), FLOCK_OK);
    assert_float_equal(z[FLOCK_Z3], DEG(-15), 1e-6f);
}

/* ---- quantizer ------------------------------------------------------ */

static int quantize_axis(const flock_grid_t *grid, int axis, float value, uint32_t *index, uint32_t *mask)
{
    float z[FLOCK_DIMS] = {0};
    uint32_t idx[FLOCK_DIMS];
    int status;
    z[axis] = value;
    status = flock_quantize(grid, z, idx, mask);
    *index = idx[axis];
    return status;
}

static void test_quantize_half_way_rounds_up(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    uint32_t i, mask;
    assert_int_equal(quantize_axis(&grid, FLOCK_Z1, 2.5f, &i, &mask), FLOCK_OK);
    assert_int_equal(i, 61u); /* 5 m */
    assert_int_equal(quantize_axis(&grid, FLOCK_Z1, 2.4999f, &i, &mask), FLOCK_OK);
    assert_int_equal(i, 60u); /* 0 m */
    assert_int_equal(quantize_axis(&grid, FLOCK_Z1, -2.5f, &i, &mask), FLOCK_OK);
    assert_int_equal(i, 60u); /* -2.5 is half-way between -5 and 0: up to 0 */
    assert_int_equal(quantize_axis(&grid, FLOCK_Z2, -2.5001f, &i, &mask), FLOCK_OK);
    assert_int_equal(i, 59u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z2, 297.5f, &i, &mask), FLOCK_OK);
    assert_int_equal(i, 120u);
    assert_int_equal(mask, 0u);
    /* Roll: 5 deg is (to float precision) half-way between 0 and 10. */
    assert_int_equal(quantize_axis(&grid, FLOCK_Z4, DEG(4.99), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 3u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z4, DEG(5.01), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 4u);
}

static void test_quantize_heading_wraps(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    uint32_t i, mask;
    /* +-180 deg both give index 12 (180 deg); float pi is a hair above pi. */
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, FLOCK_PI_F, &i, &mask), FLOCK_OK);
    assert_int_equal(i, 12u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, -FLOCK_PI_F, &i, &mask), FLOCK_OK);
    assert_int_equal(i, 12u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, DEG(-90), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 18u); /* 270 deg */
    /* 352.5 deg is half-way between 345 and 360 = 0. */
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, DEG(352.4), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 23u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, DEG(352.6), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 0u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, DEG(-7.4), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 0u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, DEG(-7.6), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 23u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, DEG(7.5 + 360 * 5), &i, &mask), FLOCK_OK);
    assert_true(i == 0u || i == 1u); /* half-way after five turns: either neighbour, never beyond */
    assert_int_equal(quantize_axis(&grid, FLOCK_Z3, DEG(8 + 360 * 5), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 1u);
    assert_int_equal(mask, 0u); /* wrapping never clamps */
}

static void test_quantize_clamps_at_edges(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    uint32_t i, mask;
    assert_int_equal(quantize_axis(&grid, FLOCK_Z1, 302.4f, &i, &mask), FLOCK_OK);
    assert_int_equal(i, 120u); /* nearest point is the edge itself: not clamped */
    assert_int_equal(quantize_axis(&grid, FLOCK_Z1, 302.6f, &i, &mask), FLOCK_CLAMPED);
    assert_int_equal(i, 120u);
    assert_int_equal(mask, 1u << FLOCK_Z1);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z2, -1.0e5f, &i, &mask), FLOCK_CLAMPED);
    assert_int_equal(i, 0u);
    assert_int_equal(mask, 1u << FLOCK_Z2);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z2, 9.9e5f, &i, &mask), FLOCK_CLAMPED);
    assert_int_equal(i, 120u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z4, DEG(34), &i, &mask), FLOCK_OK);
    assert_int_equal(i, 6u);
    assert_int_equal(quantize_axis(&grid, FLOCK_Z5, DEG(-36), &i, &mask), FLOCK_CLAMPED);
    assert_int_equal(i, 0u);
    assert_int_equal(mask, 1u << FLOCK_Z5);
}

static void test_quantize_rejects_bad_input(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    flock_grid_t bad = grid;
    float z[FLOCK_DIMS] = {10.0f, 10.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    uint32_t idx[FLOCK_DIMS] = {7, 7, 7, 7, 7, 7};
    uint32_t mask = 7;
    int i;
    assert_int_equal(flock_quantize(NULL, z, idx, &mask), FLOCK_EINVAL);
    assert_int_equal(flock_quantize(&grid, NULL, idx, &mask), FLOCK_EINVAL);
    assert_int_equal(flock_quantize(&grid, z, NULL, &mask), FLOCK_EINVAL);
    assert_int_equal(flock_quantize(&grid, z, idx, NULL), FLOCK_EINVAL);
    z[FLOCK_Z6] = NAN;
    assert_int_equal(flock_quantize(&grid, z, idx, &mask), FLOCK_ENONFINITE);
    z[FLOCK_Z6] = -INFINITY;
    assert_int_equal(flock_quantize(&grid, z, idx, &mask), FLOCK_ENONFINITE);
    z[FLOCK_Z6] = 0.0f;
    z[FLOCK_Z3] = 1.0e4f;
    assert_int_equal(flock_quantize(&grid, z, idx, &mask), FLOCK_ERANGE);
    z[FLOCK_Z3] = 0.0f;
    z[FLOCK_Z1] = 3.0e7f;
    assert_int_equal(flock_quantize(&grid, z, idx, &mask), FLOCK_ERANGE);
    z[FLOCK_Z1] = 0.0f;
    bad.axis[FLOCK_Z2].step = -5.0f;
    assert_int_equal(flock_quantize(&bad, z, idx, &mask), FLOCK_EGRID);
    for (i = 0; i < FLOCK_DIMS; ++i) {
        assert_int_equal(idx[i], 7u);
    }
    assert_int_equal(mask, 7u);
}

static uint32_t mirror_index(const flock_grid_t *grid, int axis, uint32_t i)
{
    uint32_t n = grid->axis[axis].count;
    if (axis == FLOCK_Z1) {
        return i;
    }
    if (grid->axis[axis].wraps) {
        return (n - i) % n;
    }
    return n - 1u - i;
}

static int near_half_way(const flock_grid_t *grid, const float z[FLOCK_DIMS])
{
    int i;
    for (i = 0; i < FLOCK_DIMS; ++i) {
        float u = (z[i] - grid->axis[i].first) / grid->axis[i].step;
        float frac = u - floorf(u);
        if (fabsf(frac - 0.5f) < 1e-3f) {
            return 1;
        }
    }
    return 0;
}

static void test_quantize_properties_random_states(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    int n;
    int mirrored = 0;
    for (n = 0; n < 200000; ++n) {
        float z[FLOCK_DIMS];
        float m[FLOCK_DIMS];
        float p[FLOCK_DIMS];
        uint32_t idx[FLOCK_DIMS], again[FLOCK_DIMS], midx[FLOCK_DIMS];
        uint32_t mask, mask2;
        int i;
        z[FLOCK_Z1] = uniform(-400.0f, 400.0f);
        z[FLOCK_Z2] = uniform(-400.0f, 400.0f);
        z[FLOCK_Z3] = uniform(-FLOCK_PI_F, FLOCK_PI_F);
        z[FLOCK_Z4] = uniform(DEG(-45), DEG(45));
        z[FLOCK_Z5] = uniform(DEG(-45), DEG(45));
        z[FLOCK_Z6] = uniform(DEG(-45), DEG(45));
        assert_true(flock_quantize(&grid, z, idx, &mask) >= 0);
        /* q(z) is a grid point, and the nearest one on every unclamped axis. */
        assert_int_equal(flock_grid_point(&grid, idx, p), FLOCK_OK);
        for (i = 0; i < FLOCK_DIMS; ++i) {
            float err = z[i] - p[i];
            if (grid.axis[i].wraps) {
                (void)flock_wrap_angle(err, &err);
            }
            if (!(mask & (1u << i))) {
                assert_true(fabsf(err) <= 0.5f * grid.axis[i].step * (1.0f + 1e-5f));
            }
        }
        /* q(q(z)) = q(z), without clamping. */
        assert_int_equal(flock_quantize(&grid, p, again, &mask2), FLOCK_OK);
        assert_memory_equal(idx, again, sizeof idx);
        /* Mirror state: z2, z3 and the rolls negated. */
        if (!near_half_way(&grid, z)) {
            m[FLOCK_Z1] = z[FLOCK_Z1];
            for (i = FLOCK_Z2; i < FLOCK_DIMS; ++i) {
                m[i] = -z[i];
            }
            assert_true(flock_quantize(&grid, m, midx, &mask2) >= 0);
            assert_int_equal(mask, mask2);
            for (i = 0; i < FLOCK_DIMS; ++i) {
                assert_int_equal(midx[i], mirror_index(&grid, i, idx[i]));
            }
            ++mirrored;
        }
    }
    assert_true(mirrored > 190000);
}

static void test_axis_round_matches_quantize(void **state)
{
    (void)state;
    /* The inline core the generator uses gives the same index as the full quantizer. */
    flock_grid_t grid = paper_grid();
    int n;
    for (n = 0; n < 100000; ++n) {
        float z[FLOCK_DIMS] = {0};
        uint32_t idx[FLOCK_DIMS], mask, clamped = 0;
        const flock_axis_t *ax = &grid.axis[FLOCK_Z2];
        z[FLOCK_Z2] = uniform(-320.0f, 320.0f);
        (void)flock_quantize(&grid, z, idx, &mask);
        assert_int_equal(flock_axis_round((z[FLOCK_Z2] - ax->first) / ax->step, ax->count, ax->wraps, &clamped),
                         idx[FLOCK_Z2]);
        assert_int_equal(clamped, (mask >> FLOCK_Z2) & 1u);
    }
}

/* ---- actions -------------------------------------------------------- */

static void test_actions_stay_inside_command_set(void **state)
{
    (void)state;
    flock_grid_t grid = paper_grid();
    int8_t off[3] = {9, 9, 9};
    uint32_t n = 0;
    assert_int_equal(flock_actions(&grid, 3, off, &n), FLOCK_OK);
    assert_int_equal(n, 3u);
    assert_int_equal(off[0], 0);
    assert_int_equal(off[1], -1);
    assert_int_equal(off[2], 1);
    assert_int_equal(flock_actions(&grid, 0, off, &n), FLOCK_OK); /* -30 deg: cannot roll further left */
    assert_int_equal(n, 2u);
    assert_int_equal(off[0], 0);
    assert_int_equal(off[1], 1);
    assert_int_equal(flock_actions(&grid, 6, off, &n), FLOCK_OK);
    assert_int_equal(n, 2u);
    assert_int_equal(off[0], 0);
    assert_int_equal(off[1], -1);
    assert_int_equal(flock_actions(&grid, 7, off, &n), FLOCK_EINVAL);
    assert_int_equal(flock_actions(NULL, 3, off, &n), FLOCK_EINVAL);
    assert_int_equal(flock_actions(&grid, 3, NULL, &n), FLOCK_EINVAL);
}

static void test_strerror_covers_every_code(void **state)
{
    (void)state;
    const int codes[] = {FLOCK_OK, FLOCK_CLAMPED, FLOCK_EINVAL, FLOCK_ENONFINITE, FLOCK_ERANGE, FLOCK_EGRID,
                         FLOCK_EPARAM, FLOCK_ETRUNC, FLOCK_EMAGIC, FLOCK_EVERSION, FLOCK_EHEADER, FLOCK_ECRC,
                         FLOCK_EOFFSET, FLOCK_EPAYLOAD};
    const char *unknown = flock_strerror(-999);
    size_t i, j;
    assert_non_null(unknown);
#ifdef FLOCK_NO_ERRSTR
    /* A runtime built without message texts (CMake option FLOCK_NO_ERRSTR). */
    assert_string_equal(unknown, "");
    for (i = 0; i < sizeof codes / sizeof codes[0]; ++i) {
        assert_string_equal(flock_strerror(codes[i]), "");
    }
    (void)j;
    return;
#endif
    for (i = 0; i < sizeof codes / sizeof codes[0]; ++i) {
        const char *s = flock_strerror(codes[i]);
        assert_non_null(s);
        assert_true(strlen(s) > 0);
        assert_string_not_equal(s, unknown);
        for (j = 0; j < i; ++j) {
            assert_string_not_equal(s, flock_strerror(codes[j]));
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_relative_state_leader_north_follower_east),
        cmocka_unit_test(test_relative_state_ahead_and_left),
        cmocka_unit_test(test_relative_state_heading_wraps),
        cmocka_unit_test(test_relative_state_rejects_bad_input),
        cmocka_unit_test(test_wrap_angle),
        cmocka_unit_test(test_cost_inside_annulus_aligned_is_zero),
        cmocka_unit_test(test_cost_inside_inner_radius),
        cmocka_unit_test(test_cost_outside_outer_radius),
        cmocka_unit_test(test_cost_heading_term_in_annulus),
        cmocka_unit_test(test_cost_rejects_bad_input),
        cmocka_unit_test(test_slot_inside_and_on_the_edges),
        cmocka_unit_test(test_slot_beyond_each_edge),
        cmocka_unit_test(test_slot_wraps_at_180),
        cmocka_unit_test(test_slot_matches_a_sampled_reference),
        cmocka_unit_test(test_slot_cost_uses_the_slot_distance),
        cmocka_unit_test(test_no_slot_is_the_paper_cost_bit_for_bit),
        cmocka_unit_test(test_mirrored_slots_give_mirrored_costs_exactly),
        cmocka_unit_test(test_slot_validation),
        cmocka_unit_test(test_paper_grid_size),
        cmocka_unit_test(test_grid_validate_rejects),
        cmocka_unit_test(test_validate_documented_rules),
        cmocka_unit_test(test_flat_index_round_trip_full_paper_grid),
        cmocka_unit_test(test_grid_point_values),
        cmocka_unit_test(test_quantize_half_way_rounds_up),
        cmocka_unit_test(test_quantize_heading_wraps),
        cmocka_unit_test(test_quantize_clamps_at_edges),
        cmocka_unit_test(test_quantize_rejects_bad_input),
        cmocka_unit_test(test_quantize_properties_random_states),
        cmocka_unit_test(test_axis_round_matches_quantize),
        cmocka_unit_test(test_actions_stay_inside_command_set),
        cmocka_unit_test(test_strerror_covers_every_code),
    };
    return cmocka_run_group_tests_name("model", tests, NULL, NULL);
}

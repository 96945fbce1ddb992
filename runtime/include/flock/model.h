/*
 * model.h - the flock model core: aircraft state, relative state, cost,
 * grid, quantizer and action set (the model: docs/model.md).
 *
 * This is the single source of truth for the model. The generator links it
 * and calls the same quantizer, so a policy table and the runtime that reads
 * it agree bit for bit on which grid point a state belongs to.
 *
 * Units: SI throughout, angles in radians. Frames:
 *   world    ENU: x east, y north, heading psi counter-clockwise from east.
 *   roll     NED body frame: positive roll = right wing down = right turn,
 *            so heading decreases: psi' = -(g/s) tan(phi).
 *
 * Relative state z (float z[FLOCK_DIMS]):
 *   z[0] z1  m    follower position ahead of the leader (leader heading frame)
 *   z[1] z2  m    follower position to the leader's left
 *   z[2] z3  rad  wrap(psi_f - psi_l) in [-pi, pi)
 *   z[3] z4  rad  follower roll phi_f
 *   z[4] z5  rad  leader roll phi_l
 *   z[5] z6  rad  leader's current roll command r_l
 *
 * Grids: flock_grid_validate() checks everything about a grid once (the table
 * reader does it at open). The per-state functions (quantize, index, point,
 * actions) re-check each axis - what their arithmetic needs to stay defined -
 * and return FLOCK_EGRID for a malformed one, but not the cross-axis rules.
 *
 * Cost: no function allocates, recurses or touches global state. Stack use is
 * under 128 bytes per call; time is a few tens of floating-point operations
 * (relative state: one sinf/cosf pair; cost: one sqrtf; with a slot also
 * two sinf/cosf pairs, one atan2f and one more sqrtf).
 *
 * Example:
 *   flock_grid_t grid;
 *   flock_grid_init_paper(&grid);
 *   float z[FLOCK_DIMS];
 *   uint32_t idx[FLOCK_DIMS], flat, clamped;
 *   if (flock_relative_state(&leader, &follower, z) == FLOCK_OK &&
 *       flock_quantize(&grid, z, idx, &clamped) >= 0 &&
 *       flock_grid_flat_index(&grid, idx, &flat) == FLOCK_OK) { ... }
 */
#ifndef FLOCK_MODEL_H
#define FLOCK_MODEL_H

#include <math.h>
#include <stdint.h>

#include "flock/flock.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Number of relative-state dimensions. */
#define FLOCK_DIMS 6

/* Axis numbers into z[] and flock_grid_t.axis[]. */
#define FLOCK_Z1 0
#define FLOCK_Z2 1
#define FLOCK_Z3 2
#define FLOCK_Z4 3
#define FLOCK_Z5 4
#define FLOCK_Z6 5

/* pi: the one definition of the project (host code uses it in double, the runtime in float). */
#define FLOCK_PI 3.14159265358979323846
#define FLOCK_PI_F ((float)FLOCK_PI)
#define FLOCK_TWO_PI_F ((float)(2.0 * FLOCK_PI))
#define FLOCK_DEG_TO_RAD_F (FLOCK_PI_F / 180.0f)

/*
 * Limits beyond which an input is "absurd" and rejected with FLOCK_ERANGE
 * (a float still resolves these to better than 0.1 m and 1e-5 rad).
 */
#define FLOCK_MAX_ABS_POSITION_M 1.0e6f  /* 1000 km from the local origin */
#define FLOCK_MAX_ABS_ANGLE_RAD 64.0f    /* about ten turns, before wrapping */
#define FLOCK_MAX_AIRSPEED_MPS 200.0f
#define FLOCK_MAX_GRID_POINTS 0xFFFFFFFFu /* flat indices are uint32_t */
#define FLOCK_MAX_AXIS_COUNT 65536u       /* values on one axis */

/* One aircraft's state as its autopilot reports it. */
typedef struct flock_aircraft {
    float x_m;          /* east position, m, |x| <= FLOCK_MAX_ABS_POSITION_M */
    float y_m;          /* north position, m, same limit */
    float heading_rad;  /* psi, CCW from east, any value with |psi| <= 64 */
    float roll_rad;     /* phi, NED: positive = right wing down, |phi| < pi/2 */
    float airspeed_mps; /* s, 0 <= s <= FLOCK_MAX_AIRSPEED_MPS */
    float roll_cmd_rad; /* current roll setpoint r, |r| < pi/2 */
} flock_aircraft_t;

/*
 * One axis of a product grid: values first + i * step for i in [0, count).
 * wraps != 0 marks a periodic angle axis: then count * step must equal 2 pi
 * (to 1e-5 relative) and indices wrap modulo count. Otherwise the axis clamps:
 * a value beyond either end maps to the end point and is reported as clamped.
 */
typedef struct flock_axis {
    float first;    /* value of index 0, SI unit of the axis (m or rad) */
    float step;     /* spacing, > 0 */
    uint32_t count; /* number of values, >= 1 */
    uint32_t wraps; /* 0: clamp at the ends, 1: periodic */
} flock_axis_t;

/*
 * The state grid S: a product of FLOCK_DIMS axes. Flat index order has z1
 * fastest: flat = i1 + n1 * (i2 + n2 * (i3 + n3 * (i4 + n4 * (i5 + n5 * i6)))),
 * so one (z1, z2) slice is a contiguous block of n1 * n2 entries.
 *
 * Axes 4..6 (rolls and the leader's command) are the roll-command set C:
 * the follower's actions are neighbours on axis 4 (see flock_actions()).
 */
typedef struct flock_grid {
    flock_axis_t axis[FLOCK_DIMS];
} flock_grid_t;

/*
 * The paper's Table I values (docs/model.md): the defaults of the generator's
 * configuration and of any tool that runs without a table. Wherever a table is
 * loaded, its own parameters are used instead. Double literals, so that double
 * code gets exactly 0.05 and 9.81; cast for float fields.
 */
#define FLOCK_PAPER_COST_A_M 40.0        /* m */
#define FLOCK_PAPER_COST_B_M 65.0        /* m */
#define FLOCK_PAPER_COST_BETA_PER_M 0.05 /* 1/m */
#define FLOCK_PAPER_GRAVITY_MPS2 9.81    /* m/s^2 */

/*
 * Cost parameters (paper Table I: FLOCK_PAPER_COST_*). The slot (docs/model.md,
 * "The cost"): the sector of the annulus whose bearing from the leader,
 * atan2(z2, z1) (counter-clockwise from the leader's heading, so +pi/2 is its
 * left), lies within slot_width_rad / 2 of slot_bearing_rad. Width 0 means no
 * slot (the paper's annulus); so does width 2 pi (the sector is the whole
 * annulus). All zero: the paper's cost, bit for bit.
 */
typedef struct flock_cost_params {
    float a_m;              /* inner radius of the annulus, m, 0 <= a <= b */
    float b_m;              /* outer radius, m, b <= FLOCK_MAX_ABS_POSITION_M */
    float beta_per_m;       /* heading-term weight decay, 1/m, >= 0 */
    float slot_bearing_rad; /* slot centre, rad, in [-pi, pi]; ignored without a slot */
    float slot_width_rad;   /* slot width, rad, in [0, 2 pi]; 0 or 2 pi: no slot */
} flock_cost_params_t;

/*
 * Fills grid with the paper's grid: X = {-300, -295, ..., 300} m (121 values)
 * for z1 and z2, Psi = {0, 15, ..., 345} deg (24, wrapping) for z3, and
 * C = {-30, -20, ..., 30} deg (7, clamping) for z4, z5 and z6.
 * 120,524,712 points. Returns FLOCK_OK, or FLOCK_EINVAL if grid is NULL.
 */
int flock_grid_init_paper(flock_grid_t *grid);

/*
 * Checks a grid description. The rules it enforces (docs/model.md, "The grid
 * and the quantizer"):
 *   every axis     first finite, |first| <= FLOCK_MAX_ABS_POSITION_M;
 *                  step finite and > 0; 1 <= count <= FLOCK_MAX_AXIS_COUNT;
 *                  wraps is 0 or 1;
 *   wrapping axes  |count * step - 2 pi| <= 1e-5 * 2 pi (in float) and
 *                  |first| <= 2 pi;
 *   the grid       product of the counts <= FLOCK_MAX_GRID_POINTS;
 *                  z1 and z2 clamp, z3 wraps;
 *                  axes 4, 5, 6 identical (first, step, count, wraps equal),
 *                  axis 4 clamps and has a value at 0 rad: -first / step
 *                  within 1e-3 of an integer in [0, count - 1] (the command
 *                  set must contain "wings level").
 * Not checked: where an axis ends (first + (count - 1) * step), or that the
 * command values lie inside (-pi/2, pi/2).
 * Returns FLOCK_OK, FLOCK_EINVAL (NULL) or FLOCK_EGRID.
 */
int flock_grid_validate(const flock_grid_t *grid);

/*
 * Number of grid points into *count. Returns FLOCK_OK, FLOCK_EINVAL or
 * FLOCK_EGRID (grid invalid; *count untouched).
 */
int flock_grid_size(const flock_grid_t *grid, uint32_t *count);

/*
 * Index of the zero-roll value on axis 4 (the command set) into *zero_index.
 * Returns FLOCK_OK, FLOCK_EINVAL or FLOCK_EGRID.
 */
int flock_grid_zero_roll_index(const flock_grid_t *grid, uint32_t *zero_index);

/*
 * The core of the quantizer on one axis, shared with the generator's inner
 * loop. u is the coordinate in step units relative to the first value,
 * u = (v - first) / step. Rounds to the nearest integer; exactly half-way
 * (frac(u) == 0.5) goes up, towards +infinity. On a wrapping axis the result
 * is taken modulo count; otherwise it is clamped to [0, count - 1] and
 * *clamped is set to 1 when clamping changed it (else left as is).
 * u must be finite; on a wrapping axis also |u| < 2^22 (flock_quantize()
 * guarantees that through FLOCK_MAX_ABS_ANGLE_RAD and the grid limits).
 * count is at most FLOCK_MAX_AXIS_COUNT, so all float arithmetic is exact.
 */
static inline uint32_t flock_axis_round(float u, uint32_t count, uint32_t wraps, uint32_t *clamped)
{
    float r;
    if (!wraps) {
        if (u >= (float)count) { /* also catches huge u before any rounding */
            *clamped = 1u;
            return count - 1u;
        }
        if (u < -1.0f) {
            *clamped = 1u;
            return 0u;
        }
    }
    r = floorf(u);
    if (u - r >= 0.5f) { /* exact: u - floor(u) is representable for |u| < 2^23 */
        r += 1.0f;
    }
    if (wraps) {
        const float n = (float)count;
        r -= n * floorf(r / n); /* r / n is off an integer by >= 1/n, rounding error < 1/(4n) */
        return (uint32_t)r;
    }
    if (r < 0.0f) {
        *clamped = 1u;
        return 0u;
    }
    if (r > (float)(count - 1u)) {
        *clamped = 1u;
        return count - 1u;
    }
    return (uint32_t)r;
}

/*
 * Quantizer q(z): the L1-nearest grid point of z, which on a product grid is
 * per-axis rounding with flock_axis_round(). idx[i] receives the index on
 * axis i. *clamped_mask receives bit i set where axis i was clamped.
 *
 * Edges: exactly half-way between two values rounds to the larger index
 * (e.g. z1 = 2.5 m on the paper grid gives 5 m). On wrapping axes, values
 * wrap: with Psi = {0, 15, ..., 345} deg, -90 deg gives 270 deg, and
 * 352.5 deg and above give index 0 (0 deg). On a clamping axis a value
 * beyond an end gives the end index; it sets its bit from half a step above
 * the last value (u >= count - 1/2) or more than half a step below the first
 * (u < -1/2, with u = (v - first) / step as at flock_axis_round()).
 *
 * Returns FLOCK_OK (inside the grid), FLOCK_CLAMPED (some axis clamped),
 * FLOCK_EINVAL (NULL), FLOCK_ENONFINITE (NaN/inf in z), FLOCK_ERANGE
 * (|z| beyond FLOCK_MAX_ABS_POSITION_M on a clamping axis or
 * FLOCK_MAX_ABS_ANGLE_RAD on a wrapping one) or FLOCK_EGRID. On error,
 * idx and *clamped_mask are untouched.
 */
int flock_quantize(const flock_grid_t *grid, const float z[FLOCK_DIMS], uint32_t idx[FLOCK_DIMS],
                   uint32_t *clamped_mask);

/*
 * Flat index of grid point idx (order as documented at flock_grid_t).
 * Returns FLOCK_OK, FLOCK_EINVAL (NULL, or an idx[i] >= count) or FLOCK_EGRID.
 */
int flock_grid_flat_index(const flock_grid_t *grid, const uint32_t idx[FLOCK_DIMS], uint32_t *flat);

/*
 * Inverse of flock_grid_flat_index(). Returns FLOCK_OK, FLOCK_EINVAL (NULL,
 * or flat >= size) or FLOCK_EGRID.
 */
int flock_grid_unflatten(const flock_grid_t *grid, uint32_t flat, uint32_t idx[FLOCK_DIMS]);

/*
 * Values of grid point idx into z (first + i * step per axis). Wrapping
 * axes are returned in [-pi, pi) (so z3 matches flock_relative_state()).
 * Returns FLOCK_OK, FLOCK_EINVAL (NULL or idx out of range) or FLOCK_EGRID.
 */
int flock_grid_point(const flock_grid_t *grid, const uint32_t idx[FLOCK_DIMS], float z[FLOCK_DIMS]);

/*
 * Wraps an angle to [-pi, pi). Returns FLOCK_OK, FLOCK_EINVAL (NULL out),
 * FLOCK_ENONFINITE or FLOCK_ERANGE (|angle| > FLOCK_MAX_ABS_ANGLE_RAD).
 */
int flock_wrap_angle(float angle_rad, float *wrapped_rad);

/*
 * The same wrap in double precision, for host code that integrates or analyses
 * trajectories in double (generator, bench, analysis); not used by the runtime
 * itself. No range check: NaN and inf give NaN. The result lies in [-pi, pi),
 * except that a tiny negative input can round to exactly +pi.
 */
static inline double flock_wrap_angle_d(double angle_rad)
{
    const double pi = FLOCK_PI;
    double a = fmod(angle_rad + pi, 2.0 * pi);
    if (a < 0.0) {
        a += 2.0 * pi;
    }
    return a - pi;
}

/*
 * Relative state z of follower with respect to leader (see the top of this
 * file): (z1, z2) = Rot(-psi_l) (p_f - p_l), z3 = wrap(psi_f - psi_l),
 * z4 = phi_f, z5 = phi_l, z6 = r_l.
 * Example: leader at the origin heading north, follower 50 m east heading east
 * gives z1 = 0, z2 = -50, z3 = -pi/2.
 * Returns FLOCK_OK, FLOCK_EINVAL (NULL), FLOCK_ENONFINITE or FLOCK_ERANGE
 * (a field beyond the limits documented at flock_aircraft_t). z is untouched
 * on error.
 */
int flock_relative_state(const flock_aircraft_t *leader, const flock_aircraft_t *follower,
                         float z[FLOCK_DIMS]);

/*
 * Checks an aircraft state against the limits at flock_aircraft_t.
 * Returns FLOCK_OK, FLOCK_EINVAL, FLOCK_ENONFINITE or FLOCK_ERANGE.
 */
int flock_aircraft_validate(const flock_aircraft_t *aircraft);

/*
 * Checks cost parameters: all five finite, 0 <= a <= b,
 * b <= FLOCK_MAX_ABS_POSITION_M, beta >= 0, 0 <= slot_width_rad <= 2 pi
 * (FLOCK_TWO_PI_F) and -pi <= slot_bearing_rad <= pi (FLOCK_PI_F).
 * Returns FLOCK_OK, FLOCK_EINVAL (NULL) or FLOCK_EPARAM (any rule broken).
 */
int flock_cost_params_validate(const flock_cost_params_t *params);

/* 1 if params describe a slot (0 < width < 2 pi), else 0; params must be valid. */
static inline int flock_cost_has_slot(const flock_cost_params_t *params)
{
    return params->slot_width_rad > 0.0f && params->slot_width_rad < FLOCK_TWO_PI_F;
}

/*
 * Distance in metres from the point (z1, z2) to the slot region into *d_m:
 * without a slot the distance to the annulus, eq. (5), max(a - rho, 0, rho - b);
 * with one the Euclidean distance to the annular sector (docs/model.md,
 * "The cost"): the radial distance when the point's bearing lies inside the
 * slot, else the distance to the nearer radial edge, the segment from a to b
 * along bearing slot_bearing_rad +- slot_width_rad / 2.
 * Returns FLOCK_OK, FLOCK_EINVAL (NULL), FLOCK_EPARAM, FLOCK_ENONFINITE or
 * FLOCK_ERANGE (|z1|, |z2| beyond the position limit). *d_m untouched on error.
 */
int flock_slot_distance(const flock_cost_params_t *params, float z1, float z2, float *d_m);

/*
 * Flocking cost of z (paper eq. 5-6):
 *   rho = |(z1, z2)|, d = max(a - rho, 0, rho - b),
 *   g   = max(d, a |z3| / (pi (1 + beta d))),
 * with a slot d = flock_slot_distance() instead (no slot: eq. (5) bit for bit).
 * z3 is used as given (callers pass a wrapped angle in [-pi, pi)). Any of
 * g, d_m, rho_m may be NULL when not wanted.
 * Returns FLOCK_OK, FLOCK_EINVAL (params or z NULL), FLOCK_EPARAM,
 * FLOCK_ENONFINITE or FLOCK_ERANGE (|z1|, |z2| beyond the position limit or
 * |z3| > pi). Outputs untouched on error.
 */
int flock_cost(const flock_cost_params_t *params, const float z[FLOCK_DIMS], float *g, float *d_m,
               float *rho_m);

/*
 * The follower's action set U(q(phi_f)) as index offsets {-1, 0, +1} on the
 * command axis (axis 4) that stay inside it, written to offsets[0..*count-1]
 * in tie-break order: 0 first, then -1, then +1 (smaller change first, then
 * smaller command). roll_index is the follower's quantized roll (idx[3]).
 * *count is 1, 2 or 3 (1 only for a one-value axis).
 * Returns FLOCK_OK, FLOCK_EINVAL (NULL or roll_index out of range) or FLOCK_EGRID.
 */
int flock_actions(const flock_grid_t *grid, uint32_t roll_index, int8_t offsets[3], uint32_t *count);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_MODEL_H */

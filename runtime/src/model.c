/* model.c - relative state, cost, grid and quantizer (see flock/model.h). */
#include "flock/model.h"

#include <stddef.h>

static int is_finite_f(float v)
{
    /* Written out so that it needs no C99 isfinite() macro support in libm. */
    return v == v && v - v == 0.0f;
}

int flock_wrap_angle(float angle_rad, float *wrapped_rad)
{
    float w;
    if (wrapped_rad == NULL) {
        return FLOCK_EINVAL;
    }
    if (!is_finite_f(angle_rad)) {
        return FLOCK_ENONFINITE;
    }
    if (fabsf(angle_rad) > FLOCK_MAX_ABS_ANGLE_RAD) {
        return FLOCK_ERANGE;
    }
    w = angle_rad - FLOCK_TWO_PI_F * floorf((angle_rad + FLOCK_PI_F) / FLOCK_TWO_PI_F);
    /* Float rounding can land exactly on either end; keep the interval half-open. */
    if (w >= FLOCK_PI_F) {
        w -= FLOCK_TWO_PI_F;
    }
    if (w < -FLOCK_PI_F) {
        w = -FLOCK_PI_F;
    }
    *wrapped_rad = w;
    return FLOCK_OK;
}

static int axis_validate(const flock_axis_t *axis)
{
    if (!is_finite_f(axis->first) || !is_finite_f(axis->step) || !(axis->step > 0.0f)) {
        return FLOCK_EGRID;
    }
    if (axis->count < 1u || axis->count > FLOCK_MAX_AXIS_COUNT || axis->wraps > 1u) {
        return FLOCK_EGRID;
    }
    if (fabsf(axis->first) > FLOCK_MAX_ABS_POSITION_M) {
        return FLOCK_EGRID;
    }
    if (axis->wraps) {
        const float span = axis->step * (float)axis->count;
        if (fabsf(span - FLOCK_TWO_PI_F) > 1e-5f * FLOCK_TWO_PI_F || fabsf(axis->first) > FLOCK_TWO_PI_F) {
            return FLOCK_EGRID;
        }
    }
    return FLOCK_OK;
}

static int axes_equal(const flock_axis_t *a, const flock_axis_t *b)
{
    return a->first == b->first && a->step == b->step && a->count == b->count && a->wraps == b->wraps;
}

/*
 * The per-call check of the hot functions (quantize, index, point): every axis
 * well formed, which is all their arithmetic needs to stay defined. The
 * cross-axis rules (command axes identical, a zero roll) are checked once, by
 * flock_grid_validate(), when a grid is made or a table is opened.
 */
static int grid_axes_valid(const flock_grid_t *grid, uint64_t *points)
{
    uint64_t n = 1u;
    uint32_t i;
    for (i = 0; i < FLOCK_DIMS; ++i) {
        if (axis_validate(&grid->axis[i]) != FLOCK_OK) {
            return FLOCK_EGRID;
        }
        n *= grid->axis[i].count; /* <= 2^16 each: stops before overflowing, see below */
        if (n > FLOCK_MAX_GRID_POINTS) {
            return FLOCK_EGRID;
        }
    }
    *points = n;
    return FLOCK_OK;
}

int flock_grid_zero_roll_index(const flock_grid_t *grid, uint32_t *zero_index)
{
    const flock_axis_t *c;
    float u;
    float r;
    if (grid == NULL || zero_index == NULL) {
        return FLOCK_EINVAL;
    }
    c = &grid->axis[FLOCK_Z4];
    if (axis_validate(c) != FLOCK_OK || c->wraps) {
        return FLOCK_EGRID;
    }
    /* Zero must be a grid value (to a thousandth of a step), not merely inside the range. */
    u = -c->first / c->step;
    r = floorf(u + 0.5f);
    if (fabsf(u - r) > 1e-3f || r < 0.0f || r > (float)(c->count - 1u)) {
        return FLOCK_EGRID;
    }
    *zero_index = (uint32_t)r;
    return FLOCK_OK;
}

int flock_grid_validate(const flock_grid_t *grid)
{
    uint32_t zero;
    uint64_t points;
    if (grid == NULL) {
        return FLOCK_EINVAL;
    }
    if (grid_axes_valid(grid, &points) != FLOCK_OK) {
        return FLOCK_EGRID;
    }
    if (grid->axis[FLOCK_Z1].wraps || grid->axis[FLOCK_Z2].wraps || !grid->axis[FLOCK_Z3].wraps) {
        return FLOCK_EGRID;
    }
    if (!axes_equal(&grid->axis[FLOCK_Z4], &grid->axis[FLOCK_Z5]) ||
        !axes_equal(&grid->axis[FLOCK_Z4], &grid->axis[FLOCK_Z6])) {
        return FLOCK_EGRID;
    }
    return flock_grid_zero_roll_index(grid, &zero);
}

int flock_grid_init_paper(flock_grid_t *grid)
{
    uint32_t i;
    if (grid == NULL) {
        return FLOCK_EINVAL;
    }
    for (i = FLOCK_Z1; i <= FLOCK_Z2; ++i) {
        grid->axis[i].first = -300.0f;
        grid->axis[i].step = 5.0f;
        grid->axis[i].count = 121u;
        grid->axis[i].wraps = 0u;
    }
    grid->axis[FLOCK_Z3].first = 0.0f;
    grid->axis[FLOCK_Z3].step = 15.0f * FLOCK_DEG_TO_RAD_F;
    grid->axis[FLOCK_Z3].count = 24u;
    grid->axis[FLOCK_Z3].wraps = 1u;
    for (i = FLOCK_Z4; i <= FLOCK_Z6; ++i) {
        grid->axis[i].first = -30.0f * FLOCK_DEG_TO_RAD_F;
        grid->axis[i].step = 10.0f * FLOCK_DEG_TO_RAD_F;
        grid->axis[i].count = 7u;
        grid->axis[i].wraps = 0u;
    }
    return FLOCK_OK;
}

int flock_grid_size(const flock_grid_t *grid, uint32_t *count)
{
    uint32_t i;
    uint32_t n = 1u;
    int status;
    if (grid == NULL || count == NULL) {
        return FLOCK_EINVAL;
    }
    status = flock_grid_validate(grid);
    if (status != FLOCK_OK) {
        return status;
    }
    for (i = 0; i < FLOCK_DIMS; ++i) {
        n *= grid->axis[i].count; /* validated: no overflow */
    }
    *count = n;
    return FLOCK_OK;
}

int flock_quantize(const flock_grid_t *grid, const float z[FLOCK_DIMS], uint32_t idx[FLOCK_DIMS],
                   uint32_t *clamped_mask)
{
    uint32_t out[FLOCK_DIMS];
    uint32_t mask = 0u;
    uint32_t i;
    if (grid == NULL || z == NULL || idx == NULL || clamped_mask == NULL) {
        return FLOCK_EINVAL;
    }
    for (i = 0; i < FLOCK_DIMS; ++i) {
        const flock_axis_t *axis = &grid->axis[i];
        uint32_t clamped = 0u;
        float v = z[i];
        if (axis_validate(axis) != FLOCK_OK) {
            return FLOCK_EGRID;
        }
        if (!is_finite_f(v)) {
            return FLOCK_ENONFINITE;
        }
        if (fabsf(v) > (axis->wraps ? FLOCK_MAX_ABS_ANGLE_RAD : FLOCK_MAX_ABS_POSITION_M)) {
            return FLOCK_ERANGE;
        }
        out[i] = flock_axis_round((v - axis->first) / axis->step, axis->count, axis->wraps, &clamped);
        mask |= clamped << i;
    }
    for (i = 0; i < FLOCK_DIMS; ++i) {
        idx[i] = out[i];
    }
    *clamped_mask = mask;
    return mask ? FLOCK_CLAMPED : FLOCK_OK;
}

int flock_grid_flat_index(const flock_grid_t *grid, const uint32_t idx[FLOCK_DIMS], uint32_t *flat)
{
    uint32_t f = 0u;
    uint64_t points;
    int i;
    if (grid == NULL || idx == NULL || flat == NULL) {
        return FLOCK_EINVAL;
    }
    if (grid_axes_valid(grid, &points) != FLOCK_OK) {
        return FLOCK_EGRID;
    }
    for (i = FLOCK_DIMS - 1; i >= 0; --i) {
        if (idx[i] >= grid->axis[i].count) {
            return FLOCK_EINVAL;
        }
        f = f * grid->axis[i].count + idx[i];
    }
    *flat = f;
    return FLOCK_OK;
}

int flock_grid_unflatten(const flock_grid_t *grid, uint32_t flat, uint32_t idx[FLOCK_DIMS])
{
    uint64_t points;
    uint32_t i;
    if (grid == NULL || idx == NULL) {
        return FLOCK_EINVAL;
    }
    if (grid_axes_valid(grid, &points) != FLOCK_OK) {
        return FLOCK_EGRID;
    }
    if (flat >= points) {
        return FLOCK_EINVAL;
    }
    for (i = 0; i < FLOCK_DIMS; ++i) {
        idx[i] = flat % grid->axis[i].count;
        flat /= grid->axis[i].count;
    }
    return FLOCK_OK;
}

int flock_grid_point(const flock_grid_t *grid, const uint32_t idx[FLOCK_DIMS], float z[FLOCK_DIMS])
{
    float out[FLOCK_DIMS];
    uint64_t points;
    uint32_t i;
    if (grid == NULL || idx == NULL || z == NULL) {
        return FLOCK_EINVAL;
    }
    if (grid_axes_valid(grid, &points) != FLOCK_OK) {
        return FLOCK_EGRID;
    }
    for (i = 0; i < FLOCK_DIMS; ++i) {
        const flock_axis_t *axis = &grid->axis[i];
        if (idx[i] >= axis->count) {
            return FLOCK_EINVAL;
        }
        out[i] = axis->first + (float)idx[i] * axis->step;
        if (axis->wraps) {
            (void)flock_wrap_angle(out[i], &out[i]); /* validated grid: always within limits */
        }
    }
    for (i = 0; i < FLOCK_DIMS; ++i) {
        z[i] = out[i];
    }
    return FLOCK_OK;
}

int flock_aircraft_validate(const flock_aircraft_t *ac)
{
    const float half_pi = 0.5f * FLOCK_PI_F;
    if (ac == NULL) {
        return FLOCK_EINVAL;
    }
    if (!is_finite_f(ac->x_m) || !is_finite_f(ac->y_m) || !is_finite_f(ac->heading_rad) ||
        !is_finite_f(ac->roll_rad) || !is_finite_f(ac->airspeed_mps) || !is_finite_f(ac->roll_cmd_rad)) {
        return FLOCK_ENONFINITE;
    }
    if (fabsf(ac->x_m) > FLOCK_MAX_ABS_POSITION_M || fabsf(ac->y_m) > FLOCK_MAX_ABS_POSITION_M ||
        fabsf(ac->heading_rad) > FLOCK_MAX_ABS_ANGLE_RAD || !(fabsf(ac->roll_rad) < half_pi) ||
        !(fabsf(ac->roll_cmd_rad) < half_pi) || ac->airspeed_mps < 0.0f ||
        ac->airspeed_mps > FLOCK_MAX_AIRSPEED_MPS) {
        return FLOCK_ERANGE;
    }
    return FLOCK_OK;
}

int flock_relative_state(const flock_aircraft_t *leader, const flock_aircraft_t *follower,
                         float z[FLOCK_DIMS])
{
    float dx;
    float dy;
    float c;
    float s;
    float z3;
    int status;
    if (leader == NULL || follower == NULL || z == NULL) {
        return FLOCK_EINVAL;
    }
    status = flock_aircraft_validate(leader);
    if (status != FLOCK_OK) {
        return status;
    }
    status = flock_aircraft_validate(follower);
    if (status != FLOCK_OK) {
        return status;
    }
    /* |psi_f - psi_l| <= 128 rad; wrap the difference of the already-wrapped angles instead. */
    {
        float psi_l;
        float psi_f;
        (void)flock_wrap_angle(leader->heading_rad, &psi_l);
        (void)flock_wrap_angle(follower->heading_rad, &psi_f);
        (void)flock_wrap_angle(psi_f - psi_l, &z3);
        c = cosf(psi_l);
        s = sinf(psi_l);
    }
    dx = follower->x_m - leader->x_m;
    dy = follower->y_m - leader->y_m;
    z[FLOCK_Z1] = c * dx + s * dy;
    z[FLOCK_Z2] = -s * dx + c * dy;
    z[FLOCK_Z3] = z3;
    z[FLOCK_Z4] = follower->roll_rad;
    z[FLOCK_Z5] = leader->roll_rad;
    z[FLOCK_Z6] = leader->roll_cmd_rad;
    return FLOCK_OK;
}

int flock_cost_params_validate(const flock_cost_params_t *p)
{
    if (p == NULL) {
        return FLOCK_EINVAL;
    }
    if (!is_finite_f(p->a_m) || !is_finite_f(p->b_m) || !is_finite_f(p->beta_per_m) ||
        !is_finite_f(p->slot_bearing_rad) || !is_finite_f(p->slot_width_rad)) {
        return FLOCK_EPARAM;
    }
    if (!(p->a_m >= 0.0f) || !(p->b_m >= p->a_m) || !(p->beta_per_m >= 0.0f) ||
        p->b_m > FLOCK_MAX_ABS_POSITION_M) {
        return FLOCK_EPARAM;
    }
    if (!(p->slot_width_rad >= 0.0f) || p->slot_width_rad > FLOCK_TWO_PI_F ||
        fabsf(p->slot_bearing_rad) > FLOCK_PI_F) {
        return FLOCK_EPARAM;
    }
    return FLOCK_OK;
}

/* The checks flock_cost() and flock_slot_distance() share on the position. */
static int position_check(float z1, float z2)
{
    if (!is_finite_f(z1) || !is_finite_f(z2)) {
        return FLOCK_ENONFINITE;
    }
    if (fabsf(z1) > FLOCK_MAX_ABS_POSITION_M || fabsf(z2) > FLOCK_MAX_ABS_POSITION_M) {
        return FLOCK_ERANGE;
    }
    return FLOCK_OK;
}

/* Eq. (5): the distance from radius rho to the annulus [a, b]. */
static float annulus_distance(const flock_cost_params_t *p, float rho)
{
    float d = 0.0f;
    if (p->a_m - rho > d) {
        d = p->a_m - rho;
    }
    if (rho - p->b_m > d) {
        d = rho - p->b_m;
    }
    return d;
}

/* Distance from (z1, z2) to the radial edge at bearing edge: the segment from a to b along it. */
static float edge_distance(const flock_cost_params_t *p, float edge, float z1, float z2)
{
    const float ce = cosf(edge);
    const float se = sinf(edge);
    float t = ce * z1 + se * z2;   /* along the edge */
    const float n = -se * z1 + ce * z2; /* across it */
    if (t < p->a_m) {
        t -= p->a_m;
    } else if (t > p->b_m) {
        t -= p->b_m;
    } else {
        return fabsf(n);
    }
    return sqrtf(t * t + n * n);
}

/*
 * Distance to the annular sector (docs/model.md, "The cost"). In the frame of
 * the slot's centre line (u along it, v to its left) the point's bearing off
 * the centre is atan2(|v|, u) in [0, pi], so no angle wraps: a slot centred on
 * +-pi treats both sides of the leader's tail alike. Inside the slot's bearings
 * the nearest point lies on the point's own ray (radial distance); outside
 * them on the radial edge on the point's side, since the distance to a point
 * on a circle grows with the angle between them. Every step is odd or even in
 * (z2, bearing), so the slot at -bearing gives exactly the mirrored distances.
 */
static float sector_distance(const flock_cost_params_t *p, float z1, float z2, float rho)
{
    const float half = 0.5f * p->slot_width_rad;
    const float cb = cosf(p->slot_bearing_rad);
    const float sb = sinf(p->slot_bearing_rad);
    const float u = cb * z1 + sb * z2;
    const float v = -sb * z1 + cb * z2;
    if (atan2f(fabsf(v), u) <= half) {
        return annulus_distance(p, rho);
    }
    if (v == 0.0f) { /* straight behind the centre: both edges, so that mirrored slots stay exact mirrors */
        const float d1 = edge_distance(p, p->slot_bearing_rad + half, z1, z2);
        const float d2 = edge_distance(p, p->slot_bearing_rad - half, z1, z2);
        return d1 < d2 ? d1 : d2;
    }
    return edge_distance(p, p->slot_bearing_rad + (v > 0.0f ? half : -half), z1, z2);
}

int flock_slot_distance(const flock_cost_params_t *params, float z1, float z2, float *d_m)
{
    float rho;
    int status;
    if (params == NULL || d_m == NULL) {
        return FLOCK_EINVAL;
    }
    status = flock_cost_params_validate(params);
    if (status != FLOCK_OK) {
        return status;
    }
    status = position_check(z1, z2);
    if (status != FLOCK_OK) {
        return status;
    }
    rho = sqrtf(z1 * z1 + z2 * z2);
    *d_m = flock_cost_has_slot(params) ? sector_distance(params, z1, z2, rho) : annulus_distance(params, rho);
    return FLOCK_OK;
}

int flock_cost(const flock_cost_params_t *params, const float z[FLOCK_DIMS], float *g, float *d_m,
               float *rho_m)
{
    float rho;
    float d;
    float heading_term;
    int status;
    if (params == NULL || z == NULL) {
        return FLOCK_EINVAL;
    }
    status = flock_cost_params_validate(params);
    if (status != FLOCK_OK) {
        return status;
    }
    if (!is_finite_f(z[FLOCK_Z1]) || !is_finite_f(z[FLOCK_Z2]) || !is_finite_f(z[FLOCK_Z3])) {
        return FLOCK_ENONFINITE;
    }
    if (fabsf(z[FLOCK_Z1]) > FLOCK_MAX_ABS_POSITION_M || fabsf(z[FLOCK_Z2]) > FLOCK_MAX_ABS_POSITION_M ||
        fabsf(z[FLOCK_Z3]) > FLOCK_PI_F) {
        return FLOCK_ERANGE;
    }
    rho = sqrtf(z[FLOCK_Z1] * z[FLOCK_Z1] + z[FLOCK_Z2] * z[FLOCK_Z2]);
    if (flock_cost_has_slot(params)) {
        d = sector_distance(params, z[FLOCK_Z1], z[FLOCK_Z2], rho);
    } else { /* eq. (5) as it always was: the paper's tables stay bit for bit */
        d = 0.0f;
        if (params->a_m - rho > d) {
            d = params->a_m - rho;
        }
        if (rho - params->b_m > d) {
            d = rho - params->b_m;
        }
    }
    heading_term = params->a_m * fabsf(z[FLOCK_Z3]) / (FLOCK_PI_F * (1.0f + params->beta_per_m * d));
    if (g != NULL) {
        *g = d > heading_term ? d : heading_term;
    }
    if (d_m != NULL) {
        *d_m = d;
    }
    if (rho_m != NULL) {
        *rho_m = rho;
    }
    return FLOCK_OK;
}

int flock_actions(const flock_grid_t *grid, uint32_t roll_index, int8_t offsets[3], uint32_t *count)
{
    uint32_t n = 0u;
    uint32_t roll_count;
    if (grid == NULL || offsets == NULL || count == NULL) {
        return FLOCK_EINVAL;
    }
    if (axis_validate(&grid->axis[FLOCK_Z4]) != FLOCK_OK) {
        return FLOCK_EGRID;
    }
    roll_count = grid->axis[FLOCK_Z4].count;
    if (roll_index >= roll_count) {
        return FLOCK_EINVAL;
    }
    offsets[n++] = 0;
    if (roll_index > 0u) {
        offsets[n++] = -1;
    }
    if (roll_index + 1u < roll_count) {
        offsets[n++] = 1;
    }
    *count = n;
    return FLOCK_OK;
}

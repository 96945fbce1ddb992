/* policy_fields.c - see flock/policy_fields.h. */
#include "flock/policy_fields.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LIMIT_COST FLOCK_PF_LIMIT_COST
#define LIMIT_POS FLOCK_PF_LIMIT_POS
#define LIMIT_NONNEG FLOCK_PF_LIMIT_NONNEG
#define LIMIT_MIN1 FLOCK_PF_LIMIT_MIN1
#define LIMIT_BOOL FLOCK_PF_LIMIT_BOOL
#define LIMIT_UPTO FLOCK_PF_LIMIT_UPTO
#define LIMIT_ANY FLOCK_PF_LIMIT_ANY
#define IN_TABLE_T 1
#define IN_TABLE_P 0
#define IN_TABLE_Z 1
#define ZERO_ABSENT_T 0
#define ZERO_ABSENT_P 0
#define ZERO_ABSENT_Z 1

#define DESCRIBE_(scope, group, name, type, unit, table_offset, limit, max, meaning)                  \
    {#name, unit, meaning, FLOCK_PF_##type, LIMIT_##limit, max, IN_TABLE_##scope, table_offset,           \
     offsetof(flock_policy_meta_t, FLOCK_PM_MEMBER(group, name)), ZERO_ABSENT_##scope},

const flock_pf_field_t flock_pf_fields[] = {FLOCK_POLICY_PARAMS(DESCRIBE_)};
const size_t flock_pf_field_count = sizeof flock_pf_fields / sizeof flock_pf_fields[0];

#undef DESCRIBE_

const flock_pf_field_t *flock_pf_field_find(const char *name)
{
    size_t i;
    for (i = 0; i < flock_pf_field_count; i++) {
        if (strcmp(flock_pf_fields[i].name, name) == 0) {
            return &flock_pf_fields[i];
        }
    }
    return NULL;
}

static const void *field_ptr(const flock_pf_field_t *f, const flock_policy_meta_t *m)
{
    return (const unsigned char *)m + f->offset;
}

int flock_pf_field_is_real(const flock_pf_field_t *f)
{
    return f->type == FLOCK_PF_F32 || f->type == FLOCK_PF_F64;
}

double flock_pf_field_real(const flock_pf_field_t *f, const flock_policy_meta_t *m)
{
    const void *p = field_ptr(f, m);
    switch (f->type) {
    case FLOCK_PF_F32: return (double)*(const float *)p;
    case FLOCK_PF_F64: return *(const double *)p;
    default: return (double)flock_pf_field_uint(f, m);
    }
}

uint64_t flock_pf_field_uint(const flock_pf_field_t *f, const flock_policy_meta_t *m)
{
    const void *p = field_ptr(f, m);
    switch (f->type) {
    case FLOCK_PF_U32: return *(const uint32_t *)p;
    case FLOCK_PF_U64:
    case FLOCK_PF_X64: return *(const uint64_t *)p;
    default: return 0;
    }
}

int flock_pf_field_equal(const flock_pf_field_t *f, const flock_policy_meta_t *a, const flock_policy_meta_t *b)
{
    const void *x = field_ptr(f, a), *y = field_ptr(f, b);
    switch (f->type) {
    case FLOCK_PF_F32: return *(const float *)x == *(const float *)y;
    case FLOCK_PF_F64: return *(const double *)x == *(const double *)y;
    default: return flock_pf_field_uint(f, a) == flock_pf_field_uint(f, b);
    }
}

/*
 * The fewest significant digits (%g) that read back as v; then, for |v| >= 1,
 * more digits where that avoids the exponent form (200, not 2e+02).
 */
static void format_shortest(double v, int is_f32, char *buf, size_t size)
{
    const int max = is_f32 ? 9 : 17;
    int prec;
    if (!isfinite(v)) {
        snprintf(buf, size, "%g", v);
        return;
    }
    for (prec = 1; prec < max; prec++) {
        snprintf(buf, size, "%.*g", prec, v);
        if (is_f32 ? strtof(buf, NULL) == (float)v : strtod(buf, NULL) == v) {
            break;
        }
    }
    snprintf(buf, size, "%.*g", prec, v);
    while (prec < max && fabs(v) >= 1.0 && strchr(buf, 'e') != NULL) {
        snprintf(buf, size, "%.*g", ++prec, v);
    }
}

void flock_pf_format_f32(float v, char *buf, size_t size)
{
    format_shortest((double)v, 1, buf, size);
}

void flock_pf_format_f64(double v, char *buf, size_t size)
{
    format_shortest(v, 0, buf, size);
}

void flock_pf_field_format(const flock_pf_field_t *f, const flock_policy_meta_t *m, char *buf, size_t size)
{
    const void *p = field_ptr(f, m);
    switch (f->type) {
    case FLOCK_PF_F32: flock_pf_format_f32(*(const float *)p, buf, size); break;
    case FLOCK_PF_F64: flock_pf_format_f64(*(const double *)p, buf, size); break;
    case FLOCK_PF_X64: snprintf(buf, size, "0x%016llx", (unsigned long long)flock_pf_field_uint(f, m)); break;
    default: snprintf(buf, size, "%llu", (unsigned long long)flock_pf_field_uint(f, m)); break;
    }
}

void flock_pf_field_limit_text(const flock_pf_field_t *f, char *buf, size_t size)
{
    switch (f->limit) {
    case FLOCK_PF_LIMIT_COST:
        snprintf(buf, size,
                 "0 <= a_m <= b_m <= %g, beta_per_m >= 0, 0 <= slot_width_rad <= 2 pi, |slot_bearing_rad| <= pi "
                 "(finite)",
                 (double)FLOCK_MAX_ABS_POSITION_M);
        break;
    case FLOCK_PF_LIMIT_POS: snprintf(buf, size, "in (0, %g]", f->max); break;
    case FLOCK_PF_LIMIT_NONNEG: snprintf(buf, size, "in [0, %g]", f->max); break;
    case FLOCK_PF_LIMIT_MIN1: snprintf(buf, size, ">= 1"); break;
    case FLOCK_PF_LIMIT_BOOL: snprintf(buf, size, "0 or 1"); break;
    case FLOCK_PF_LIMIT_UPTO: snprintf(buf, size, "an integer in [0, %g]", f->max); break;
    default: snprintf(buf, size, "any value"); break;
    }
}

/* 1 if the field's value is within its limit (COST fields: see flock_pf_meta_validate()). */
static int field_ok(const flock_pf_field_t *f, const flock_policy_meta_t *m)
{
    const double v = flock_pf_field_real(f, m);
    switch (f->limit) {
    case FLOCK_PF_LIMIT_POS: return v > 0.0 && v <= f->max; /* false for NaN */
    case FLOCK_PF_LIMIT_NONNEG: return v >= 0.0 && v <= f->max;
    case FLOCK_PF_LIMIT_MIN1: return flock_pf_field_uint(f, m) >= 1u;
    case FLOCK_PF_LIMIT_BOOL: return flock_pf_field_uint(f, m) <= 1u;
    case FLOCK_PF_LIMIT_UPTO: return (double)flock_pf_field_uint(f, m) <= f->max;
    default: return 1;
    }
}

int flock_pf_meta_validate(const flock_policy_meta_t *m, int policy_only_too, char *err, size_t err_size)
{
    char value[48], limit[160];
    size_t i;
    if (flock_grid_validate(&m->grid) != FLOCK_OK) {
        snprintf(err, err_size, "the grid is not valid (flock_grid_validate())");
        return -1;
    }
    for (i = 0; i < flock_pf_field_count; i++) {
        const flock_pf_field_t *f = &flock_pf_fields[i];
        if ((f->in_table || policy_only_too) && !field_ok(f, m)) {
            flock_pf_field_format(f, m, value, sizeof value);
            flock_pf_field_limit_text(f, limit, sizeof limit);
            snprintf(err, err_size, "%s = %s must be %s%s%s", f->name, value, limit, f->unit[0] ? " " : "",
                     f->unit);
            return -1;
        }
    }
    if (flock_cost_params_validate(&m->cost) != FLOCK_OK) {
        char a[32], b[32], beta[32];
        flock_cost_params_t annulus = m->cost;
        annulus.slot_bearing_rad = 0.0f;
        annulus.slot_width_rad = 0.0f;
        if (flock_cost_params_validate(&annulus) == FLOCK_OK) { /* the slot is what is wrong */
            flock_pf_format_f32(m->cost.slot_bearing_rad, a, sizeof a);
            flock_pf_format_f32(m->cost.slot_width_rad, b, sizeof b);
            snprintf(err, err_size,
                     "cost slot_bearing_rad = %s, slot_width_rad = %s: need 0 <= slot_width_rad <= 2 pi and "
                     "|slot_bearing_rad| <= pi (finite)",
                     a, b);
            return -1;
        }
        flock_pf_format_f32(m->cost.a_m, a, sizeof a);
        flock_pf_format_f32(m->cost.b_m, b, sizeof b);
        flock_pf_format_f32(m->cost.beta_per_m, beta, sizeof beta);
        flock_pf_field_limit_text(flock_pf_field_find("a_m"), limit, sizeof limit);
        snprintf(err, err_size, "cost a_m = %s, b_m = %s, beta_per_m = %s: need %s", a, b, beta, limit);
        return -1;
    }
    return 0;
}

void flock_pf_meta_from_table(flock_policy_meta_t *m, const flock_table_t *t)
{
    memset(m, 0, sizeof *m);
    m->grid = t->grid;
#define COPY_(scope, group, name, ...) FLOCK_PM_IF_TABLE(scope, m->FLOCK_PM_MEMBER(group, name) = t->FLOCK_PM_MEMBER(group, name);)
    FLOCK_POLICY_PARAMS(COPY_)
#undef COPY_
}

int flock_pf_axis_equal(const flock_axis_t *a, const flock_axis_t *b)
{
    return a->first == b->first && a->step == b->step && a->count == b->count && a->wraps == b->wraps;
}

int flock_pf_grid_first_difference(const flock_grid_t *a, const flock_grid_t *b)
{
    int i;
    for (i = 0; i < FLOCK_DIMS; i++) {
        if (!flock_pf_axis_equal(&a->axis[i], &b->axis[i])) {
            return i;
        }
    }
    return -1;
}

void flock_pf_axis_format(const flock_grid_t *g, int i, char *buf, size_t size)
{
    char first[32], step[32];
    flock_pf_format_f32(g->axis[i].first, first, sizeof first);
    flock_pf_format_f32(g->axis[i].step, step, sizeof step);
    snprintf(buf, size, "first %s step %s count %lu wraps %lu", first, step, (unsigned long)g->axis[i].count,
             (unsigned long)g->axis[i].wraps);
}

/*
 * policy_fields.h - the metadata fields of flock/policy_meta.h as data: one
 * descriptor per field (name, type, unit, limit, where it lives), and what
 * is done with every field alike: print it, compare it, check it.
 *
 * Printing: a float32 or float64 is written with the fewest significant
 * digits (%g) that read back as exactly the same float32 or float64 (more
 * where that avoids an exponent: 200, not 2e+02), so two values that differ
 * never print alike and equal ones print alike (9.81, not 9.8100000000000005);
 * integers in decimal, X64 fields as 0x%016llx. The grid's first and step
 * (float32) are printed the same way.
 *
 * No HDF5 here (the table writer uses it without); the policy.h5 reader and
 * writer are in flock/policy_files.h.
 *
 * Example:
 *   size_t i;
 *   char x[40], y[40];
 *   for (i = 0; i < flock_pf_field_count; i++) {
 *       const flock_pf_field_t *f = &flock_pf_fields[i];
 *       if (f->in_table && !flock_pf_field_equal(f, &a, &b)) {
 *           flock_pf_field_format(f, &a, x, sizeof x);
 *           flock_pf_field_format(f, &b, y, sizeof y);
 *           printf("%s: %s vs %s\n", f->name, x, y);
 *       }
 *   }
 */
#ifndef FLOCK_POLICY_FIELDS_H
#define FLOCK_POLICY_FIELDS_H

#include <stddef.h>
#include <stdint.h>

#include "flock/policy_meta.h"
#include "flock/table.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum flock_pf_type {
    FLOCK_PF_F32,
    FLOCK_PF_F64,
    FLOCK_PF_U32,
    FLOCK_PF_U64,
    FLOCK_PF_X64 /* uint64 shown in hex */
} flock_pf_type_t;

typedef enum flock_pf_limit {
    FLOCK_PF_LIMIT_ANY,
    FLOCK_PF_LIMIT_COST, /* flock_cost_params_validate() */
    FLOCK_PF_LIMIT_POS,  /* (0, max] */
    FLOCK_PF_LIMIT_NONNEG, /* [0, max] */
    FLOCK_PF_LIMIT_MIN1, /* >= 1 */
    FLOCK_PF_LIMIT_BOOL, /* 0 or 1 */
    FLOCK_PF_LIMIT_UPTO  /* an integer in [0, max] */
} flock_pf_limit_t;

typedef struct flock_pf_field {
    const char *name;      /* /params attribute, struct member, JSON key */
    const char *unit;      /* "" for counts */
    const char *meaning;
    flock_pf_type_t type;
    flock_pf_limit_t limit;
    double max;            /* for POS, NONNEG and UPTO */
    int in_table;          /* 1: the table header carries it (scope T, Z); 0: policy.h5 only */
    uint32_t table_offset; /* FLOCK_TBL_OFF_*, if in_table */
    size_t offset;         /* offsetof(flock_policy_meta_t, member) */
    int zero_absent;       /* 1 (scope Z): policy.h5 holds it only when not 0; absent reads 0 */
} flock_pf_field_t;

/* Every field of FLOCK_POLICY_PARAMS, in its order. */
extern const flock_pf_field_t flock_pf_fields[];
extern const size_t flock_pf_field_count;

/* The descriptor of a field by name, or NULL. */
const flock_pf_field_t *flock_pf_field_find(const char *name);

/* The field's value: as a double (F32, F64) or as a uint64 (U32, U64, X64). */
double flock_pf_field_real(const flock_pf_field_t *f, const flock_policy_meta_t *m);
uint64_t flock_pf_field_uint(const flock_pf_field_t *f, const flock_policy_meta_t *m);
int flock_pf_field_is_real(const flock_pf_field_t *f);

/* 1 if the field has the same value in a and b (== on the values, as C compares them). */
int flock_pf_field_equal(const flock_pf_field_t *f, const flock_policy_meta_t *a, const flock_policy_meta_t *b);

/* Writes the field's value (format above) into buf. */
void flock_pf_field_format(const flock_pf_field_t *f, const flock_policy_meta_t *m, char *buf, size_t size);

/* The limit as text: "in (0, 200]", ">= 1", "0 or 1", "0 <= a_m <= b_m <= 1e+06, ...", "any value". */
void flock_pf_field_limit_text(const flock_pf_field_t *f, char *buf, size_t size);

/* v in that format. */
void flock_pf_format_f32(float v, char *buf, size_t size);
void flock_pf_format_f64(double v, char *buf, size_t size);

/*
 * Checks the grid (flock_grid_validate()) and every field against its limit
 * (fields of scope P only with policy_only_too). Returns 0, or -1 with a
 * message naming the first bad field in err ("airspeed_mean_mps = 250 must
 * be in (0, 200] m/s").
 */
int flock_pf_meta_validate(const flock_policy_meta_t *m, int policy_only_too, char *err, size_t err_size);

/* The metadata of an opened table (fields of scope P are 0). */
void flock_pf_meta_from_table(flock_policy_meta_t *m, const flock_table_t *t);

/* 1 if two axes are equal (first, step, count and wraps). */
int flock_pf_axis_equal(const flock_axis_t *a, const flock_axis_t *b);
/* The first axis on which two grids differ, or -1. */
int flock_pf_grid_first_difference(const flock_grid_t *a, const flock_grid_t *b);

/* "first -200 step 20 count 21 wraps 0" for axis i. */
void flock_pf_axis_format(const flock_grid_t *g, int i, char *buf, size_t size);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_POLICY_FIELDS_H */

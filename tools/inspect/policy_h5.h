/*
 * policy_h5.h - reading the generator's policy.h5 (grid, parameters, F0) for
 * `verify --against`, and writing flock-inspect's HDF5 exports.
 *
 * policy.h5 layout (docs/policy-h5.md): root attributes format =
 * "flock-policy", format_version = 1; /grid attributes first, step
 * (float32[6], SI), count, wraps (uint32[6]); /params attributes a_m, b_m,
 * beta_per_m (float32), airspeed_mean_mps, airspeed_sigma_mps, step_s,
 * gravity_mps2 (float64), horizon_k, samples_np (uint32), seed, config_hash
 * (uint64); dataset /F0 int8 [n6, n5, n4, n3, n2, n1] (z1 fastest).
 * The reader also accepts flock-inspect's own whole-table export
 * (format = "flock-table-export"), which has the same layout without V0.
 */
#ifndef FLOCK_INSPECT_POLICY_H5_H
#define FLOCK_INSPECT_POLICY_H5_H

#include <stddef.h>
#include <stdint.h>

#include "flock/model.h"
#include "flock/table.h"

typedef struct flock_policy_h5 {
    int64_t file;    /* hid_t */
    int64_t f0;      /* hid_t of /F0 */
    char format[64];
    uint32_t format_version;
    flock_grid_t grid;
    flock_cost_params_t cost;
    double airspeed_mean_mps, airspeed_sigma_mps, step_s, gravity_mps2;
    uint32_t horizon_k, samples_np;
    uint64_t seed, config_hash;
    uint32_t slice_states; /* n1 * n2 */
    uint32_t slice_count;  /* n3 * n4 * n5 * n6 */
} flock_policy_h5_t;

/* Opens path and reads its header. Returns 0, or -1 with a message in err. */
int flock_policy_h5_open(flock_policy_h5_t *p, const char *path, char *err, size_t err_size);
/* Reads F0 of slice s into out[slice_states]. Returns 0, or -1 with a message. */
int flock_policy_h5_read_slice(flock_policy_h5_t *p, uint32_t s, int8_t *out, char *err, size_t err_size);
void flock_policy_h5_close(flock_policy_h5_t *p);

/*
 * Writes the whole table t to path in the policy.h5 layout (format
 * "flock-table-export": /grid, /params, /F0 chunked one slice per chunk,
 * deflate). Returns 0, or -1 with a message (a partial file is removed).
 */
int flock_export_table_h5(const flock_table_t *t, const char *path, const char *source, char *err,
                          size_t err_size);

/*
 * Writes one (z1, z2) slice: root attributes format = "flock-slice-export",
 * slice, z3_rad..z6_rad (the grid values), /grid and /params as above,
 * dataset /slice int8 [n2, n1], /z1_m float32[n1], /z2_m float32[n2],
 * /roll_cmd_rad float32 [n2, n1]. Returns 0, or -1 with a message.
 */
int flock_export_slice_h5(const flock_table_t *t, uint32_t slice, const int8_t *actions, const char *path,
                          const char *source, char *err, size_t err_size);

#endif /* FLOCK_INSPECT_POLICY_H5_H */

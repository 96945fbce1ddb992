/*
 * hdf5_export.h - flock-inspect's HDF5 exports of a table, written with the
 * policy.h5 writer of policy-files/ (flock/policy_files.h; layout
 * docs/policy-h5.md, exports in docs/inspect.md). Reading a policy.h5 for
 * `verify --against` is that library's part too (flock_pf_open()).
 */
#ifndef FLOCK_INSPECT_HDF5_EXPORT_H
#define FLOCK_INSPECT_HDF5_EXPORT_H

#include <stddef.h>
#include <stdint.h>

#include "flock/model.h"
#include "flock/table.h"

/*
 * Writes the whole table t to path in the policy.h5 layout (format
 * "flock-table-export": /grid, /params, /F0 chunked one slice per chunk,
 * deflate). Returns 0, or -1 with a message (nothing is left at path).
 */
int inspect_export_table_h5(const flock_table_t *t, const char *path, const char *source, char *err,
                          size_t err_size);

/*
 * Writes one (z1, z2) slice: root attributes format = "flock-slice-export",
 * slice, z3_rad..z6_rad (the grid values), /grid and /params as above,
 * dataset /slice int8 [n2, n1], /z1_m float32[n1], /z2_m float32[n2],
 * /roll_cmd_rad float32 [n2, n1]. Returns 0, or -1 with a message.
 */
int inspect_export_slice_h5(const flock_table_t *t, uint32_t slice, const int8_t *actions, const char *path,
                          const char *source, char *err, size_t err_size);

#endif /* FLOCK_INSPECT_HDF5_EXPORT_H */

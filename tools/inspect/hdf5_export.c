/*
 * hdf5_export.c - HDF5 exports of a table (see hdf5_export.h), through the
 * policy.h5 writer of policy-files/.
 */
#include "hdf5_export.h"

#include <stdio.h>
#include <stdlib.h>

#include "flock/policy_files.h"
#include "inspect.h"

/* Creates path with the root attributes, /grid and /params of table t. */
static int create_with_header(flock_pf_writer_t **w, const flock_table_t *t, const char *path, const char *format,
                              const char *source, char *err, size_t err_size)
{
    flock_policy_meta_t m;
    flock_pf_meta_from_table(&m, t);
    if (flock_pf_create(w, path, format, source, err, err_size) != 0) {
        return -1;
    }
    if (flock_pf_write_grid(*w, &t->grid, err, err_size) != 0 ||
        flock_pf_write_params(*w, &m, NULL, err, err_size) != 0) {
        flock_pf_abort(*w);
        *w = NULL;
        return -1;
    }
    return 0;
}

int inspect_export_table_h5(const flock_table_t *t, const char *path, const char *source, char *err,
                          size_t err_size)
{
    flock_pf_writer_t *w;
    flock_pf_dataset_t d;
    unsigned char *chunk = NULL;
    int8_t *buf = NULL;
    uint32_t s;
    size_t len;
    int ok = 0;

    if (create_with_header(&w, t, path, FLOCK_PF_FORMAT_TABLE_EXPORT, source, err, err_size) != 0) {
        return -1;
    }
    if (flock_pf_dataset_create(w, &d, "F0", &t->grid, FLOCK_PF_INT8, 6, err, err_size) != 0) {
        flock_pf_abort(w);
        return -1;
    }
    buf = malloc(t->slice_states);
    chunk = malloc(flock_pf_chunk_bound(&d));
    if (buf == NULL || chunk == NULL) {
        snprintf(err, err_size, "%s: out of memory", path);
        goto done;
    }
    for (s = 0; s < t->slice_count; s++) {
        if (inspect_slice_decode(t, s, buf) != FLOCK_OK) {
            snprintf(err, err_size, "cannot decode slice %lu", (unsigned long)s);
            goto done;
        }
        if (flock_pf_chunk_encode(&d, buf, chunk, &len) != 0) {
            snprintf(err, err_size, "%s: zlib: compression failed for /F0", path);
            goto done;
        }
        if (flock_pf_dataset_write_chunk(w, &d, s, chunk, len, err, err_size) != 0) {
            goto done;
        }
    }
    ok = 1;
done:
    free(buf);
    free(chunk);
    flock_pf_dataset_close(&d);
    if (!ok) {
        flock_pf_abort(w);
        return -1;
    }
    return flock_pf_commit(w, err, err_size);
}

int inspect_export_slice_h5(const flock_table_t *t, uint32_t slice, const int8_t *actions, const char *path,
                          const char *source, char *err, size_t err_size)
{
    static const char *const zname[4] = {"z3_rad", "z4_rad", "z5_rad", "z6_rad"};
    const uint32_t n1 = t->grid.axis[0].count, n2 = t->grid.axis[1].count;
    const uint32_t d2[2] = {n2, n1};
    float *z1 = NULL, *z2 = NULL, *cmd = NULL;
    uint32_t idx[FLOCK_DIMS], i, j;
    flock_pf_writer_t *w;
    int ok = 0;

    z1 = malloc(n1 * sizeof *z1);
    z2 = malloc(n2 * sizeof *z2);
    cmd = malloc((size_t)n1 * n2 * sizeof *cmd);
    if (z1 == NULL || z2 == NULL || cmd == NULL) {
        snprintf(err, err_size, "out of memory");
        goto done;
    }
    inspect_slice_indices(&t->grid, slice, idx);
    for (i = 0; i < n1; i++) z1[i] = (float)inspect_axis_value(&t->grid, 0, i);
    for (j = 0; j < n2; j++) z2[j] = (float)inspect_axis_value(&t->grid, 1, j);
    for (i = 0; i < n1 * n2; i++) {
        double c = 0.0;
        if (inspect_action_command(&t->grid, idx[3], actions[i], &c) != 0) {
            c = 0.0; /* cannot happen in a table that opened */
        }
        cmd[i] = (float)c;
    }
    if (create_with_header(&w, t, path, FLOCK_PF_FORMAT_SLICE_EXPORT, source, err, err_size) != 0) {
        goto done;
    }
    ok = flock_pf_write_root_u32(w, "slice", slice, err, err_size) == 0;
    for (i = 0; ok && i < 4; i++) {
        ok = flock_pf_write_root_f32(w, zname[i], (float)inspect_axis_value(&t->grid, (int)i + 2, idx[i + 2]), err,
                                     err_size) == 0;
    }
    ok = ok && flock_pf_write_array(w, "slice", FLOCK_PF_INT8, 2, d2, actions, err, err_size) == 0;
    ok = ok && flock_pf_write_array(w, "roll_cmd_rad", FLOCK_PF_FLOAT32, 2, d2, cmd, err, err_size) == 0;
    ok = ok && flock_pf_write_array(w, "z1_m", FLOCK_PF_FLOAT32, 1, &n1, z1, err, err_size) == 0;
    ok = ok && flock_pf_write_array(w, "z2_m", FLOCK_PF_FLOAT32, 1, &n2, z2, err, err_size) == 0;
    if (ok) {
        ok = flock_pf_commit(w, err, err_size) == 0;
    } else {
        flock_pf_abort(w);
    }
done:
    free(z1);
    free(z2);
    free(cmd);
    return ok ? 0 : -1;
}

/*
 * policy_h5.c - policy.h5 reader and HDF5 export writer (see policy_h5.h).
 */
#include "policy_h5.h"

#include <hdf5.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "inspect.h"

static void quiet_hdf5(void)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

/* Reads a numeric attribute of n elements converted to mem_type. */
static int read_attr(hid_t obj, const char *name, hid_t mem_type, size_t n, void *out)
{
    hid_t a, space;
    hssize_t count;
    herr_t st;
    if (H5Aexists(obj, name) <= 0) {
        return -1;
    }
    a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) {
        return -1;
    }
    space = H5Aget_space(a);
    count = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
    if (space >= 0) {
        H5Sclose(space);
    }
    if (count != (hssize_t)n) {
        H5Aclose(a);
        return -1;
    }
    st = H5Aread(a, mem_type, out);
    H5Aclose(a);
    return st < 0 ? -1 : 0;
}

/* Reads a string attribute (fixed or variable length) into buf. */
static int read_string_attr(hid_t obj, const char *name, char *buf, size_t size)
{
    hid_t a, type, mem;
    int rc = -1;
    if (H5Aexists(obj, name) <= 0) {
        return -1;
    }
    a = H5Aopen(obj, name, H5P_DEFAULT);
    if (a < 0) {
        return -1;
    }
    type = H5Aget_type(a);
    if (type >= 0 && H5Tget_class(type) == H5T_STRING) {
        if (H5Tis_variable_str(type) > 0) {
            char *s = NULL;
            mem = H5Tcopy(H5T_C_S1);
            H5Tset_size(mem, H5T_VARIABLE);
            H5Tset_cset(mem, H5Tget_cset(type)); /* HDF5 does not convert ASCII <-> UTF-8 */
            if (H5Aread(a, mem, &s) >= 0 && s != NULL) {
                snprintf(buf, size, "%s", s);
                H5free_memory(s);
                rc = 0;
            }
            H5Tclose(mem);
        } else {
            size_t n = H5Tget_size(type);
            char *tmp = calloc(n + 1, 1);
            if (tmp != NULL) {
                mem = H5Tcopy(H5T_C_S1);
                H5Tset_size(mem, n + 1);
                H5Tset_strpad(mem, H5T_STR_NULLTERM);
                H5Tset_cset(mem, H5Tget_cset(type));
                if (H5Aread(a, mem, tmp) >= 0) {
                    snprintf(buf, size, "%s", tmp);
                    rc = 0;
                }
                H5Tclose(mem);
                free(tmp);
            }
        }
    }
    if (type >= 0) {
        H5Tclose(type);
    }
    H5Aclose(a);
    return rc;
}

int flock_policy_h5_open(flock_policy_h5_t *p, const char *path, char *err, size_t err_size)
{
    hid_t grid = -1, params = -1, space = -1;
    float first[FLOCK_DIMS], step[FLOCK_DIMS];
    uint32_t count[FLOCK_DIMS], wraps[FLOCK_DIMS], n;
    hsize_t dims[FLOCK_DIMS];
    const char *missing = NULL;
    int i;

    memset(p, 0, sizeof *p);
    p->file = -1;
    p->f0 = -1;
    quiet_hdf5();
    if (H5Fis_hdf5(path) <= 0) {
        snprintf(err, err_size, "%s: not a readable HDF5 file", path);
        return -1;
    }
    p->file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (p->file < 0) {
        snprintf(err, err_size, "%s: cannot open the HDF5 file", path);
        return -1;
    }
    if (read_string_attr(p->file, "format", p->format, sizeof p->format) != 0 ||
        (strcmp(p->format, "flock-policy") != 0 && strcmp(p->format, "flock-table-export") != 0)) {
        snprintf(err, err_size, "%s: not a flock policy file (root attribute format is not \"flock-policy\")", path);
        goto fail;
    }
    if (read_attr(p->file, "format_version", H5T_NATIVE_UINT32, 1, &p->format_version) != 0 ||
        p->format_version != 1u) {
        snprintf(err, err_size, "%s: unsupported policy format_version (this flock-inspect reads 1)", path);
        goto fail;
    }
    grid = H5Gopen2(p->file, "/grid", H5P_DEFAULT);
    params = H5Gopen2(p->file, "/params", H5P_DEFAULT);
    if (grid < 0 || params < 0) {
        snprintf(err, err_size, "%s: group /grid or /params missing", path);
        goto fail;
    }
    if (read_attr(grid, "first", H5T_NATIVE_FLOAT, FLOCK_DIMS, first) != 0) missing = "/grid first";
    else if (read_attr(grid, "step", H5T_NATIVE_FLOAT, FLOCK_DIMS, step) != 0) missing = "/grid step";
    else if (read_attr(grid, "count", H5T_NATIVE_UINT32, FLOCK_DIMS, count) != 0) missing = "/grid count";
    else if (read_attr(grid, "wraps", H5T_NATIVE_UINT32, FLOCK_DIMS, wraps) != 0) missing = "/grid wraps";
    else if (read_attr(params, "a_m", H5T_NATIVE_FLOAT, 1, &p->cost.a_m) != 0) missing = "/params a_m";
    else if (read_attr(params, "b_m", H5T_NATIVE_FLOAT, 1, &p->cost.b_m) != 0) missing = "/params b_m";
    else if (read_attr(params, "beta_per_m", H5T_NATIVE_FLOAT, 1, &p->cost.beta_per_m) != 0) missing = "/params beta_per_m";
    else if (read_attr(params, "airspeed_mean_mps", H5T_NATIVE_DOUBLE, 1, &p->airspeed_mean_mps) != 0) missing = "/params airspeed_mean_mps";
    else if (read_attr(params, "airspeed_sigma_mps", H5T_NATIVE_DOUBLE, 1, &p->airspeed_sigma_mps) != 0) missing = "/params airspeed_sigma_mps";
    else if (read_attr(params, "step_s", H5T_NATIVE_DOUBLE, 1, &p->step_s) != 0) missing = "/params step_s";
    else if (read_attr(params, "gravity_mps2", H5T_NATIVE_DOUBLE, 1, &p->gravity_mps2) != 0) missing = "/params gravity_mps2";
    else if (read_attr(params, "horizon_k", H5T_NATIVE_UINT32, 1, &p->horizon_k) != 0) missing = "/params horizon_k";
    else if (read_attr(params, "samples_np", H5T_NATIVE_UINT32, 1, &p->samples_np) != 0) missing = "/params samples_np";
    else if (read_attr(params, "seed", H5T_NATIVE_UINT64, 1, &p->seed) != 0) missing = "/params seed";
    else if (read_attr(params, "config_hash", H5T_NATIVE_UINT64, 1, &p->config_hash) != 0) missing = "/params config_hash";
    if (missing != NULL) {
        snprintf(err, err_size, "%s: attribute %s missing or of the wrong size", path, missing);
        goto fail;
    }
    for (i = 0; i < FLOCK_DIMS; i++) {
        p->grid.axis[i].first = first[i];
        p->grid.axis[i].step = step[i];
        p->grid.axis[i].count = count[i];
        p->grid.axis[i].wraps = wraps[i];
    }
    if (flock_grid_validate(&p->grid) != FLOCK_OK || flock_grid_size(&p->grid, &n) != FLOCK_OK) {
        snprintf(err, err_size, "%s: the grid in /grid is invalid", path);
        goto fail;
    }
    p->f0 = H5Dopen2(p->file, "/F0", H5P_DEFAULT);
    if (p->f0 < 0) {
        snprintf(err, err_size, "%s: dataset /F0 missing", path);
        goto fail;
    }
    space = H5Dget_space(p->f0);
    if (space < 0 || H5Sget_simple_extent_ndims(space) != FLOCK_DIMS ||
        H5Sget_simple_extent_dims(space, dims, NULL) != FLOCK_DIMS) {
        snprintf(err, err_size, "%s: /F0 is not a 6-dimensional dataset", path);
        goto fail;
    }
    for (i = 0; i < FLOCK_DIMS; i++) {
        if (dims[FLOCK_DIMS - 1 - i] != count[i]) {
            snprintf(err, err_size, "%s: /F0 has shape that does not match /grid count (axis z%d: %llu vs %lu)",
                     path, i + 1, (unsigned long long)dims[FLOCK_DIMS - 1 - i], (unsigned long)count[i]);
            goto fail;
        }
    }
    H5Sclose(space);
    H5Gclose(grid);
    H5Gclose(params);
    p->slice_states = count[0] * count[1];
    p->slice_count = n / p->slice_states;
    return 0;
fail:
    if (space >= 0) H5Sclose(space);
    if (grid >= 0) H5Gclose(grid);
    if (params >= 0) H5Gclose(params);
    flock_policy_h5_close(p);
    return -1;
}

int flock_policy_h5_read_slice(flock_policy_h5_t *p, uint32_t s, int8_t *out, char *err, size_t err_size)
{
    hsize_t start[FLOCK_DIMS], cnt[FLOCK_DIMS];
    hsize_t mdims[1];
    hid_t fspace, mspace;
    uint32_t idx[FLOCK_DIMS];
    herr_t st;
    int i;
    flock_slice_indices(&p->grid, s, idx);
    for (i = 0; i < FLOCK_DIMS; i++) {
        start[FLOCK_DIMS - 1 - i] = i < 2 ? 0 : idx[i];
        cnt[FLOCK_DIMS - 1 - i] = i < 2 ? p->grid.axis[i].count : 1;
    }
    fspace = H5Dget_space(p->f0);
    mdims[0] = p->slice_states;
    mspace = H5Screate_simple(1, mdims, NULL);
    st = -1;
    if (fspace >= 0 && mspace >= 0 &&
        H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, NULL, cnt, NULL) >= 0) {
        st = H5Dread(p->f0, H5T_NATIVE_INT8, mspace, fspace, H5P_DEFAULT, out);
    }
    if (fspace >= 0) H5Sclose(fspace);
    if (mspace >= 0) H5Sclose(mspace);
    if (st < 0) {
        snprintf(err, err_size, "cannot read slice %lu of /F0 (damaged HDF5 file?)", (unsigned long)s);
        return -1;
    }
    return 0;
}

void flock_policy_h5_close(flock_policy_h5_t *p)
{
    if (p->f0 >= 0) H5Dclose(p->f0);
    if (p->file >= 0) H5Fclose(p->file);
    p->f0 = -1;
    p->file = -1;
}

/* ---- writing ---- */

static int write_attr(hid_t obj, const char *name, hid_t file_type, hid_t mem_type, size_t n, const void *v)
{
    hsize_t d[1];
    hid_t space, a;
    herr_t st;
    d[0] = n;
    space = n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, d, NULL);
    if (space < 0) return -1;
    a = H5Acreate2(obj, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Sclose(space);
    if (a < 0) return -1;
    st = H5Awrite(a, mem_type, v);
    H5Aclose(a);
    return st < 0 ? -1 : 0;
}

static int write_string_attr(hid_t obj, const char *name, const char *v)
{
    hid_t type = H5Tcopy(H5T_C_S1), space, a;
    herr_t st;
    H5Tset_size(type, strlen(v) + 1);
    H5Tset_strpad(type, H5T_STR_NULLTERM);
    space = H5Screate(H5S_SCALAR);
    a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    st = a >= 0 ? H5Awrite(a, type, v) : -1;
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    H5Tclose(type);
    return st < 0 ? -1 : 0;
}

/* Root attributes, /grid and /params, as in policy.h5. */
static int write_header(hid_t file, const flock_table_t *t, const char *format, const char *source)
{
    float first[FLOCK_DIMS], step[FLOCK_DIMS];
    uint32_t count[FLOCK_DIMS], wraps[FLOCK_DIMS];
    const uint32_t one = 1u;
    hid_t g, p;
    int i, rc = 0;
    for (i = 0; i < FLOCK_DIMS; i++) {
        first[i] = t->grid.axis[i].first;
        step[i] = t->grid.axis[i].step;
        count[i] = t->grid.axis[i].count;
        wraps[i] = t->grid.axis[i].wraps;
    }
    rc |= write_string_attr(file, "format", format);
    rc |= write_attr(file, "format_version", H5T_STD_U32LE, H5T_NATIVE_UINT32, 1, &one);
    rc |= write_string_attr(file, "flock_version", FLOCK_VERSION_STRING);
    rc |= write_string_attr(file, "source", source);
    g = H5Gcreate2(file, "/grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) return -1;
    rc |= write_attr(g, "first", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, FLOCK_DIMS, first);
    rc |= write_attr(g, "step", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, FLOCK_DIMS, step);
    rc |= write_attr(g, "count", H5T_STD_U32LE, H5T_NATIVE_UINT32, FLOCK_DIMS, count);
    rc |= write_attr(g, "wraps", H5T_STD_U32LE, H5T_NATIVE_UINT32, FLOCK_DIMS, wraps);
    rc |= write_string_attr(g, "units", "m,m,rad,rad,rad,rad");
    rc |= write_string_attr(g, "axes", "z1,z2,z3,z4,z5,z6");
    H5Gclose(g);
    p = H5Gcreate2(file, "/params", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (p < 0) return -1;
    rc |= write_attr(p, "a_m", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, &t->cost.a_m);
    rc |= write_attr(p, "b_m", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, &t->cost.b_m);
    rc |= write_attr(p, "beta_per_m", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, &t->cost.beta_per_m);
    rc |= write_attr(p, "airspeed_mean_mps", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &t->airspeed_mean_mps);
    rc |= write_attr(p, "airspeed_sigma_mps", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &t->airspeed_sigma_mps);
    rc |= write_attr(p, "step_s", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &t->step_s);
    rc |= write_attr(p, "gravity_mps2", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &t->gravity_mps2);
    rc |= write_attr(p, "horizon_k", H5T_STD_U32LE, H5T_NATIVE_UINT32, 1, &t->horizon_k);
    rc |= write_attr(p, "samples_np", H5T_STD_U32LE, H5T_NATIVE_UINT32, 1, &t->samples_np);
    rc |= write_attr(p, "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, 1, &t->seed);
    rc |= write_attr(p, "config_hash", H5T_STD_U64LE, H5T_NATIVE_UINT64, 1, &t->config_hash);
    H5Gclose(p);
    return rc != 0 ? -1 : 0;
}

static hid_t create_file(const char *path, char *err, size_t err_size)
{
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE), file;
    quiet_hdf5();
    H5Pset_obj_track_times(fcpl, 0);
    file = H5Fcreate(path, H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
    H5Pclose(fcpl);
    if (file < 0) {
        snprintf(err, err_size, "cannot create %s", path);
    }
    return file;
}

int flock_export_table_h5(const flock_table_t *t, const char *path, const char *source, char *err,
                          size_t err_size)
{
    hsize_t dims[FLOCK_DIMS], chunk[FLOCK_DIMS], start[FLOCK_DIMS], cnt[FLOCK_DIMS], mdims[1];
    hid_t file, space = -1, dcpl = -1, ds = -1, mspace = -1;
    int8_t *buf = NULL;
    uint32_t s, idx[FLOCK_DIMS];
    int i, ok = 0;

    file = create_file(path, err, err_size);
    if (file < 0) return -1;
    if (write_header(file, t, "flock-table-export", source) != 0) {
        snprintf(err, err_size, "cannot write the header of %s", path);
        goto done;
    }
    for (i = 0; i < FLOCK_DIMS; i++) {
        dims[FLOCK_DIMS - 1 - i] = t->grid.axis[i].count;
        chunk[FLOCK_DIMS - 1 - i] = i < 2 ? t->grid.axis[i].count : 1;
    }
    space = H5Screate_simple(FLOCK_DIMS, dims, NULL);
    dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, FLOCK_DIMS, chunk);
    H5Pset_deflate(dcpl, 6);
    H5Pset_obj_track_times(dcpl, 0);
    ds = H5Dcreate2(file, "/F0", H5T_STD_I8LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    mdims[0] = t->slice_states;
    mspace = H5Screate_simple(1, mdims, NULL);
    buf = malloc(t->slice_states);
    if (ds < 0 || mspace < 0 || buf == NULL) {
        snprintf(err, err_size, "cannot create /F0 in %s", path);
        goto done;
    }
    for (s = 0; s < t->slice_count; s++) {
        if (flock_slice_decode(t, s, buf) != FLOCK_OK) {
            snprintf(err, err_size, "cannot decode slice %lu", (unsigned long)s);
            goto done;
        }
        flock_slice_indices(&t->grid, s, idx);
        for (i = 0; i < FLOCK_DIMS; i++) {
            start[FLOCK_DIMS - 1 - i] = i < 2 ? 0 : idx[i];
            cnt[FLOCK_DIMS - 1 - i] = chunk[FLOCK_DIMS - 1 - i];
        }
        if (H5Sselect_hyperslab(space, H5S_SELECT_SET, start, NULL, cnt, NULL) < 0 ||
            H5Dwrite(ds, H5T_NATIVE_INT8, mspace, space, H5P_DEFAULT, buf) < 0) {
            snprintf(err, err_size, "cannot write /F0 of %s (disk full?)", path);
            goto done;
        }
    }
    ok = 1;
done:
    free(buf);
    if (mspace >= 0) H5Sclose(mspace);
    if (ds >= 0) H5Dclose(ds);
    if (dcpl >= 0) H5Pclose(dcpl);
    if (space >= 0) H5Sclose(space);
    if (H5Fclose(file) < 0 && ok) {
        snprintf(err, err_size, "cannot finish writing %s", path);
        ok = 0;
    }
    if (!ok) {
        flock_remove_partial(path);
        return -1;
    }
    return 0;
}

static int write_dataset(hid_t file, const char *name, hid_t file_type, hid_t mem_type, int rank,
                         const hsize_t *dims, const void *data)
{
    hid_t space = H5Screate_simple(rank, dims, NULL), ds;
    herr_t st = -1;
    if (space < 0) return -1;
    ds = H5Dcreate2(file, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (ds >= 0) {
        st = H5Dwrite(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
        H5Dclose(ds);
    }
    H5Sclose(space);
    return st < 0 ? -1 : 0;
}

int flock_export_slice_h5(const flock_table_t *t, uint32_t slice, const int8_t *actions, const char *path,
                          const char *source, char *err, size_t err_size)
{
    const uint32_t n1 = t->grid.axis[0].count, n2 = t->grid.axis[1].count;
    hsize_t d2[2], d1[1];
    float *z1 = NULL, *z2 = NULL, *cmd = NULL, zv[4];
    uint32_t idx[FLOCK_DIMS], i, j;
    hid_t file;
    int rc = 0, ok = 0;

    file = create_file(path, err, err_size);
    if (file < 0) return -1;
    z1 = malloc(n1 * sizeof *z1);
    z2 = malloc(n2 * sizeof *z2);
    cmd = malloc((size_t)n1 * n2 * sizeof *cmd);
    if (z1 == NULL || z2 == NULL || cmd == NULL) {
        snprintf(err, err_size, "out of memory");
        goto done;
    }
    flock_slice_indices(&t->grid, slice, idx);
    for (i = 0; i < n1; i++) z1[i] = (float)flock_axis_value(&t->grid, 0, i);
    for (j = 0; j < n2; j++) z2[j] = (float)flock_axis_value(&t->grid, 1, j);
    for (i = 0; i < n1 * n2; i++) {
        double c = 0.0;
        if (flock_action_command(&t->grid, idx[3], actions[i], &c) != 0) {
            c = 0.0; /* cannot happen in a table that opened */
        }
        cmd[i] = (float)c;
    }
    for (i = 0; i < 4; i++) zv[i] = (float)flock_axis_value(&t->grid, (int)i + 2, idx[i + 2]);
    rc |= write_header(file, t, "flock-slice-export", source);
    rc |= write_attr(file, "slice", H5T_STD_U32LE, H5T_NATIVE_UINT32, 1, &slice);
    rc |= write_attr(file, "z3_rad", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, &zv[0]);
    rc |= write_attr(file, "z4_rad", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, &zv[1]);
    rc |= write_attr(file, "z5_rad", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, &zv[2]);
    rc |= write_attr(file, "z6_rad", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, &zv[3]);
    d2[0] = n2;
    d2[1] = n1;
    rc |= write_dataset(file, "/slice", H5T_STD_I8LE, H5T_NATIVE_INT8, 2, d2, actions);
    rc |= write_dataset(file, "/roll_cmd_rad", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 2, d2, cmd);
    d1[0] = n1;
    rc |= write_dataset(file, "/z1_m", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, d1, z1);
    d1[0] = n2;
    rc |= write_dataset(file, "/z2_m", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, 1, d1, z2);
    if (rc != 0) {
        snprintf(err, err_size, "cannot write %s", path);
        goto done;
    }
    ok = 1;
done:
    free(z1);
    free(z2);
    free(cmd);
    if (H5Fclose(file) < 0 && ok) {
        snprintf(err, err_size, "cannot finish writing %s", path);
        ok = 0;
    }
    if (!ok) {
        flock_remove_partial(path);
        return -1;
    }
    return 0;
}

/* policy_files.c - the policy.h5 reader and writer (see flock/policy_files.h, docs/policy-h5.md). */
#include "flock/policy_files.h"

#include <hdf5.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "flock/flock.h"

static const char *const family_names[3] = {"decrease", "hold", "increase"};

static void quiet(void)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* errors are reported through err */
}

/* "<path>: <message>" into err; returns -1. */
static int fail(char *err, size_t err_size, const char *path, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static int fail(char *err, size_t err_size, const char *path, const char *fmt, ...)
{
    va_list ap;
    int n = snprintf(err, err_size, "%s: ", path);
    va_start(ap, fmt);
    if (n >= 0 && (size_t)n < err_size) {
        vsnprintf(err + n, err_size - (size_t)n, fmt, ap);
    }
    va_end(ap);
    return -1;
}

static hid_t native_type(flock_pf_type_t t)
{
    switch (t) {
    case FLOCK_PF_F32: return H5T_NATIVE_FLOAT;
    case FLOCK_PF_F64: return H5T_NATIVE_DOUBLE;
    case FLOCK_PF_U32: return H5T_NATIVE_UINT32;
    default: return H5T_NATIVE_UINT64;
    }
}

static hid_t elem_type(flock_pf_elem_t e)
{
    return e == FLOCK_PF_INT8 ? H5T_NATIVE_INT8 : e == FLOCK_PF_FLOAT64 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT;
}

/* [n6, n5, n4, n3, n2, n1]: the grid's counts, slowest first. */
static void grid_dims(const flock_grid_t *g, hsize_t dims[FLOCK_DIMS])
{
    int i;
    for (i = 0; i < FLOCK_DIMS; i++) {
        dims[FLOCK_DIMS - 1 - i] = g->axis[i].count;
    }
}

/* ================================================================ writing */

struct flock_pf_writer {
    flock_atomic_file_t file;
    hid_t id;
};

/* Property list of type cls with object timestamps off (reproducible bytes). */
static hid_t untimed_plist(hid_t cls)
{
    hid_t p = H5Pcreate(cls);
    if (p >= 0 && H5Pset_obj_track_times(p, 0) < 0) {
        H5Pclose(p);
        return -1;
    }
    return p;
}

static int attr_write(hid_t obj, const char *name, hid_t type, hid_t space, const void *data)
{
    hid_t a;
    herr_t st = -1;
    if (space < 0) {
        return -1;
    }
    a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) {
        st = H5Awrite(a, type, data);
        H5Aclose(a);
    }
    H5Sclose(space);
    return st < 0 ? -1 : 0;
}

static int attr_scalar(hid_t obj, const char *name, hid_t type, const void *v)
{
    return attr_write(obj, name, type, H5Screate(H5S_SCALAR), v);
}

static int attr_array(hid_t obj, const char *name, hid_t type, const void *v, hsize_t n)
{
    return attr_write(obj, name, type, H5Screate_simple(1, &n, NULL), v);
}

/* Fixed-length ASCII of the string's own length (an empty one as one NUL). */
static int attr_string(hid_t obj, const char *name, const char *value)
{
    const size_t n = strlen(value);
    hid_t t = H5Tcopy(H5T_C_S1);
    int rc = -1;
    if (t < 0) {
        return -1;
    }
    if (H5Tset_size(t, n == 0 ? 1 : n) >= 0 && H5Tset_strpad(t, H5T_STR_NULLTERM) >= 0 &&
        H5Tset_cset(t, H5T_CSET_ASCII) >= 0) {
        rc = attr_scalar(obj, name, t, n == 0 ? "" : value);
    }
    H5Tclose(t);
    return rc;
}

static hid_t group_create(hid_t parent, const char *name)
{
    hid_t gcpl = untimed_plist(H5P_GROUP_CREATE), g = -1;
    if (gcpl >= 0) {
        g = H5Gcreate2(parent, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
        H5Pclose(gcpl);
    }
    return g;
}

/* A contiguous dataset without filters, written whole. */
static int dataset_small(hid_t parent, const char *name, hid_t type, int rank, const hsize_t *dims, const void *data)
{
    hid_t space = H5Screate_simple(rank, dims, NULL), dcpl = untimed_plist(H5P_DATASET_CREATE), d = -1;
    herr_t st = -1;
    if (space >= 0 && dcpl >= 0) {
        d = H5Dcreate2(parent, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    }
    if (d >= 0) {
        st = H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
        H5Dclose(d);
    }
    if (dcpl >= 0) H5Pclose(dcpl);
    if (space >= 0) H5Sclose(space);
    return st < 0 ? -1 : 0;
}

int flock_pf_create(flock_pf_writer_t **out, const char *path, const char *format, const char *source, char *err,
                    size_t err_size)
{
    flock_pf_writer_t *w = calloc(1, sizeof *w);
    hid_t fcpl;
    int rc = 0;
    *out = NULL;
    if (w == NULL) {
        return fail(err, err_size, path, "out of memory");
    }
    quiet();
    if (flock_atomic_begin(&w->file, path, NULL, err, err_size) != 0) {
        free(w);
        return -1;
    }
    fcpl = untimed_plist(H5P_FILE_CREATE);
    w->id = fcpl >= 0 ? H5Fcreate(w->file.temp, H5F_ACC_TRUNC, fcpl, H5P_DEFAULT) : -1;
    if (fcpl >= 0) H5Pclose(fcpl);
    if (w->id < 0) {
        flock_atomic_abort(&w->file);
        free(w);
        return fail(err, err_size, path, "cannot create the HDF5 file");
    }
    {
        const uint32_t version = FLOCK_PF_FORMAT_VERSION;
        rc |= attr_string(w->id, "format", format);
        rc |= attr_scalar(w->id, "format_version", H5T_NATIVE_UINT32, &version);
        rc |= attr_string(w->id, "flock_version", FLOCK_VERSION_STRING);
        if (source != NULL) rc |= attr_string(w->id, "source", source);
    }
    if (rc != 0) {
        flock_pf_abort(w);
        return fail(err, err_size, path, "cannot write the root attributes");
    }
    *out = w;
    return 0;
}

const char *flock_pf_temp_path(const flock_pf_writer_t *w)
{
    return w->file.temp;
}

int flock_pf_commit(flock_pf_writer_t *w, char *err, size_t err_size)
{
    int ok = H5Fflush(w->id, H5F_SCOPE_GLOBAL) >= 0;
    ok = H5Fclose(w->id) >= 0 && ok;
    w->id = -1;
    if (!ok) {
        fail(err, err_size, w->file.target, "cannot write the HDF5 file (disk full?)");
        flock_pf_abort(w);
        return -1;
    }
    ok = flock_atomic_commit(&w->file, err, err_size) == 0;
    free(w);
    return ok ? 0 : -1;
}

void flock_pf_abort(flock_pf_writer_t *w)
{
    if (w == NULL) {
        return;
    }
    if (w->id >= 0) {
        H5Fclose(w->id);
    }
    flock_atomic_abort(&w->file);
    free(w);
}

int flock_pf_write_grid(flock_pf_writer_t *w, const flock_grid_t *grid, char *err, size_t err_size)
{
    float first[FLOCK_DIMS], step[FLOCK_DIMS];
    uint32_t count[FLOCK_DIMS], wraps[FLOCK_DIMS];
    hid_t g = group_create(w->id, "grid");
    int i, rc = 0;
    if (g < 0) {
        return fail(err, err_size, w->file.target, "cannot create group /grid");
    }
    for (i = 0; i < FLOCK_DIMS; i++) {
        first[i] = grid->axis[i].first;
        step[i] = grid->axis[i].step;
        count[i] = grid->axis[i].count;
        wraps[i] = grid->axis[i].wraps;
    }
    rc |= attr_array(g, "first", H5T_NATIVE_FLOAT, first, FLOCK_DIMS);
    rc |= attr_array(g, "step", H5T_NATIVE_FLOAT, step, FLOCK_DIMS);
    rc |= attr_array(g, "count", H5T_NATIVE_UINT32, count, FLOCK_DIMS);
    rc |= attr_array(g, "wraps", H5T_NATIVE_UINT32, wraps, FLOCK_DIMS);
    rc |= attr_string(g, "units", "m,m,rad,rad,rad,rad");
    rc |= attr_string(g, "axes", "z1,z2,z3,z4,z5,z6");
    H5Gclose(g);
    return rc != 0 ? fail(err, err_size, w->file.target, "cannot write the attributes of /grid") : 0;
}

int flock_pf_write_params(flock_pf_writer_t *w, const flock_policy_meta_t *m, const char *config, char *err,
                          size_t err_size)
{
    hid_t g = group_create(w->id, "params");
    size_t i;
    int rc = 0;
    if (g < 0) {
        return fail(err, err_size, w->file.target, "cannot create group /params");
    }
    for (i = 0; i < flock_pf_field_count; i++) {
        const flock_pf_field_t *f = &flock_pf_fields[i];
        if (f->zero_absent && flock_pf_field_real(f, m) == 0.0) {
            continue; /* absent reads 0: files without the field stay as they were */
        }
        if (f->in_table || config != NULL) {
            rc |= attr_scalar(g, f->name, native_type(f->type), (const unsigned char *)m + f->offset);
        }
    }
    if (config != NULL) {
        rc |= attr_string(g, "config", config);
    }
    H5Gclose(g);
    return rc != 0 ? fail(err, err_size, w->file.target, "cannot write the attributes of /params") : 0;
}

int flock_pf_write_samples(flock_pf_writer_t *w, const flock_pf_samples_t *s, char *err, size_t err_size)
{
    const hsize_t outcome[4] = {s->count, s->commands, 3, 4}, next[2] = {s->count, s->commands};
    const hsize_t speed[2] = {s->count, 2}, traj[3] = {s->count, 2, 3};
    hid_t g = group_create(w->id, "samples");
    int rc = 0;
    if (g < 0) {
        return fail(err, err_size, w->file.target, "cannot create group /samples");
    }
    rc |= attr_scalar(g, "count", H5T_NATIVE_UINT32, &s->count);
    rc |= attr_scalar(g, "mirrored", H5T_NATIVE_UINT32, &s->mirrored);
    rc |= attr_string(g, "fields", "dx_m,dy_m,dpsi_rad,roll_end_rad");
    rc |= attr_string(g, "families", "decrease,hold,increase");
    rc |= dataset_small(g, "follower", H5T_NATIVE_DOUBLE, 4, outcome, s->follower);
    rc |= dataset_small(g, "leader", H5T_NATIVE_DOUBLE, 4, outcome, s->leader);
    rc |= dataset_small(g, "leader_next", H5T_NATIVE_INT8, 2, next, s->leader_next);
    rc |= dataset_small(g, "airspeed_mps", H5T_NATIVE_DOUBLE, 2, speed, s->airspeed_mps);
    rc |= dataset_small(g, "trajectory", H5T_NATIVE_UINT32, 3, traj, s->trajectory);
    H5Gclose(g);
    return rc != 0 ? fail(err, err_size, w->file.target, "cannot write /samples (disk full?)") : 0;
}

int flock_pf_write_roll(flock_pf_writer_t *w, double dt_s, const char *source, const uint32_t count[3],
                        uint32_t samples, const double *const values[3], char *err, size_t err_size)
{
    hid_t g = group_create(w->id, "roll");
    int f, rc = 0;
    if (g < 0) {
        return fail(err, err_size, w->file.target, "cannot create group /roll");
    }
    rc |= attr_scalar(g, "dt_s", H5T_NATIVE_DOUBLE, &dt_s);
    rc |= attr_string(g, "units", "rad");
    rc |= attr_string(g, "source", source);
    for (f = 0; f < 3; f++) {
        const hsize_t dims[2] = {count[f], samples};
        rc |= dataset_small(g, family_names[f], H5T_NATIVE_DOUBLE, 2, dims, values[f]);
    }
    H5Gclose(g);
    return rc != 0 ? fail(err, err_size, w->file.target, "cannot write /roll (disk full?)") : 0;
}

int flock_pf_write_group(flock_pf_writer_t *w, const char *name, char *err, size_t err_size)
{
    hid_t g = group_create(w->id, name);
    if (g < 0) {
        return fail(err, err_size, w->file.target, "cannot create group /%s", name);
    }
    H5Gclose(g);
    return 0;
}

int flock_pf_write_root_u32(flock_pf_writer_t *w, const char *name, uint32_t v, char *err, size_t err_size)
{
    if (attr_scalar(w->id, name, H5T_NATIVE_UINT32, &v) != 0) {
        return fail(err, err_size, w->file.target, "cannot write attribute /%s", name);
    }
    return 0;
}

int flock_pf_write_root_f32(flock_pf_writer_t *w, const char *name, float v, char *err, size_t err_size)
{
    if (attr_scalar(w->id, name, H5T_NATIVE_FLOAT, &v) != 0) {
        return fail(err, err_size, w->file.target, "cannot write attribute /%s", name);
    }
    return 0;
}

int flock_pf_write_array(flock_pf_writer_t *w, const char *name, flock_pf_elem_t elem, int rank,
                         const uint32_t *dims, const void *data, char *err, size_t err_size)
{
    hsize_t d[2];
    int i;
    if (rank < 1 || rank > 2) {
        return fail(err, err_size, w->file.target, "dataset /%s: rank %d not supported", name, rank);
    }
    for (i = 0; i < rank; i++) {
        d[i] = dims[i];
    }
    if (dataset_small(w->id, name, elem_type(elem), rank, d, data) != 0) {
        return fail(err, err_size, w->file.target, "cannot write dataset /%s (disk full?)", name);
    }
    return 0;
}

int flock_pf_dataset_create(flock_pf_writer_t *w, flock_pf_dataset_t *d, const char *name, const flock_grid_t *grid,
                            flock_pf_elem_t elem, int deflate_level, char *err, size_t err_size)
{
    hsize_t dims[FLOCK_DIMS], chunk[FLOCK_DIMS] = {1, 1, 1, 1, 0, 0};
    hid_t space, dcpl;
    int ok;
    memset(d, 0, sizeof *d);
    d->id = -1;
    d->grid = *grid;
    d->elem = elem;
    d->deflate_level = deflate_level;
    snprintf(d->name, sizeof d->name, "%s", name);
    grid_dims(grid, dims);
    chunk[4] = dims[4];
    chunk[5] = dims[5];
    space = H5Screate_simple(FLOCK_DIMS, dims, NULL);
    dcpl = untimed_plist(H5P_DATASET_CREATE);
    ok = space >= 0 && dcpl >= 0 && H5Pset_chunk(dcpl, FLOCK_DIMS, chunk) >= 0;
    /* Multi-byte values: HDF5's byte shuffle before deflate (applied by flock_pf_chunk_encode()). */
    if (ok && deflate_level > 0 && elem != FLOCK_PF_INT8) ok = H5Pset_shuffle(dcpl) >= 0;
    if (ok && deflate_level > 0) ok = H5Pset_deflate(dcpl, (unsigned)deflate_level) >= 0;
    ok = ok && H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER) >= 0 && H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_INCR) >= 0;
    if (ok) {
        d->id = H5Dcreate2(w->id, name, elem_type(elem), space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    }
    if (dcpl >= 0) H5Pclose(dcpl);
    if (space >= 0) H5Sclose(space);
    if (d->id < 0) {
        return fail(err, err_size, w->file.target, "cannot create dataset /%s", name);
    }
    return 0;
}

size_t flock_pf_slice_bytes(const flock_pf_dataset_t *d)
{
    return (size_t)d->grid.axis[0].count * d->grid.axis[1].count * (size_t)d->elem;
}

size_t flock_pf_chunk_bound(const flock_pf_dataset_t *d)
{
    const size_t n = flock_pf_slice_bytes(d);
    return d->deflate_level > 0 ? (size_t)compressBound((uLong)n) : n;
}

int flock_pf_chunk_encode(const flock_pf_dataset_t *d, const void *slice, unsigned char *out, size_t *len)
{
    const size_t n = flock_pf_slice_bytes(d), size = (size_t)d->elem;
    const unsigned char *src = slice;
    unsigned char *shuffled = NULL;
    uLongf zlen;
    int st;
    if (d->deflate_level <= 0) {
        memcpy(out, slice, n);
        *len = n;
        return 0;
    }
    if (size > 1) { /* H5Z shuffle: byte b of every element together, b = 0..size-1 */
        const size_t count = n / size;
        size_t e, b;
        shuffled = malloc(n);
        if (shuffled == NULL) {
            return -1;
        }
        for (e = 0; e < count; e++) {
            for (b = 0; b < size; b++) {
                shuffled[b * count + e] = src[e * size + b];
            }
        }
        src = shuffled;
    }
    zlen = compressBound((uLong)n);
    st = compress2(out, &zlen, src, (uLong)n, d->deflate_level);
    free(shuffled);
    *len = (size_t)zlen;
    return st == Z_OK ? 0 : -1;
}

int flock_pf_dataset_write_chunk(flock_pf_writer_t *w, flock_pf_dataset_t *d, uint32_t s, const void *chunk,
                                 size_t len, char *err, size_t err_size)
{
    hsize_t off[FLOCK_DIMS] = {0, 0, 0, 0, 0, 0};
    const flock_axis_t *a = d->grid.axis;
    off[3] = s % a[2].count; /* i3 */
    s /= a[2].count;
    off[2] = s % a[3].count; /* i4 */
    s /= a[3].count;
    off[1] = s % a[4].count; /* i5 */
    off[0] = s / a[4].count; /* i6 */
    if (H5Dwrite_chunk(d->id, H5P_DEFAULT, 0, off, len, chunk) < 0) {
        return fail(err, err_size, w->file.target, "cannot write /%s (disk full?)", d->name);
    }
    return 0;
}

int flock_pf_dataset_write_all(flock_pf_writer_t *w, flock_pf_dataset_t *d, const void *values, char *err,
                               size_t err_size)
{
    const size_t slice_bytes = flock_pf_slice_bytes(d);
    const uint32_t slices = d->grid.axis[2].count * d->grid.axis[3].count * d->grid.axis[4].count *
                            d->grid.axis[5].count;
    unsigned char *chunk = malloc(flock_pf_chunk_bound(d));
    uint32_t s;
    size_t len;
    int rc = 0;
    if (chunk == NULL) {
        return fail(err, err_size, w->file.target, "out of memory");
    }
    for (s = 0; s < slices && rc == 0; s++) {
        if (flock_pf_chunk_encode(d, (const unsigned char *)values + (size_t)s * slice_bytes, chunk, &len) != 0) {
            rc = fail(err, err_size, w->file.target, "zlib: compression failed for /%s", d->name);
        } else {
            rc = flock_pf_dataset_write_chunk(w, d, s, chunk, len, err, err_size);
        }
    }
    free(chunk);
    return rc;
}

void flock_pf_dataset_close(flock_pf_dataset_t *d)
{
    if (d->id >= 0) {
        H5Dclose(d->id);
    }
    d->id = -1;
}

/* ================================================================ reading */

struct flock_pf_reader {
    char path[FLOCK_ATOMIC_PATH_BYTES];
    char format[64];
    hid_t id;
    flock_policy_meta_t meta;
    hid_t cached;          /* the grid dataset read last (slices are read one by one) */
    char cached_name[64];
};

/*
 * Reads a numeric attribute of n elements converted to mem_type. Returns 0,
 * or -1 with "attribute <where>/<name> missing", "... must have n value(s)",
 * "... is not a number".
 */
static int read_numeric(const flock_pf_reader_t *r, hid_t obj, const char *where, const char *name, hid_t mem_type,
                        hssize_t n, void *out, char *err, size_t err_size)
{
    hid_t a, space, type;
    hssize_t count;
    H5T_class_t cls;
    herr_t st;
    if (H5Aexists(obj, name) <= 0 || (a = H5Aopen(obj, name, H5P_DEFAULT)) < 0) {
        return fail(err, err_size, r->path, "attribute %s/%s missing", where, name);
    }
    space = H5Aget_space(a);
    count = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
    if (space >= 0) H5Sclose(space);
    type = H5Aget_type(a);
    cls = type >= 0 ? H5Tget_class(type) : H5T_NO_CLASS;
    if (type >= 0) H5Tclose(type);
    if (count != n) {
        H5Aclose(a);
        return fail(err, err_size, r->path, "attribute %s/%s must have %ld value%s", where, name, (long)n,
                    n == 1 ? "" : "s");
    }
    if (cls != H5T_INTEGER && cls != H5T_FLOAT) {
        H5Aclose(a);
        return fail(err, err_size, r->path, "attribute %s/%s is not a number", where, name);
    }
    st = H5Aread(a, mem_type, out);
    H5Aclose(a);
    return st < 0 ? fail(err, err_size, r->path, "cannot read attribute %s/%s", where, name) : 0;
}

/* A string attribute (fixed or variable length) into a malloc'd string; NULL if absent or not a string. */
static char *read_string_attr(hid_t obj, const char *name)
{
    hid_t a, type, mem;
    char *out = NULL;
    if (H5Aexists(obj, name) <= 0 || (a = H5Aopen(obj, name, H5P_DEFAULT)) < 0) {
        return NULL;
    }
    type = H5Aget_type(a);
    if (type >= 0 && H5Tget_class(type) == H5T_STRING) {
        mem = H5Tcopy(H5T_C_S1);
        H5Tset_cset(mem, H5Tget_cset(type)); /* HDF5 does not convert ASCII <-> UTF-8 */
        if (H5Tis_variable_str(type) > 0) {
            char *s = NULL;
            H5Tset_size(mem, H5T_VARIABLE);
            if (H5Aread(a, mem, &s) >= 0 && s != NULL) {
                out = malloc(strlen(s) + 1);
                if (out != NULL) memcpy(out, s, strlen(s) + 1);
                H5free_memory(s);
            }
        } else {
            const size_t n = H5Tget_size(type);
            out = calloc(n + 1, 1);
            H5Tset_size(mem, n + 1);
            H5Tset_strpad(mem, H5T_STR_NULLTERM);
            if (out != NULL && H5Aread(a, mem, out) < 0) {
                free(out);
                out = NULL;
            }
        }
        H5Tclose(mem);
    }
    if (type >= 0) H5Tclose(type);
    H5Aclose(a);
    return out;
}

static int open_group(const flock_pf_reader_t *r, const char *name, hid_t *g, char *err, size_t err_size)
{
    *g = H5Lexists(r->id, name, H5P_DEFAULT) > 0 ? H5Gopen2(r->id, name, H5P_DEFAULT) : -1;
    return *g < 0 ? fail(err, err_size, r->path, "group /%s missing", name) : 0;
}

static int read_format(flock_pf_reader_t *r, unsigned flags, char *err, size_t err_size)
{
    char *format = read_string_attr(r->id, "format");
    uint32_t version = 0;
    int ok = format != NULL && (strcmp(format, FLOCK_PF_FORMAT_POLICY) == 0 ||
                                ((flags & FLOCK_PF_ACCEPT_EXPORT) && strcmp(format, FLOCK_PF_FORMAT_TABLE_EXPORT) == 0));
    if (ok) {
        snprintf(r->format, sizeof r->format, "%s", format);
    }
    free(format);
    if (!ok) {
        return fail(err, err_size, r->path, "attribute /format is not \"%s\" (not a flock policy file)",
                    FLOCK_PF_FORMAT_POLICY);
    }
    if (read_numeric(r, r->id, "", "format_version", H5T_NATIVE_UINT32, 1, &version, err, err_size) != 0) {
        return -1;
    }
    if (version != FLOCK_PF_FORMAT_VERSION) {
        return fail(err, err_size, r->path, "unsupported format_version %lu (this reader reads %u)",
                    (unsigned long)version, FLOCK_PF_FORMAT_VERSION);
    }
    return 0;
}

static int read_grid(flock_pf_reader_t *r, char *err, size_t err_size)
{
    float first[FLOCK_DIMS], step[FLOCK_DIMS];
    uint32_t count[FLOCK_DIMS], wraps[FLOCK_DIMS];
    hid_t g;
    int i, rc;
    if (open_group(r, "grid", &g, err, err_size) != 0) {
        return -1;
    }
    rc = read_numeric(r, g, "/grid", "first", H5T_NATIVE_FLOAT, FLOCK_DIMS, first, err, err_size);
    if (rc == 0) rc = read_numeric(r, g, "/grid", "step", H5T_NATIVE_FLOAT, FLOCK_DIMS, step, err, err_size);
    if (rc == 0) rc = read_numeric(r, g, "/grid", "count", H5T_NATIVE_UINT32, FLOCK_DIMS, count, err, err_size);
    if (rc == 0) rc = read_numeric(r, g, "/grid", "wraps", H5T_NATIVE_UINT32, FLOCK_DIMS, wraps, err, err_size);
    H5Gclose(g);
    if (rc != 0) {
        return -1;
    }
    for (i = 0; i < FLOCK_DIMS; i++) {
        r->meta.grid.axis[i].first = first[i];
        r->meta.grid.axis[i].step = step[i];
        r->meta.grid.axis[i].count = count[i];
        r->meta.grid.axis[i].wraps = wraps[i];
    }
    if (flock_grid_validate(&r->meta.grid) != FLOCK_OK) {
        return fail(err, err_size, r->path, "/grid does not describe a valid grid");
    }
    return 0;
}

/* Every field of the list: those the table carries must be there; all are checked against their limits. */
static int read_params(flock_pf_reader_t *r, char *err, size_t err_size)
{
    char why[256];
    size_t i;
    hid_t g;
    int rc = 0;
    if (open_group(r, "params", &g, err, err_size) != 0) {
        return -1;
    }
    for (i = 0; i < flock_pf_field_count && rc == 0; i++) {
        const flock_pf_field_t *f = &flock_pf_fields[i];
        if ((f->in_table && !f->zero_absent) || H5Aexists(g, f->name) > 0) {
            rc = read_numeric(r, g, "/params", f->name, native_type(f->type), 1,
                              (unsigned char *)&r->meta + f->offset, err, err_size);
        }
    }
    H5Gclose(g);
    if (rc == 0 && flock_pf_meta_validate(&r->meta, 1, why, sizeof why) != 0) {
        return fail(err, err_size, r->path, "/params: %s", why);
    }
    return rc;
}

int flock_pf_open(flock_pf_reader_t **out, const char *path, unsigned flags, char *err, size_t err_size)
{
    flock_pf_reader_t *r = calloc(1, sizeof *r);
    *out = NULL;
    if (r == NULL) {
        return fail(err, err_size, path, "out of memory");
    }
    snprintf(r->path, sizeof r->path, "%s", path);
    r->cached = -1;
    quiet();
    if (H5Fis_hdf5(path) <= 0) {
        free(r);
        return fail(err, err_size, path, "not a readable HDF5 file");
    }
    r->id = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (r->id < 0) {
        free(r);
        return fail(err, err_size, path, "cannot open the HDF5 file");
    }
    if (read_format(r, flags, err, err_size) != 0 || read_grid(r, err, err_size) != 0 ||
        read_params(r, err, err_size) != 0) {
        flock_pf_close(r);
        return -1;
    }
    *out = r;
    return 0;
}

void flock_pf_close(flock_pf_reader_t *r)
{
    if (r == NULL) {
        return;
    }
    if (r->cached >= 0) H5Dclose(r->cached);
    if (r->id >= 0) H5Fclose(r->id);
    free(r);
}

const flock_policy_meta_t *flock_pf_meta(const flock_pf_reader_t *r)
{
    return &r->meta;
}

const char *flock_pf_format(const flock_pf_reader_t *r)
{
    return r->format;
}

const char *flock_pf_path(const flock_pf_reader_t *r)
{
    return r->path;
}

int flock_pf_read_string(flock_pf_reader_t *r, const char *object, const char *name, char **out, char *err,
                         size_t err_size)
{
    hid_t obj = H5Oopen(r->id, object, H5P_DEFAULT);
    *out = NULL;
    if (obj >= 0) {
        *out = read_string_attr(obj, name);
        H5Oclose(obj);
    }
    if (*out == NULL) {
        return fail(err, err_size, r->path, "string attribute %s%s%s missing", object,
                    strcmp(object, "/") == 0 ? "" : "/", name);
    }
    return 0;
}

/* Opens dataset name (kept open for the next call) and checks its rank and shape. */
static int open_dataset(flock_pf_reader_t *r, const char *name, int rank, const hsize_t *want, hid_t *d, char *err,
                        size_t err_size)
{
    hsize_t dims[8];
    hid_t space;
    int i, n;
    if (r->cached >= 0 && strcmp(r->cached_name, name) == 0) {
        *d = r->cached;
        return 0;
    }
    if (r->cached >= 0) {
        H5Dclose(r->cached);
        r->cached = -1;
    }
    *d = H5Lexists(r->id, name, H5P_DEFAULT) > 0 ? H5Dopen2(r->id, name, H5P_DEFAULT) : -1;
    if (*d < 0) {
        return fail(err, err_size, r->path, "dataset /%s missing", name);
    }
    space = H5Dget_space(*d);
    n = space >= 0 ? H5Sget_simple_extent_ndims(space) : -1;
    if (n == rank) {
        H5Sget_simple_extent_dims(space, dims, NULL);
    }
    if (space >= 0) H5Sclose(space);
    if (n != rank) {
        H5Dclose(*d);
        return rank == FLOCK_DIMS ? fail(err, err_size, r->path, "/%s is not a 6-dimensional dataset", name)
                                  : fail(err, err_size, r->path, "dataset /%s has the wrong shape", name);
    }
    for (i = rank - 1; i >= 0; i--) { /* fastest first: z1 of a grid dataset */
        if (dims[i] != want[i]) {
            H5Dclose(*d);
            if (rank == FLOCK_DIMS) {
                return fail(err, err_size, r->path,
                            "/%s has shape that does not match /grid count (axis z%d: %llu vs %llu)", name,
                            FLOCK_DIMS - i, (unsigned long long)dims[i], (unsigned long long)want[i]);
            }
            return fail(err, err_size, r->path, "dataset /%s has the wrong shape", name);
        }
    }
    r->cached = *d;
    snprintf(r->cached_name, sizeof r->cached_name, "%s", name);
    return 0;
}

static int open_grid_dataset(flock_pf_reader_t *r, const char *name, flock_pf_elem_t elem, hid_t *d, char *err,
                             size_t err_size)
{
    hsize_t dims[FLOCK_DIMS];
    hid_t type;
    H5T_class_t cls;
    grid_dims(&r->meta.grid, dims);
    if (open_dataset(r, name, FLOCK_DIMS, dims, d, err, err_size) != 0) {
        return -1;
    }
    type = H5Dget_type(*d);
    cls = type >= 0 ? H5Tget_class(type) : H5T_NO_CLASS;
    if (type >= 0) H5Tclose(type);
    if (elem == FLOCK_PF_INT8 && cls != H5T_INTEGER) {
        return fail(err, err_size, r->path, "/%s is not an integer dataset", name);
    }
    if (cls != H5T_INTEGER && cls != H5T_FLOAT) {
        return fail(err, err_size, r->path, "/%s is not a numeric dataset", name);
    }
    return 0;
}

int flock_pf_check_grid_dataset(flock_pf_reader_t *r, const char *name, flock_pf_elem_t elem, char *err,
                                size_t err_size)
{
    hid_t d;
    return open_grid_dataset(r, name, elem, &d, err, err_size);
}

int flock_pf_read_grid_dataset(flock_pf_reader_t *r, const char *name, flock_pf_elem_t elem, void *out, char *err,
                               size_t err_size)
{
    hid_t d;
    if (open_grid_dataset(r, name, elem, &d, err, err_size) != 0) {
        return -1;
    }
    if (H5Dread(d, elem_type(elem), H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0) {
        return fail(err, err_size, r->path, "cannot read dataset /%s", name);
    }
    return 0;
}

int flock_pf_read_slice(flock_pf_reader_t *r, const char *name, flock_pf_elem_t elem, uint32_t s, void *out,
                        char *err, size_t err_size)
{
    const flock_axis_t *a = r->meta.grid.axis;
    hsize_t start[FLOCK_DIMS] = {0, 0, 0, 0, 0, 0}, cnt[FLOCK_DIMS] = {1, 1, 1, 1, 0, 0}, mdims[1];
    const uint32_t slice = s;
    hid_t d, fspace, mspace;
    herr_t st = -1;
    if (open_grid_dataset(r, name, elem, &d, err, err_size) != 0) {
        return -1;
    }
    cnt[4] = a[1].count;
    cnt[5] = a[0].count;
    start[3] = s % a[2].count;
    s /= a[2].count;
    start[2] = s % a[3].count;
    s /= a[3].count;
    start[1] = s % a[4].count;
    start[0] = s / a[4].count;
    mdims[0] = cnt[4] * cnt[5];
    fspace = H5Dget_space(d);
    mspace = H5Screate_simple(1, mdims, NULL);
    if (fspace >= 0 && mspace >= 0 && start[0] < a[5].count &&
        H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, NULL, cnt, NULL) >= 0) {
        st = H5Dread(d, elem_type(elem), mspace, fspace, H5P_DEFAULT, out);
    }
    if (fspace >= 0) H5Sclose(fspace);
    if (mspace >= 0) H5Sclose(mspace);
    if (st < 0) {
        return fail(err, err_size, r->path, "cannot read slice %lu of /%s (damaged HDF5 file?)", (unsigned long)slice,
                    name);
    }
    return 0;
}

int flock_pf_read_samples_count(flock_pf_reader_t *r, uint32_t *count, uint32_t *mirrored, char *err,
                                size_t err_size)
{
    hid_t g;
    int rc;
    if (open_group(r, "samples", &g, err, err_size) != 0) {
        return -1;
    }
    rc = read_numeric(r, g, "/samples", "count", H5T_NATIVE_UINT32, 1, count, err, err_size);
    if (rc == 0) rc = read_numeric(r, g, "/samples", "mirrored", H5T_NATIVE_UINT32, 1, mirrored, err, err_size);
    H5Gclose(g);
    if (rc == 0 && (*count == 0 || *count > FLOCK_PF_MAX_SAMPLES)) {
        return fail(err, err_size, r->path, "/samples count out of range");
    }
    return rc;
}

static int read_whole(flock_pf_reader_t *r, const char *name, hid_t mem, int rank, const hsize_t *dims, void *out,
                      char *err, size_t err_size)
{
    hid_t d;
    if (open_dataset(r, name, rank, dims, &d, err, err_size) != 0) {
        return -1;
    }
    if (H5Dread(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0) {
        return fail(err, err_size, r->path, "cannot read dataset /%s", name);
    }
    return 0;
}

int flock_pf_read_samples(flock_pf_reader_t *r, flock_pf_samples_t *s, char *err, size_t err_size)
{
    const hsize_t outcome[4] = {s->count, s->commands, 3, 4}, next[2] = {s->count, s->commands};
    const hsize_t speed[2] = {s->count, 2}, traj[3] = {s->count, 2, 3};
    size_t i, n = (size_t)s->count * s->commands;
    if (s->commands != r->meta.grid.axis[FLOCK_Z4].count) {
        return fail(err, err_size, r->path, "/samples: %lu commands, the grid has %lu", (unsigned long)s->commands,
                    (unsigned long)r->meta.grid.axis[FLOCK_Z4].count);
    }
    if (read_whole(r, "samples/follower", H5T_NATIVE_DOUBLE, 4, outcome, s->follower, err, err_size) != 0 ||
        read_whole(r, "samples/leader", H5T_NATIVE_DOUBLE, 4, outcome, s->leader, err, err_size) != 0 ||
        read_whole(r, "samples/leader_next", H5T_NATIVE_INT8, 2, next, s->leader_next, err, err_size) != 0 ||
        read_whole(r, "samples/airspeed_mps", H5T_NATIVE_DOUBLE, 2, speed, s->airspeed_mps, err, err_size) != 0 ||
        read_whole(r, "samples/trajectory", H5T_NATIVE_UINT32, 3, traj, s->trajectory, err, err_size) != 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        const int o = s->leader_next[i], c = (int)(i % s->commands) + o;
        if (o < -1 || o > 1 || c < 0 || c >= (int)s->commands) {
            return fail(err, err_size, r->path, "/samples/leader_next holds an impossible command change");
        }
    }
    return 0;
}

/*
 * policy_files.h - the one reader and writer of policy.h5, the schema of
 * docs/policy-h5.md (also flock-inspect's exports, which share its layout).
 * C99 over the HDF5 C library; no HDF5 type appears here.
 *
 * Writing: flock_pf_create() starts the file under a temporary name
 * (flock/atomic_file.h) with the root attributes; the groups and datasets
 * follow in the order the caller writes them; flock_pf_commit() closes it
 * and renames it onto the target, flock_pf_abort() removes it. Every object
 * is created without timestamps and every chunk is written in slice order,
 * so the same calls give the same bytes.
 *
 * Grid datasets (/F0, /V0, /stages/V<k>, /stages/F<k>): int8 or float32
 * [n6, n5, n4, n3, n2, n1], one (z1, z2) slice per chunk, deflated (float32
 * byte-shuffled first). The caller encodes chunks with flock_pf_chunk_encode()
 * (no HDF5: any number of threads at once) and writes them in slice order
 * with flock_pf_dataset_write_chunk() (one thread).
 *
 * Reading: flock_pf_open() checks the root attributes and reads /grid and
 * /params (every field of flock/policy_meta.h, checked against its limit);
 * the datasets are read whole or one slice at a time.
 *
 * Every function that can fail returns 0 or -1 and then writes one line to
 * err: "<path>: <what is wrong>", naming the HDF5 object concerned.
 *
 * Example:
 *   flock_pf_reader_t *r;
 *   char err[512];
 *   if (flock_pf_open(&r, "policy.h5", 0, err, sizeof err) != 0) { fprintf(stderr, "%s\n", err); return 1; }
 *   const flock_policy_meta_t *m = flock_pf_meta(r);     // grid, cost, K, Np, seed, ...
 *   int8_t *f0 = malloc(n_states);
 *   flock_pf_read_grid_dataset(r, "F0", FLOCK_PF_INT8, f0, err, sizeof err);
 *   flock_pf_close(r);
 */
#ifndef FLOCK_POLICY_FILES_H
#define FLOCK_POLICY_FILES_H

#include <stddef.h>
#include <stdint.h>

#include "flock/atomic_file.h"
#include "flock/policy_fields.h"
#include "flock/policy_meta.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Root attribute format of the files written by flockgen and by flock-inspect export. */
#define FLOCK_PF_FORMAT_POLICY "flock-policy"
#define FLOCK_PF_FORMAT_TABLE_EXPORT "flock-table-export"
#define FLOCK_PF_FORMAT_SLICE_EXPORT "flock-slice-export"
#define FLOCK_PF_FORMAT_VERSION 1u

/* Element types of grid datasets (the value is the element size). */
typedef enum flock_pf_elem { FLOCK_PF_INT8 = 1, FLOCK_PF_FLOAT32 = 4 } flock_pf_elem_t;

typedef struct flock_pf_writer flock_pf_writer_t;
typedef struct flock_pf_reader flock_pf_reader_t;

/* A grid dataset being written. */
typedef struct flock_pf_dataset {
    int64_t id;          /* HDF5 dataset, -1 when closed */
    flock_grid_t grid;
    flock_pf_elem_t elem;
    int deflate_level;   /* 0: chunks stored as they are */
    char name[64];
} flock_pf_dataset_t;

/* ---- writing ---- */

/*
 * Creates path (under a temporary name) with the root attributes format,
 * format_version = 1, flock_version and, if source is not NULL, source.
 */
int flock_pf_create(flock_pf_writer_t **w, const char *path, const char *format, const char *source, char *err,
                    size_t err_size);
/* The temporary file being written (renamed onto the target by flock_pf_commit()). */
const char *flock_pf_temp_path(const flock_pf_writer_t *w);
/* Flushes, closes and renames onto the target; frees w. On failure nothing is left. */
int flock_pf_commit(flock_pf_writer_t *w, char *err, size_t err_size);
/* Closes and removes the temporary file; frees w. NULL is allowed. */
void flock_pf_abort(flock_pf_writer_t *w);

/* /grid: first, step (float32[6]), count, wraps (uint32[6]), units, axes. */
int flock_pf_write_grid(flock_pf_writer_t *w, const flock_grid_t *grid, char *err, size_t err_size);
/*
 * /params: every field of FLOCK_POLICY_PARAMS in its order and, for a policy
 * (config not NULL), the canonical configuration as attribute config; for an
 * export (config NULL) only the fields the table carries. A field of scope Z
 * (the slot) is left out where it is 0.
 */
int flock_pf_write_params(flock_pf_writer_t *w, const flock_policy_meta_t *m, const char *config, char *err,
                          size_t err_size);

/* The transition samples (docs/policy-h5.md, /samples). */
typedef struct flock_pf_samples {
    uint32_t count;         /* N */
    uint32_t commands;      /* nC = n4 */
    uint32_t mirrored;      /* 1: samples N/2.. mirror 0..N/2-1 */
    double *follower;       /* [N][nC][3][4]: dx_m, dy_m, dpsi_rad, roll_end_rad per family */
    double *leader;         /* same */
    int8_t *leader_next;    /* [N][nC] */
    double *airspeed_mps;   /* [N][2] */
    uint32_t *trajectory;   /* [N][2][3] */
} flock_pf_samples_t;
int flock_pf_write_samples(flock_pf_writer_t *w, const flock_pf_samples_t *s, char *err, size_t err_size);

/* /roll: the roll-response data used (docs/roll-data.md), values[f] is [count[f]][samples], rad. */
int flock_pf_write_roll(flock_pf_writer_t *w, double dt_s, const char *source, const uint32_t count[3],
                        uint32_t samples, const double *const values[3], char *err, size_t err_size);

/* An empty group (e.g. "stages"). */
int flock_pf_write_group(flock_pf_writer_t *w, const char *name, char *err, size_t err_size);
/* A scalar root attribute (slice exports: slice, z3_rad, ...). */
int flock_pf_write_root_u32(flock_pf_writer_t *w, const char *name, uint32_t v, char *err, size_t err_size);
int flock_pf_write_root_f32(flock_pf_writer_t *w, const char *name, float v, char *err, size_t err_size);
/* A small contiguous dataset of rank 1 or 2 (dims[0] slowest). */
int flock_pf_write_array(flock_pf_writer_t *w, const char *name, flock_pf_elem_t elem, int rank,
                         const uint32_t *dims, const void *data, char *err, size_t err_size);

/* Creates a grid dataset ("F0", "stages/V1", ...), deflate level 0..9. */
int flock_pf_dataset_create(flock_pf_writer_t *w, flock_pf_dataset_t *d, const char *name, const flock_grid_t *grid,
                            flock_pf_elem_t elem, int deflate_level, char *err, size_t err_size);
/* Bytes of one slice, and the most an encoded slice can take. */
size_t flock_pf_slice_bytes(const flock_pf_dataset_t *d);
size_t flock_pf_chunk_bound(const flock_pf_dataset_t *d);
/*
 * Encodes one slice (slice_bytes of it) for storage: shuffled (float32) and
 * deflated, into out (chunk_bound bytes); *len is the size. With deflate
 * level 0 it is copied. Thread-safe. Returns 0 or -1 (zlib failed).
 */
int flock_pf_chunk_encode(const flock_pf_dataset_t *d, const void *slice, unsigned char *out, size_t *len);
/* Writes encoded slice s (in slice order: s = 0, 1, ...). */
int flock_pf_dataset_write_chunk(flock_pf_writer_t *w, flock_pf_dataset_t *d, uint32_t s, const void *chunk,
                                 size_t len, char *err, size_t err_size);
/* Encodes and writes every slice of values (n_states elements), one after another. */
int flock_pf_dataset_write_all(flock_pf_writer_t *w, flock_pf_dataset_t *d, const void *values, char *err,
                               size_t err_size);
void flock_pf_dataset_close(flock_pf_dataset_t *d);

/* ---- reading ---- */

/* flock_pf_open() flags: also accept flock-inspect's table exports. */
#define FLOCK_PF_ACCEPT_EXPORT 1u

/*
 * Opens a policy.h5 (format "flock-policy"; with FLOCK_PF_ACCEPT_EXPORT also
 * "flock-table-export"), checks format_version and reads /grid and /params:
 * every field the table carries must be there and within its limit; the
 * policy.h5-only fields (mirror) are 0 where absent.
 */
int flock_pf_open(flock_pf_reader_t **r, const char *path, unsigned flags, char *err, size_t err_size);
void flock_pf_close(flock_pf_reader_t *r);
const flock_policy_meta_t *flock_pf_meta(const flock_pf_reader_t *r);
const char *flock_pf_format(const flock_pf_reader_t *r);
const char *flock_pf_path(const flock_pf_reader_t *r);

/* A string attribute of object ("/", "/params") into a malloc'd string (*out, free() it). */
int flock_pf_read_string(flock_pf_reader_t *r, const char *object, const char *name, char **out, char *err,
                         size_t err_size);

/* Checks that a grid dataset exists with the grid's shape (and, for int8, integer type). */
int flock_pf_check_grid_dataset(flock_pf_reader_t *r, const char *name, flock_pf_elem_t elem, char *err,
                                size_t err_size);
/* Reads a whole grid dataset into out (n_states elements, flat index order). */
int flock_pf_read_grid_dataset(flock_pf_reader_t *r, const char *name, flock_pf_elem_t elem, void *out, char *err,
                               size_t err_size);
/* Reads slice s (n1 * n2 elements, z1 fastest) of a grid dataset. */
int flock_pf_read_slice(flock_pf_reader_t *r, const char *name, flock_pf_elem_t elem, uint32_t s, void *out,
                        char *err, size_t err_size);

/* /samples: N and mirrored (N in 1..FLOCK_PF_MAX_SAMPLES). */
#define FLOCK_PF_MAX_SAMPLES 10000000u
int flock_pf_read_samples_count(flock_pf_reader_t *r, uint32_t *count, uint32_t *mirrored, char *err,
                                size_t err_size);
/*
 * Reads the sample datasets into s's arrays (s->count and s->commands say
 * their sizes; commands must be n4). Checks the shapes and that every
 * leader_next keeps the command on its axis.
 */
int flock_pf_read_samples(flock_pf_reader_t *r, flock_pf_samples_t *s, char *err, size_t err_size);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_POLICY_FILES_H */

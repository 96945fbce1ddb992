/*
 * atomic_file.h - writing an output file so that it appears complete or not
 * at all: every writer of policy.h5, of policy tables and of flock-inspect's
 * HDF5 exports goes through it.
 *
 * flock_atomic_begin() creates a temporary file with a unique name next to
 * the target ("<target>.tmp-XXXXXX", mkstemp(), so two processes writing one
 * target never share a temporary file); the caller writes it (through the
 * returned descriptor, or by its name, e.g. with HDF5); flock_atomic_commit()
 * renames it onto the target, flock_atomic_abort() removes it. The target
 * keeps the permissions a plainly created file would get (0666 less the
 * umask). An existing target is replaced only by a complete file.
 *
 * While a temporary file exists it is also removed when the process gets
 * SIGINT or SIGTERM: the first flock_atomic_begin() installs a handler for
 * each of the two that still has its default action (it removes the pending
 * temporary files, then lets the signal take its default action). A program
 * that wants to stop on them even where they were ignored (a shell starts
 * background jobs with SIGINT ignored) calls flock_atomic_catch_signals()
 * first, as flockgen does; a program with handlers of its own calls
 * flock_atomic_remove_all() from them.
 *
 * Threads: begin, commit and abort from one thread at a time.
 *
 * Example:
 *   flock_atomic_file_t a;
 *   int fd;
 *   if (flock_atomic_begin(&a, "policy.flkt", &fd, err, sizeof err) != 0) return -1;
 *   if (write_all(fd, bytes, n) != 0) { flock_atomic_abort(&a); return -1; }
 *   return flock_atomic_commit(&a, err, sizeof err);   (closes fd)
 */
#ifndef FLOCK_ATOMIC_FILE_H
#define FLOCK_ATOMIC_FILE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define FLOCK_ATOMIC_PATH_BYTES 4096
/* At most this many temporary files at once per process. */
#define FLOCK_ATOMIC_MAX_PENDING 8

typedef struct flock_atomic_file {
    char target[FLOCK_ATOMIC_PATH_BYTES];
    char temp[FLOCK_ATOMIC_PATH_BYTES];
    int fd;   /* open descriptor of temp, or -1 */
    int slot; /* entry in the removal list, or -1 when finished */
} flock_atomic_file_t;

/*
 * Creates the temporary file for target. With fd non-NULL, *fd is an open
 * descriptor for writing (closed by commit or abort); with fd NULL the file
 * is closed again and the caller opens a->temp by name. Returns 0, or -1
 * with a one-line message naming target in err.
 */
int flock_atomic_begin(flock_atomic_file_t *a, const char *target, int *fd, char *err, size_t err_size);

/* Closes the descriptor (if open) and renames the temporary file onto the target. 0 or -1 (then removed). */
int flock_atomic_commit(flock_atomic_file_t *a, char *err, size_t err_size);

/* Closes and removes the temporary file. Does nothing after commit or abort. */
void flock_atomic_abort(flock_atomic_file_t *a);

/* begin + write all of data + commit. Returns 0, or -1 with a message. */
int flock_atomic_write(const char *target, const void *data, size_t size, char *err, size_t err_size);

/* Removes every pending temporary file. Async-signal-safe. */
void flock_atomic_remove_all(void);

/* Installs the handler for SIGINT and SIGTERM whatever their disposition was. */
void flock_atomic_catch_signals(void);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_ATOMIC_FILE_H */

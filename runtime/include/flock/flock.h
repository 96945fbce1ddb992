/*
 * flock.h - common definitions of the flock runtime: status codes, version.
 *
 * The flock runtime is a C99 library with no dependency beyond libc and libm.
 * It never allocates memory and keeps no global state: every function works
 * only on the memory its caller passes in, so it is safe to call from several
 * threads on distinct (or read-only shared) objects.
 *
 * Result convention (as in zlib): every public function returns an int status.
 *   0         FLOCK_OK, success.
 *   > 0       a normal event worth telling the caller (e.g. FLOCK_CLAMPED).
 *   < 0       an error; outputs are left untouched.
 * flock_strerror() turns any status into a short English text.
 *
 * Compile-time options: see the list below.
 */
#ifndef FLOCK_FLOCK_H
#define FLOCK_FLOCK_H

/*
 * Compile-time options. Each changes the library itself, so it must be in effect when the
 * runtime's sources are compiled, not merely where this header is included:
 *   - with CMake, configure with -D<OPTION>=ON; the definition is PUBLIC, so every target
 *     linking flock::runtime and the installed package (find_package, pkg-config) see it;
 *   - in any other build, pass -D<OPTION>=1 to the runtime's sources and to their users
 *     alike, or uncomment the line here (the runtime's sources include this header).
 */

/* flock_strerror() returns "" for every code: no message texts in the runtime (about
 * 0.5 KB less code on the Cortex-M4F). Off by default. */
/* #define FLOCK_NO_ERRSTR 1 */

#ifdef __cplusplus
extern "C" {
#endif

#define FLOCK_VERSION_MAJOR 0
#define FLOCK_VERSION_MINOR 1
#define FLOCK_VERSION_PATCH 0
#define FLOCK_VERSION_STRING "0.1.0"

/* Success and normal events. */
#define FLOCK_OK 0
/* The state lay outside the grid on a clamping axis; the nearest edge point was used. */
#define FLOCK_CLAMPED 1

/* Errors: arguments. */
#define FLOCK_EINVAL (-1)     /* null pointer or otherwise malformed argument */
#define FLOCK_ENONFINITE (-2) /* an input value is NaN or infinite */
#define FLOCK_ERANGE (-3)     /* an input value is finite but absurd (see model.h limits) */
#define FLOCK_EGRID (-4)      /* the grid description is invalid */
#define FLOCK_EPARAM (-5)     /* cost or model parameters are invalid */

/* Errors: policy tables (see table.h). */
#define FLOCK_ETRUNC (-10)   /* buffer shorter than the table claims to be */
#define FLOCK_EMAGIC (-11)   /* not a flock table (bad magic number) */
#define FLOCK_EVERSION (-12) /* table format version not supported by this runtime */
#define FLOCK_EHEADER (-13)  /* a header field is out of range or inconsistent */
#define FLOCK_ECRC (-14)     /* checksum mismatch: the table is corrupt */
#define FLOCK_EOFFSET (-15)  /* an index offset points outside the payload */
#define FLOCK_EPAYLOAD (-16) /* payload does not decode to a valid policy */

/*
 * Returns a static, NUL-terminated English description of a status code.
 * Never returns NULL; unknown codes give "unknown status". Built with
 * FLOCK_NO_ERRSTR, it returns "" for every code.
 */
const char *flock_strerror(int status);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_FLOCK_H */

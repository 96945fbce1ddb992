/*
 * machine.h - what a benchmark prints about the machine it measured: the processor's model
 * name and its instruction-set flags, as /proc/cpuinfo gives them for the first processor
 * (docs/RESULTS.md states the machine with every figure).
 */
#ifndef FLOCK_HOST_MACHINE_H
#define FLOCK_HOST_MACHINE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The first processor's "model name" in out[n] (cut to fit), or "unknown CPU" where
 * /proc/cpuinfo cannot be read or names none. */
void host_cpu_model(char *out, size_t n);

/* 1 when the first processor's "flags" line lists FLAG (e.g. "avx512f"), else 0. */
int host_cpu_has_flag(const char *flag);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_HOST_MACHINE_H */

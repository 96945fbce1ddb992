/*
 * memory.h - a real-time process's memory locked and faulted in at start (--lock-memory of
 * flock-follower and flock-mavlink; docs/follower.md, "Memory").
 *
 * host_lock_memory() calls mlockall(MCL_CURRENT | MCL_FUTURE): every page mapped now is made
 * resident and stays so, and every later mapping (LCM's receive buffers, a thread's stack, a
 * heap that grows) is faulted in whole when it is made, so no page fault waits in flight for a
 * buffer first touched when messages pile up (a flood). Needs RLIMIT_MEMLOCK above the
 * process's size (systemd: LimitMEMLOCK=) or CAP_IPC_LOCK.
 */
#ifndef FLOCK_HOST_MEMORY_H
#define FLOCK_HOST_MEMORY_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Locks the process's memory. Returns 0, or -1 with one line for "<program>: ..." in
 * why[n] (the error and the limit it met). */
int host_lock_memory(char *why, size_t n);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_HOST_MEMORY_H */

/* memory.c - see flock/host/memory.h. */
#define _GNU_SOURCE /* glibc: pthread_setattr_default_np(), mallopt() */
#include "flock/host/memory.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#ifdef __GLIBC__
#include <malloc.h>
#include <pthread.h>
#endif

/* A thread's stack, locked whole: the library threads (LCM's receive thread) need far less */
#define THREAD_STACK_BYTES (256u * 1024u)

#if defined(__SANITIZE_ADDRESS__)
#define SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SANITIZED 1
#endif
#endif

int host_lock_memory(char *why, size_t n)
{
    struct rlimit lim;
    int err;
#ifdef SANITIZED
    /* its shadow memory, terabytes reserved, would be faulted in whole */
    snprintf(why, n, "cannot lock its memory in an AddressSanitizer build (--lock-memory is for release builds)");
    return -1;
#endif
#ifdef __GLIBC__
    /* Locked memory is counted by the size of each mapping, used or not: a thread's default
     * stack (RLIMIT_STACK, 8 MiB) and malloc's 64 MiB arena reserved per thread would be
     * locked whole. One arena and small stacks keep the locked size near the RSS. */
    pthread_attr_t attr;
    if (pthread_attr_init(&attr) == 0) {
        if (pthread_attr_setstacksize(&attr, THREAD_STACK_BYTES) == 0) {
            (void)pthread_setattr_default_np(&attr);
        }
        pthread_attr_destroy(&attr);
    }
    (void)mallopt(M_ARENA_MAX, 1);
    (void)mallopt(M_TRIM_THRESHOLD, -1); /* freed heap stays (locked), not given back and faulted again */
#endif
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        return 0;
    }
    err = errno;
    if (getrlimit(RLIMIT_MEMLOCK, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
        snprintf(why, n, "cannot lock its memory (mlockall: %s; RLIMIT_MEMLOCK %llu kB: raise it, systemd "
                 "LimitMEMLOCK=)", strerror(err), (unsigned long long)(lim.rlim_cur / 1024));
    } else {
        snprintf(why, n, "cannot lock its memory (mlockall: %s)", strerror(err));
    }
    return -1;
}

/* atomic_file.c - see flock/atomic_file.h. */
#include "flock/atomic_file.h"

#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/*
 * The temporary files that exist now, for the signal handler: a slot's path
 * is written before its flag is set, and its flag cleared before the slot is
 * used again.
 */
static char pending_path[FLOCK_ATOMIC_MAX_PENDING][FLOCK_ATOMIC_PATH_BYTES];
static volatile sig_atomic_t pending_used[FLOCK_ATOMIC_MAX_PENDING];
static int handlers_checked;

void flock_atomic_remove_all(void)
{
    int i;
    for (i = 0; i < FLOCK_ATOMIC_MAX_PENDING; i++) {
        if (pending_used[i]) {
            unlink(pending_path[i]);
        }
    }
}

static void on_signal(int sig)
{
    flock_atomic_remove_all();
    signal(sig, SIG_DFL);
    raise(sig);
}

static void install(int sig)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, NULL);
}

/* Installs on_signal for SIGINT and SIGTERM where they still have their default action. */
static void install_handlers(void)
{
    static const int sigs[2] = {SIGINT, SIGTERM};
    int i;
    if (handlers_checked) {
        return;
    }
    handlers_checked = 1;
    for (i = 0; i < 2; i++) {
        struct sigaction old;
        if (sigaction(sigs[i], NULL, &old) == 0 && (old.sa_flags & SA_SIGINFO) == 0 && old.sa_handler == SIG_DFL) {
            install(sigs[i]);
        }
    }
}

void flock_atomic_catch_signals(void)
{
    handlers_checked = 1;
    install(SIGINT);
    install(SIGTERM);
}

static int claim_slot(const char *path)
{
    int i;
    for (i = 0; i < FLOCK_ATOMIC_MAX_PENDING; i++) {
        if (!pending_used[i]) {
            memcpy(pending_path[i], path, strlen(path) + 1);
            pending_used[i] = 1;
            return i;
        }
    }
    return -1;
}

static void release_slot(flock_atomic_file_t *a)
{
    if (a->slot >= 0) {
        pending_used[a->slot] = 0;
        a->slot = -1;
    }
}

int flock_atomic_begin(flock_atomic_file_t *a, const char *target, int *fd, char *err, size_t err_size)
{
    static const char suffix[] = ".tmp-XXXXXX";
    mode_t mask;
    size_t n = strlen(target);
    int e;

    a->fd = -1;
    a->slot = -1;
    a->temp[0] = '\0';
    if (n == 0 || n + sizeof suffix > sizeof a->temp) {
        snprintf(err, err_size, "%s: cannot create file (name empty or too long)", target);
        return -1;
    }
    memcpy(a->target, target, n + 1);
    memcpy(a->temp, target, n);
    memcpy(a->temp + n, suffix, sizeof suffix);
    install_handlers();
    /*
     * Listed before it exists, and made in the list's own buffer: mkstemp()
     * fills in the name, then creates the file, so the handler can only miss
     * a file by unlinking a name that does not exist yet.
     */
    a->slot = claim_slot(a->temp);
    if (a->slot < 0) {
        snprintf(err, err_size, "%s: cannot create file (more than %d outputs at once)", target,
                 FLOCK_ATOMIC_MAX_PENDING);
        return -1;
    }
    a->fd = mkstemp(pending_path[a->slot]);
    if (a->fd < 0) {
        e = errno;
        release_slot(a);
        snprintf(err, err_size, "%s: cannot create file (%s)", target, strerror(e));
        return -1;
    }
    memcpy(a->temp, pending_path[a->slot], n + sizeof suffix);
    mask = umask(0);
    umask(mask);
    if (fchmod(a->fd, (mode_t)(0666 & ~mask)) != 0) {
        e = errno;
        flock_atomic_abort(a);
        snprintf(err, err_size, "%s: cannot create file (%s)", target, strerror(e));
        return -1;
    }
    if (fd != NULL) {
        *fd = a->fd;
    } else {
        close(a->fd);
        a->fd = -1;
    }
    return 0;
}

int flock_atomic_commit(flock_atomic_file_t *a, char *err, size_t err_size)
{
    int e;
    if (a->slot < 0) {
        snprintf(err, err_size, "%s: nothing to commit", a->target);
        return -1;
    }
    if (a->fd >= 0) {
        const int st = close(a->fd);
        a->fd = -1;
        if (st != 0) {
            e = errno;
            flock_atomic_abort(a);
            snprintf(err, err_size, "%s: write failed (%s)", a->target, strerror(e));
            return -1;
        }
    }
    if (rename(a->temp, a->target) != 0) {
        e = errno;
        flock_atomic_abort(a);
        snprintf(err, err_size, "%s: cannot rename the finished file into place (%s)", a->target, strerror(e));
        return -1;
    }
    release_slot(a);
    return 0;
}

void flock_atomic_abort(flock_atomic_file_t *a)
{
    if (a->fd >= 0) {
        close(a->fd);
        a->fd = -1;
    }
    if (a->slot >= 0) {
        unlink(a->temp);
        release_slot(a);
    }
}

int flock_atomic_write(const char *target, const void *data, size_t size, char *err, size_t err_size)
{
    flock_atomic_file_t a;
    const unsigned char *p = data;
    int fd;
    if (flock_atomic_begin(&a, target, &fd, err, err_size) != 0) {
        return -1;
    }
    while (size > 0) {
        const ssize_t w = write(fd, p, size);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            const int e = w < 0 ? errno : ENOSPC;
            flock_atomic_abort(&a);
            snprintf(err, err_size, "%s: write failed (%s)", target, strerror(e));
            return -1;
        }
        p += w;
        size -= (size_t)w;
    }
    return flock_atomic_commit(&a, err, err_size);
}

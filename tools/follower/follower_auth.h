/*
 * follower_auth.h - flock-follower's authentication gate (docs/security.md): every
 * message on the leader's and the own state channel passes here before
 * follower_on_state(). A flock.signed_state_t (told apart by its LCM fingerprint) is
 * verified with the keys trusted for that channel (signing_verify()) and its inner
 * aircraft_state_t goes on; a plain message goes on only while no key is trusted for
 * the channel. Refusals are counted by reason and never reach the decision logic; the
 * first of each reason is written to stderr.
 */
#ifndef FOLLOWER_AUTH_H
#define FOLLOWER_AUTH_H

#include <stddef.h>
#include <stdint.h>

#include "flock/flock_security_status_t.h"
#include "signing.h"

typedef struct follower_auth {
    signing_trust_t trust[2];  /* indexed by FOLLOWER_SRC_* */
    signing_replay_t replay;
    int64_t window_us;         /* freshness window, +- (2 s) */
    int32_t self_id;
    int32_t rejected[SIGNING_N_REJECT];
    int32_t n_rejected;
    int64_t n_signed_ok;
    int64_t n_unsigned_ok;
    int warned_save;           /* 1 while the replay state file cannot be written */
    int quiet;                 /* 1: write nothing to stderr (the fuzz target) */
    int64_t lease_clock_us;    /* the replay lease's clock (signing_accept()): the system's
                                * monotonic clock by default; the bench's in lock-step */
} follower_auth_t;

/* What to hand to follower_on_state(): the bytes, or nothing (refused). */
typedef struct follower_auth_pass {
    const void *data;
    size_t len;
    int is_signed;
} follower_auth_pass_t;

/* Empty gate: no keys, memory-only replay state, 2 s window. */
void follower_auth_init(follower_auth_t *a, int32_t self_id);

/* Adds a trusted public key file for channel src. 0, or -1 after a message on stderr. */
int follower_auth_trust(follower_auth_t *a, int src, const char *path);

/* Opens the replay state file. 0, or -1 after a message on stderr. */
int follower_auth_state_file(follower_auth_t *a, const char *path);

/* The gate. want_id is the channel's aircraft. Returns 1 with *pass filled, or 0. */
int follower_auth_check(follower_auth_t *a, int src, const void *data, size_t len,
                        int32_t want_id, int64_t now_us, const char *channel,
                        follower_auth_pass_t *pass);

/* 1 if the leader's channel is authenticated (keys trusted), else 0. */
int follower_auth_signing(const follower_auth_t *a);

/* Fills the status message for a decision (utime, step). */
void follower_auth_status(const follower_auth_t *a, int64_t utime, int64_t step,
                          flock_security_status_t *out);

#endif /* FOLLOWER_AUTH_H */

/*
 * signing.h - signed aircraft state for flock (docs/security.md): Ed25519 key pairs
 * and their files, the flock.signed_state_t envelope, and the receiver's replay and
 * freshness checks with the highest counter per key kept in a state file.
 *
 * Wire layout of the envelope (the LCM encoding of lcmtypes/flock/signed_state_t.lcm,
 * big-endian; parsed here without allocation):
 *   0  fingerprint  8   the LCM type hash of flock.signed_state_t
 *   8  key_id       8   first 8 bytes of BLAKE2b-256(public key)
 *  16  sender_id    4
 *  20  counter      8   >= 1, strictly increasing per key
 *  28  utime        8   microseconds, UNIX epoch (GPS time on aircraft)
 *  36  state_len    4   0 < state_len <= SIGNING_MAX_STATE
 *  40  state        state_len  LCM encoding of flock.aircraft_state_t
 *  40+state_len     signature 64  Ed25519 over bytes [0, 40 + state_len)
 *
 * The names are the library's own (signing_*, SIGNING_*). The C99 runtime stays free
 * of all this: only the follower and the publishers link flock_signing.
 */
#ifndef FLOCK_SIGNING_H
#define FLOCK_SIGNING_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SIGNING_PK_BYTES 32
#define SIGNING_SK_BYTES 64
#define SIGNING_SIG_BYTES 64
#define SIGNING_HEADER_BYTES 40
#define SIGNING_MAX_STATE 1024
#define SIGNING_MAX_ENVELOPE (SIGNING_HEADER_BYTES + SIGNING_MAX_STATE + SIGNING_SIG_BYTES)
#define SIGNING_MAX_KEYS 16     /* trusted keys per channel */
#define SIGNING_MAX_COUNTERS 64 /* keys remembered in a replay state */

/* Results: 0 accepted; SIGNING_REJECTED(reason) > 0 with reason one of
 * flock.security_status_t's REJECT_* (same numbers as below). */
#define SIGNING_OK 0
#define SIGNING_REJECT_MALFORMED 0
#define SIGNING_REJECT_UNKNOWN_KEY 1
#define SIGNING_REJECT_BAD_SIGNATURE 2
#define SIGNING_REJECT_REPLAY 3
#define SIGNING_REJECT_STALE 4
#define SIGNING_REJECT_UNSIGNED 5
#define SIGNING_N_REJECT 6
#define SIGNING_REJECTED(reason) (1 + (int)(reason))
#define SIGNING_REJECT_REASON(rc) ((rc) - 1)

/* Name of a reject reason ("bad signature", ...), "?" for others. */
const char *signing_reason_name(int reason);

typedef struct signing_public {
    uint8_t pk[SIGNING_PK_BYTES];
    int64_t key_id;
} signing_public_t;

typedef struct signing_keypair {
    uint8_t sk[SIGNING_SK_BYTES]; /* libsodium's: seed then public key */
    signing_public_t pub;
} signing_keypair_t;

/* libsodium's sodium_init(). 0 on success, -1 if the library cannot be used. */
int signing_init(void);

/* The key id of a public key: its BLAKE2b-256's first 8 bytes, big-endian. */
int64_t signing_key_id(const uint8_t pk[SIGNING_PK_BYTES]);

/* A new key pair from the system's random source. 0 or -1. */
int signing_generate(signing_keypair_t *kp);

/*
 * Key files (text, one line): "flock-ed25519-public <64 hex digits>" in BASE.pub
 * and "flock-ed25519-secret <128 hex digits>" in BASE.key (mode 0600). Each call
 * returns 0, or -1 with a one-line reason in err (err_len bytes, may be 0).
 * signing_write_keypair() refuses to replace existing files unless overwrite.
 * signing_read_secret() refuses a file whose mode grants group or others any access,
 * and a secret whose public half does not match its seed.
 */
int signing_write_keypair(const char *base, const signing_keypair_t *kp, int overwrite,
                          char *err, size_t err_len);
int signing_read_public(const char *path, signing_public_t *pub, char *err, size_t err_len);
int signing_read_secret(const char *path, signing_keypair_t *kp, char *err, size_t err_len);
/* Key id as 16 lower-case hex digits plus NUL. */
void signing_key_id_hex(int64_t key_id, char out[17]);

/* The envelope's fields as parsed; pointers into the message bytes. */
typedef struct signing_envelope {
    int64_t key_id;
    int32_t sender_id;
    int64_t counter;
    int64_t utime;
    const uint8_t *state;
    size_t state_len;
    const uint8_t *signature;
    size_t signed_len; /* bytes covered by the signature, from the start */
} signing_envelope_t;

/* 1 if the message's first 8 bytes are flock.signed_state_t's fingerprint, else 0. */
int signing_is_envelope(const void *data, size_t len);

/* Parses an envelope: 0, or -1 (short, wrong fingerprint, bad length field, trailing
 * bytes). Never reads beyond len. Checks no signature. */
int signing_parse(const void *data, size_t len, signing_envelope_t *out);

/* Builds and signs an envelope into out (cap bytes). Returns its length, 0 on error. */
size_t signing_seal(const signing_keypair_t *kp, int32_t sender_id, int64_t counter,
                    int64_t utime, const void *state, size_t state_len, uint8_t *out,
                    size_t cap);

/* Keys trusted on one channel. */
typedef struct signing_trust {
    signing_public_t keys[SIGNING_MAX_KEYS];
    int n;
} signing_trust_t;

/* Adds a key; 0, or -1 if full. A key already present is not added twice. */
int signing_trust_add(signing_trust_t *t, const signing_public_t *pub);

/* The highest counter accepted per key, optionally kept in a state file. */
typedef struct signing_replay {
    int64_t key_id[SIGNING_MAX_COUNTERS];
    int64_t counter[SIGNING_MAX_COUNTERS];
    int n;
    char path[512];   /* empty: kept in memory only */
    int save_errors;  /* saves that failed (the state is then kept in memory) */
} signing_replay_t;

/* Empty state, kept at path (NULL or "": memory only). If the file exists it is read:
 * "flock-replay 1" then lines "<16 hex key id> <counter>". Returns 0, or -1 with the
 * reason in err (unreadable or malformed file: a node must not start without it). */
int signing_replay_open(signing_replay_t *r, const char *path, char *err, size_t err_len);
/* Writes the state file atomically (temporary file, fsync, rename, fsync of the folder).
 * 0 or -1 (errno set). No-op returning 0 without a path. */
int signing_replay_save(const signing_replay_t *r);
/* Highest counter accepted for key_id, 0 if none. */
int64_t signing_replay_last(const signing_replay_t *r, int64_t key_id);

/*
 * The receiver's checks, in this order (the first failure is the result):
 *   MALFORMED      signing_parse() fails
 *   UNKNOWN_KEY    key_id not in trust
 *   BAD_SIGNATURE  the Ed25519 signature does not verify with that key
 *   MALFORMED      sender_id != want_sender
 *   REPLAY         counter <= the highest accepted for the key (counters start at 1)
 *   STALE          now_us >= 0 and |utime - now_us| > window_us
 * On acceptance the key's counter is raised to this one and, with a path, saved before
 * the call returns; out (may be NULL) gets the fields. Returns SIGNING_OK or
 * SIGNING_REJECTED(reason).
 */
int signing_verify(const signing_trust_t *trust, signing_replay_t *replay, const void *data,
                   size_t len, int32_t want_sender, int64_t now_us, int64_t window_us,
                   signing_envelope_t *out);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_SIGNING_H */

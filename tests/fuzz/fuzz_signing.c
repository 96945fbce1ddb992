/*
 * fuzz_signing.c - libFuzzer target over the signed-state envelope decoder
 * (tools/signing, docs/security.md) and the follower's authentication gate.
 *
 * Input: [mode:1][message bytes]. The harness trusts one fixed key (from a fixed seed).
 * mode & 1 = 0: the bytes as they are (signature checks refuse nearly all of them:
 * this covers signing_parse() and the refusal paths); mode & 1 = 1: the harness first
 * signs the bytes with the trusted key (over all but the last 64, which become the
 * signature), so mutations reach the sender, counter, window and inner-state paths.
 * Each message is offered twice (the second is a replay) to the gate and, if passed,
 * to follower_on_state(). Invariants: a passed message parses, its inner state lies
 * within the message, a repeat is never passed, the counters add up.
 */
#include <sodium.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "follower_auth.h"
#include "follower_core.h"
#include "signing.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check(int ok, const char *what)
{
    if (!ok) {
        fprintf(stderr, "fuzz_signing: invariant violated: %s\n", what);
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static signing_keypair_t kp;
    static int ready = 0;
    static uint8_t msg[SIGNING_MAX_ENVELOPE + 256];
    follower_auth_t a;
    follower_t f;
    follower_config_t cfg;
    follower_auth_pass_t pass;
    signing_envelope_t e;
    size_t len;
    int k, passed = 0;
    if (!ready) {
        uint8_t seed[32];
        memset(seed, 7, sizeof seed);
        check(signing_init() == 0, "sodium_init");
        check(crypto_sign_seed_keypair(kp.pub.pk, kp.sk, seed) == 0, "seed keypair");
        kp.pub.key_id = signing_key_id(kp.pub.pk);
        ready = 1;
    }
    if (size < 1 || size - 1 > sizeof msg) return 0;
    len = size - 1;
    memcpy(msg, data + 1, len);
    if ((data[0] & 1u) && len >= SIGNING_SIG_BYTES) {
        crypto_sign_detached(msg + len - SIGNING_SIG_BYTES, NULL, msg, len - SIGNING_SIG_BYTES, kp.sk);
    }
    follower_auth_init(&a, 1);
    a.quiet = 1;
    check(signing_trust_add(&a.trust[FOLLOWER_SRC_LEADER], &kp.pub) == 0, "trust");
    follower_config_default(&cfg);
    cfg.controller = FLOCK_ROLL_COMMAND_T_CONTROLLER_PURSUIT;
    check(follower_init(&f, &cfg, NULL) == FLOCK_OK, "init");
    for (k = 0; k < 2; k++) {
        const int64_t now = (data[0] & 2u) ? -1 : 1700000000000000LL;
        if (follower_auth_check(&a, FOLLOWER_SRC_LEADER, msg, len, 0, now, "FUZZ", &pass)) {
            check(k == 0, "a repeated message passed");
            check(signing_parse(msg, len, &e) == 0, "passed but does not parse");
            check(pass.is_signed && pass.data == e.state && pass.len == e.state_len, "inner state");
            check((const uint8_t *)pass.data >= msg && (const uint8_t *)pass.data + pass.len <= msg + len,
                  "inner state outside the message");
            (void)follower_on_state(&f, FOLLOWER_SRC_LEADER, pass.data, pass.len, now);
            passed++;
        }
    }
    check(a.n_rejected + passed == 2, "counters");
    check(a.n_signed_ok == passed, "accepted count");
    return 0;
}

#ifdef FLOCK_FUZZ_REPLAY
/* Without libFuzzer (ctest signing.fuzz_replay): every file in the directories given, as it is
 * and with each of its bytes flipped in turn (each bit 0 and 7), through the target. */
#include <dirent.h>

static void run_mutations(const uint8_t *buf, size_t n)
{
    static uint8_t m[SIGNING_MAX_ENVELOPE + 257];
    size_t i;
    int bit;
    if (n > sizeof m) return;
    LLVMFuzzerTestOneInput(buf, n);
    for (i = 0; i < n; i++) {
        for (bit = 0; bit < 8; bit += 7) {
            memcpy(m, buf, n);
            m[i] ^= (uint8_t)(1u << bit);
            LLVMFuzzerTestOneInput(m, n);
        }
    }
}

int main(int argc, char **argv)
{
    int a, files = 0;
    for (a = 1; a < argc; a++) {
        DIR *d = opendir(argv[a]);
        struct dirent *e;
        if (d == NULL) {
            fprintf(stderr, "fuzz_signing_replay: cannot open %s\n", argv[a]);
            return 1;
        }
        while ((e = readdir(d)) != NULL) {
            char path[1024];
            uint8_t buf[SIGNING_MAX_ENVELOPE + 257];
            size_t n;
            FILE *fp;
            if (e->d_name[0] == '.') continue;
            snprintf(path, sizeof path, "%s/%s", argv[a], e->d_name);
            fp = fopen(path, "rb");
            if (fp == NULL) continue;
            n = fread(buf, 1, sizeof buf, fp);
            fclose(fp);
            run_mutations(buf, n);
            files++;
        }
        closedir(d);
    }
    printf("fuzz_signing_replay: %d inputs and their one-byte mutations, no invariant violated\n", files);
    return files > 0 ? 0 : 1;
}
#endif

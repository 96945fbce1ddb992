/*
 * flock-keygen - writes an Ed25519 key pair for signed aircraft state: BASE.key
 * (secret, mode 0600) and BASE.pub, and prints the public key's id. See
 * docs/security.md and docs/man/flock-keygen.1.
 */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "flock/host/exit.h"
#include "signing.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: flock-keygen [--force] BASE\n"
            "       flock-keygen --id FILE.pub\n"
            "\n"
            "Writes a new Ed25519 key pair: BASE.key (secret, mode 0600) and BASE.pub, and prints\n"
            "the key id (16 hex digits). Existing files are kept unless --force.\n"
            "--id prints the id of an existing public key.\n"
            "Exit status: 0 done, 1 no key could be generated, 2 bad usage, 3 the public key cannot\n"
            "be read, 4 a key file cannot be written (docs/architecture.md).\n");
}

int main(int argc, char **argv)
{
    signing_keypair_t kp;
    signing_public_t pub;
    char err[600] = "", hex[17];
    int force = 0, argi = 1;
    if (argc >= 2 && (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0)) {
        usage(stdout);
        return 0;
    }
    if (signing_init() != 0) {
        fprintf(stderr, "flock-keygen: libsodium cannot be initialised\n");
        return HOST_EXIT_FAILURE;
    }
    if (argc == 3 && strcmp(argv[1], "--id") == 0) {
        if (signing_read_public(argv[2], &pub, err, sizeof err) != 0) {
            fprintf(stderr, "flock-keygen: %s\n", err);
            return HOST_EXIT_BAD_INPUT;
        }
        signing_key_id_hex(pub.key_id, hex);
        printf("%s\n", hex);
        return HOST_EXIT_OK;
    }
    if (argi < argc && strcmp(argv[argi], "--force") == 0) {
        force = 1;
        argi++;
    }
    if (argc - argi != 1 || argv[argi][0] == '\0' || argv[argi][0] == '-') {
        usage(stderr);
        return HOST_EXIT_USAGE;
    }
    umask(077);
    if (signing_generate(&kp) != 0) {
        fprintf(stderr, "flock-keygen: cannot generate a key\n");
        return HOST_EXIT_FAILURE;
    }
    if (signing_write_keypair(argv[argi], &kp, force, err, sizeof err) != 0) {
        fprintf(stderr, "flock-keygen: %s\n", err);
        return HOST_EXIT_IO;
    }
    signing_key_id_hex(kp.pub.key_id, hex);
    printf("%s\n", hex);
    fprintf(stderr, "flock-keygen: wrote %s.key (secret, 0600) and %s.pub, key id %s\n", argv[argi],
            argv[argi], hex);
    return 0;
}

/*
 * flock-inspect - look into a flock policy table: what it holds (info),
 * whether it is intact and equals the generator's F0 (verify), what it
 * decides for a state (query), pictures of its (z1, z2) slices (slice),
 * how its actions and bytes are spread (stats), how two tables differ
 * (diff), and its contents as CSV or HDF5 (export).
 */
#include <stdio.h>
#include <string.h>

#include "inspect.h"

typedef struct subcommand {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} subcommand_t;

static const subcommand_t subcommands[] = {
    {"info", cmd_info, "format, grid, parameters, seed, config hash, sizes, checksum"},
    {"verify", cmd_verify, "decode every entry, check the checksum; --against policy.h5"},
    {"query", cmd_query, "the command for a relative state or a leader/follower pair"},
    {"slice", cmd_slice, "PNG picture (or --ascii) of a (z1, z2) slice"},
    {"stats", cmd_stats, "share of each action, bytes per block"},
    {"diff", cmd_diff, "how many and which states two tables decide differently"},
    {"export", cmd_export, "a slice or the whole table as CSV or HDF5"},
};
#define N_SUBCOMMANDS (sizeof subcommands / sizeof subcommands[0])

static void usage(FILE *out)
{
    size_t i;
    fputs("usage: flock-inspect SUBCOMMAND [OPTIONS] FILE...\n"
          "       flock-inspect SUBCOMMAND --help\n"
          "       flock-inspect --version\n"
          "\n"
          "Looks into a flock policy table (the compact table flockgen writes).\n"
          "\n"
          "subcommands:\n",
          out);
    for (i = 0; i < N_SUBCOMMANDS; i++) {
        fprintf(out, "  %-8s %s\n", subcommands[i].name, subcommands[i].summary);
    }
    fputs("\n"
          "--json works with info, query, stats and diff (and slice -o).\n"
          "Exit status: 0 ok, 1 a check failed or differences were found, 2 usage error,\n"
          "3 an input file is unreadable, not a table, truncated or corrupt (or an output\n"
          "cannot be written). See flock-inspect(1).\n",
          out);
}

int main(int argc, char **argv)
{
    size_t i;
    if (argc < 2) {
        usage(stderr);
        return HOST_EXIT_USAGE;
    }
    if (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0) {
        usage(stdout);
        return HOST_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0 || strcmp(argv[1], "-V") == 0) {
        printf("flock-inspect %s\n", FLOCK_VERSION_STRING);
        return HOST_EXIT_OK;
    }
    if (strcmp(argv[1], "help") == 0) {
        if (argc < 3) {
            usage(stdout);
            return HOST_EXIT_OK;
        }
        for (i = 0; i < N_SUBCOMMANDS; i++) {
            if (strcmp(argv[2], subcommands[i].name) == 0) {
                char *sub_argv[3];
                char help[] = "--help";
                sub_argv[0] = argv[2];
                sub_argv[1] = help;
                sub_argv[2] = NULL;
                return subcommands[i].run(2, sub_argv);
            }
        }
        inspect_error(NULL, "no subcommand '%s' (see 'flock-inspect --help')", argv[2]);
        return HOST_EXIT_USAGE;
    }
    for (i = 0; i < N_SUBCOMMANDS; i++) {
        if (strcmp(argv[1], subcommands[i].name) == 0) {
            return subcommands[i].run(argc - 1, argv + 1);
        }
    }
    inspect_error(NULL, "no subcommand '%s' (see 'flock-inspect --help')", argv[1]);
    return HOST_EXIT_USAGE;
}

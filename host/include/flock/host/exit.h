/*
 * exit.h - the exit status of every flock program (C, C++ and Python alike;
 * docs/architecture.md has the table, each man page its EXIT STATUS).
 *
 * The codes say who has to act:
 *   0 HOST_EXIT_OK        done (a check passed, a run ended normally)
 *   1 HOST_EXIT_FAILURE   the program ran and the result is "no": a check
 *                         failed, tables differ, a run failed at run time
 *                         (a follower process died, an analysis failed)
 *   2 HOST_EXIT_USAGE     the command line is wrong: unknown option, a
 *                         missing or malformed value, a number out of range,
 *                         options that contradict each other; nothing ran
 *   3 HOST_EXIT_BAD_INPUT an input file is missing, unreadable or invalid:
 *                         a policy table, policy.h5, a configuration, a key,
 *                         the replay state; nothing ran
 *   4 HOST_EXIT_IO        the environment failed: an output cannot be
 *                         written, LCM or a serial/UDP link cannot be opened
 * 2 for usage is what getopt-style tools and CLI11 programs conventionally
 * use; 1 stays the plain "failed" of shell idiom (cmp, diff, grep).
 * Every refusal prints one line on stderr, "<program>: <what is wrong>".
 */
#ifndef FLOCK_HOST_EXIT_H
#define FLOCK_HOST_EXIT_H

#define HOST_EXIT_OK 0
#define HOST_EXIT_FAILURE 1
#define HOST_EXIT_USAGE 2
#define HOST_EXIT_BAD_INPUT 3
#define HOST_EXIT_IO 4

#endif /* FLOCK_HOST_EXIT_H */

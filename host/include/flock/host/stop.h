/*
 * stop.h - "stop requested" by SIGINT or SIGTERM.
 *
 * host_stop_on_signals() installs one handler for both signals that only
 * sets a flag; a program's main loop polls host_stop_requested() and ends
 * cleanly. The handler is installed without SA_RESTART, so a blocking wait
 * (poll, lcm_handle_timeout) returns early with EINTR and the loop sees the
 * flag at once.
 */
#ifndef FLOCK_HOST_STOP_H
#define FLOCK_HOST_STOP_H

#ifdef __cplusplus
extern "C" {
#endif

/* Installs the handler for SIGINT and SIGTERM. Returns 0, or -1 (errno set). */
int host_stop_on_signals(void);

/* 1 once SIGINT or SIGTERM has arrived (or host_request_stop() was called), else 0. */
int host_stop_requested(void);

/* Sets the flag as a signal would (async-signal-safe). */
void host_request_stop(void);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_HOST_STOP_H */

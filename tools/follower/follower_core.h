/*
 * follower_core.h - the decision logic of flock-follower, without any I/O.
 *
 * The node (follower_main.c) feeds raw LCM message bytes and decision instants
 * into a flock_follower_t; this file decides what is used and what is sent.
 * Keeping it free of sockets and clocks lets the tests and the fuzz target
 * drive it directly.
 *
 * Per message (flock_follower_on_state()): decode, then plausibility checks in
 * this order, each failure counted by reason and the message dropped:
 *   REJECT_DECODE    bytes do not decode as flock.aircraft_state_t
 *   REJECT_ID        aircraft_id is not the one expected on that channel
 *   REJECT_NONFINITE NaN or inf in a field that the VALID_* bits mark as used,
 *                    or a required field not marked valid
 *   REJECT_RANGE     a value outside its physical range (see flock_follower_config_t)
 *   REJECT_TIME      utime <= 0, later than now + max_future_us, earlier than
 *                    now - max_past_us, or not newer than the last accepted one
 *   REJECT_JUMP      moved further than max_speed_mps * dt + jump_margin_m
 *                    since the last accepted state (only checked while that
 *                    state is younger than the leader timeout)
 *
 * Per decision instant t (flock_follower_decide()), in this order:
 *   no own state, or own state older than own_timeout_us -> MODE_NO_OWN_STATE:
 *       not an instruction ("keep your setpoint"): roll_cmd_rad repeats the last
 *       command sent (0 if none yet) and is not the reference of the rate limit.
 *   no leader state, or older than leader_timeout_us -> MODE_LEADER_STALE:
 *       move one 10 deg step per decision towards lost_roll_rad (a gentle
 *       loiter turn by default) and keep it; flocking resumes by itself at the
 *       first decision after a plausible leader message arrives.
 *   otherwise the leader's last state is dead-reckoned to t (constant airspeed
 *       and roll: a circular arc), the own state too, and the controller runs:
 *       table   flock_table_decide(); if (z1, z2) lies outside the table's grid
 *               -> MODE_OUT_OF_GRID: the pursuit law aimed at the leader itself.
 *       pursuit the baseline law (flock_pursuit_roll()).
 * Every command is finally put through flock_follower_limit(): a member of the
 * command set (grid axis z4) at most one step (10 deg) from the previous
 * command. After a restart the previous command is the autopilot's current
 * setpoint (roll_cmd_rad of the own state), so a restart never steps either.
 *
 * Cost: no allocation after init; a decision is one table lookup plus a few
 * hundred floating-point operations.
 */
#ifndef FLOCK_FOLLOWER_CORE_H
#define FLOCK_FOLLOWER_CORE_H

#include <stddef.h>
#include <stdint.h>

#include "flock/flock.h"
#include "flock/model.h"
#include "flock/table.h"
#include "flock/flock_aircraft_state_t.h"
#include "flock/flock_roll_command_t.h"

#ifdef __cplusplus
extern "C" {
#endif

#define FLOCK_FOLLOWER_N_REJECT 6

/* Which controller computes the command. */
#define FLOCK_CONTROLLER_TABLE 0
#define FLOCK_CONTROLLER_PURSUIT 1

/* Result of flock_follower_on_state(): accepted, or -(1 + REJECT_* reason). */
#define FLOCK_FOLLOWER_ACCEPTED 0

/* Which stream a state message came in on. */
#define FLOCK_FOLLOWER_SRC_LEADER 0
#define FLOCK_FOLLOWER_SRC_OWN 1

typedef struct flock_follower_config {
    int32_t self_id;          /* own aircraft id */
    int32_t leader_id;        /* leader's aircraft id */
    int controller;           /* FLOCK_CONTROLLER_* */
    float step_s;             /* decision period, s (2) */
    int64_t leader_timeout_us;/* leader data older than this is stale (6 s) */
    int64_t own_timeout_us;   /* own state older than this is missing (3 s) */
    int64_t max_future_us;    /* accepted timestamps at most this far ahead of now (2.5 s) */
    int64_t max_past_us;      /* ... and at most this far behind (60 s) */
    float max_speed_mps;      /* plausibility: fastest believable ground speed (30) */
    float jump_margin_m;      /* plausibility: slack on the jump test, m (25) */
    float max_airspeed_mps;   /* REJECT_RANGE above this airspeed (60) */
    float min_airspeed_mps;   /* REJECT_RANGE below it (3) */
    float max_abs_roll_rad;   /* REJECT_RANGE beyond this roll or roll command (80 deg) */
    float lost_roll_rad;      /* roll held while the leader is stale (-10 deg: left loiter) */
    /* baseline pursuit law (see flock_pursuit_roll()) */
    float pursuit_gain;       /* roll per heading error, rad/rad (0.75) */
    float pursuit_lead_s;     /* aim this far ahead of the leader's position, s (12) */
    float pursuit_blend_m;    /* beyond this distance from the slot, pure pursuit (60) */
} flock_follower_config_t;

/* Fills cfg with the defaults given in parentheses above. */
void flock_follower_config_default(flock_follower_config_t *cfg);

typedef struct flock_follower_stream {
    int have;                   /* an accepted state exists */
    flock_aircraft_state_t last;/* last accepted state */
} flock_follower_stream_t;

typedef struct flock_follower {
    flock_follower_config_t cfg;
    const flock_table_t *table; /* NULL allowed for the pursuit controller */
    flock_grid_t grid;          /* the command set and grid (table's, or the paper's) */
    flock_cost_params_t cost;   /* for cost_g in the status */
    flock_follower_stream_t leader;
    flock_follower_stream_t own;
    int have_prev_cmd;
    float prev_cmd_rad;         /* last command published */
    int32_t rejected[FLOCK_FOLLOWER_N_REJECT];
    int32_t n_rejected;
    int32_t n_stale;
    int64_t n_decisions;
} flock_follower_t;

/*
 * Sets up f. table may be NULL only for the pursuit controller (then the
 * paper's grid and Table I cost are used). The table must outlive f.
 * Returns FLOCK_OK or FLOCK_EINVAL.
 */
int flock_follower_init(flock_follower_t *f, const flock_follower_config_t *cfg,
                        const flock_table_t *table);

/*
 * Offers the raw bytes of one LCM message received on the leader's
 * (src = FLOCK_FOLLOWER_SRC_LEADER) or the own state channel. now_us is the
 * node's notion of the current time (wall clock, or in lock-step the next
 * decision instant), or a negative value when unknown (then only the
 * monotonicity and jump tests apply to time). Returns FLOCK_FOLLOWER_ACCEPTED
 * or -(1 + reason) with reason a FLOCK_ROLL_COMMAND_T_REJECT_* value; the
 * counters are updated either way. Never reads beyond len.
 */
int flock_follower_on_state(flock_follower_t *f, int src, const void *data, size_t len,
                            int64_t now_us);

/*
 * Decides the command for instant t_us (the lock-step tick or the timer) and
 * fills out completely (utime = t_us, step). Returns FLOCK_OK.
 */
int flock_follower_decide(flock_follower_t *f, int64_t t_us, int64_t step,
                          flock_roll_command_t *out);

/*
 * Fills out as the MODE_STARTING message a node sends once when it is up.
 */
void flock_follower_starting(const flock_follower_t *f, int64_t t_us, flock_roll_command_t *out);

/*
 * The final guard on every command: the value of the command set (grid axis
 * z4) nearest to desired_rad among those at most one step from prev_rad's own
 * nearest value. Non-finite desired_rad gives prev's value.
 */
float flock_follower_limit(const flock_grid_t *grid, float prev_rad, float desired_rad);

/*
 * Dead-reckons state s (its utime) to t_us: constant airspeed and roll, so a
 * circular arc (psi' = -(g/s) tan(phi)); |t - utime| capped at 30 s.
 */
void flock_dead_reckon(const flock_aircraft_state_t *s, int64_t t_us, flock_aircraft_state_t *out);

/*
 * The baseline pursuit law (documented in docs/follower.md). It aims at the
 * slot point (slot_z1_m, slot_z2_m) in the leader's heading frame, moved
 * lead_s ahead along the leader's velocity; far from it (beyond blend_m) it
 * flies straight at it, near it the desired heading blends into the leader's.
 * roll = leader roll - gain * wrap(desired heading - own heading), clamped to
 * +-30 deg (the caller quantizes and rate-limits). Returns the roll in rad.
 */
float flock_pursuit_roll(const flock_aircraft_t *leader, const flock_aircraft_t *self,
                         float slot_z1_m, float slot_z2_m, float gain, float lead_s,
                         float blend_m);

/* Converts a message to the runtime's aircraft struct (positions to float). */
void flock_follower_to_aircraft(const flock_aircraft_state_t *s, flock_aircraft_t *a);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_FOLLOWER_CORE_H */

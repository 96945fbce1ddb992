/*
 * policy_meta.h - the one list of a policy's metadata fields: what policy.h5
 * stores under /params (docs/policy-h5.md) and the table header carries
 * (docs/table-format.md) besides the grid.
 *
 * FLOCK_POLICY_PARAMS(X) calls X once per field, in the order of /params:
 *
 *   X(scope, group, name, type, unit, table_offset, limit, max, meaning)
 *
 *   scope         T: in policy.h5 and in the table header; P: policy.h5 only;
 *                 Z: in the table header, and in policy.h5 only when not 0 (a file
 *                 without it reads 0, so fields added later leave old files valid and
 *                 new files without them byte-identical)
 *   group         COST: a member of flock_cost_params_t (`.cost.name`); TOP: `.name`
 *   name          the /params attribute, the struct member and the JSON key
 *   type          F32, F64 (IEEE 754), U32, U64, X64 (a uint64 shown in hex)
 *   unit          SI unit, "" for counts and identifiers
 *   table_offset  FLOCK_TBL_OFF_* of the field in the table header (0 for scope P)
 *   limit, max    what a valid value is:
 *                   COST    checked together by flock_cost_params_validate()
 *                           (0 <= a_m <= b_m <= FLOCK_MAX_ABS_POSITION_M, beta_per_m >= 0,
 *                           0 <= slot_width_rad <= 2 pi, |slot_bearing_rad| <= pi, finite)
 *                   POS     (0, max]      NONNEG  [0, max]
 *                   MIN1    >= 1          BOOL    0 or 1          ANY  every value
 *                   UPTO    an integer in [0, max]
 *   meaning       one line for people
 *
 * Everything that names these fields is expanded from this list: the struct
 * below (and flockgen::TableMeta, which is it), the runtime's table header
 * decoder (runtime/src/table.c), the table writer, the policy.h5 reader and
 * writer (policy-files/), and flock-inspect's printing and comparisons.
 * To add a field: one line here, its offset in flock/table_format.h (scope T),
 * its row in docs/policy-h5.md and docs/table-format.md.
 *
 * No HDF5 and no code here: the runtime includes it as it is.
 */
#ifndef FLOCK_POLICY_META_H
#define FLOCK_POLICY_META_H

#include <stdint.h>

#include "flock/model.h"
#include "flock/table_format.h"

/* clang-format off */
#define FLOCK_POLICY_PARAMS(X) \
    X(T, COST, a_m,                F32, "m",     FLOCK_TBL_OFF_A_M,                COST,   0, "cost: inner radius of the annulus") \
    X(T, COST, b_m,                F32, "m",     FLOCK_TBL_OFF_B_M,                COST,   0, "cost: outer radius of the annulus") \
    X(T, COST, beta_per_m,         F32, "1/m",   FLOCK_TBL_OFF_BETA_PER_M,         COST,   0, "cost: decay of the heading term") \
    X(Z, COST, slot_bearing_rad,   F32, "rad",   FLOCK_TBL_OFF_SLOT_BEARING_RAD,   COST,   0, "cost: bearing of the slot's centre from the leader's heading") \
    X(Z, COST, slot_width_rad,     F32, "rad",   FLOCK_TBL_OFF_SLOT_WIDTH_RAD,     COST,   0, "cost: width of the slot, 0 for none (the whole annulus)") \
    X(T, TOP,  airspeed_mean_mps,  F64, "m/s",   FLOCK_TBL_OFF_AIRSPEED_MEAN_MPS,  POS,    FLOCK_TBL_MAX_AIRSPEED_MPS, "mean airspeed s_bar") \
    X(T, TOP,  airspeed_sigma_mps, F64, "m/s",   FLOCK_TBL_OFF_AIRSPEED_SIGMA_MPS, NONNEG, FLOCK_TBL_MAX_AIRSPEED_MPS, "airspeed standard deviation sigma_s") \
    X(T, TOP,  step_s,             F64, "s",     FLOCK_TBL_OFF_STEP_S,             POS,    FLOCK_TBL_MAX_STEP_S, "decision step") \
    X(T, TOP,  gravity_mps2,       F64, "m/s^2", FLOCK_TBL_OFF_GRAVITY_MPS2,       POS,    FLOCK_TBL_MAX_GRAVITY_MPS2, "gravity g") \
    X(T, TOP,  horizon_k,          U32, "",      FLOCK_TBL_OFF_HORIZON_K,          MIN1,   0, "horizon K, number of stages") \
    X(T, TOP,  samples_np,         U32, "",      FLOCK_TBL_OFF_SAMPLES_NP,         MIN1,   0, "samples Np as configured") \
    X(P, TOP,  mirror,             U32, "",      0,                                BOOL,   0, "1 if every sample was also used mirrored") \
    X(T, TOP,  seed,               U64, "",      FLOCK_TBL_OFF_SEED,               ANY,    0, "the solver seed") \
    X(T, TOP,  config_hash,        X64, "",      FLOCK_TBL_OFF_CONFIG_HASH,        ANY,    0, "FNV-1a 64 of the canonical configuration") \
    X(Z, TOP,  leader_model,       U32, "",      FLOCK_TBL_OFF_LEADER_MODEL,       UPTO,   FLOCK_TBL_MAX_LEADER_MODEL, "leader command model: 0 uniform, 1 one row for every command, 2 per-command rows") \
    X(Z, TOP,  leader_model_hash,  X64, "",      FLOCK_TBL_OFF_LEADER_MODEL_HASH,  ANY,    0, "FNV-1a 64 of the leader's probabilities (docs/model.md), 0 for uniform")
/* clang-format on */

/* Helpers for expanding the list. */
#define FLOCK_PM_CTYPE_F32 float
#define FLOCK_PM_CTYPE_F64 double
#define FLOCK_PM_CTYPE_U32 uint32_t
#define FLOCK_PM_CTYPE_U64 uint64_t
#define FLOCK_PM_CTYPE_X64 uint64_t
#define FLOCK_PM_CTYPE(type) FLOCK_PM_CTYPE_##type

/* The member of a struct with the field names (flock_policy_meta_t, flock_table_t). */
#define FLOCK_PM_MEMBER_COST(name) cost.name
#define FLOCK_PM_MEMBER_TOP(name) name
#define FLOCK_PM_MEMBER(group, name) FLOCK_PM_MEMBER_##group(name)

/* FLOCK_PM_IF_TABLE(scope, code): code for the fields the table header carries, else nothing. */
#define FLOCK_PM_IF_TABLE_T(...) __VA_ARGS__
#define FLOCK_PM_IF_TABLE_Z(...) __VA_ARGS__
#define FLOCK_PM_IF_TABLE_P(...)
#define FLOCK_PM_IF_TABLE(scope, ...) FLOCK_PM_IF_TABLE_##scope(__VA_ARGS__)

#define FLOCK_PM_DECLARE_COST(type, name)
#define FLOCK_PM_DECLARE_TOP(type, name) FLOCK_PM_CTYPE(type) name;
#define FLOCK_PM_DECLARE_(scope, group, name, type, ...) FLOCK_PM_DECLARE_##group(type, name)

#ifdef __cplusplus
extern "C" {
#endif

/*
 * A policy's metadata: its grid and the fields of FLOCK_POLICY_PARAMS. The
 * members have the names of the list, as in flock_table_t (which holds the
 * scope-T fields under the same names), so code expanded from the list works
 * on both. Fields of scope P are 0 where there is no policy.h5.
 */
typedef struct flock_policy_meta {
    flock_grid_t grid;
    flock_cost_params_t cost; /* the COST fields */
    FLOCK_POLICY_PARAMS(FLOCK_PM_DECLARE_)
} flock_policy_meta_t;

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_POLICY_META_H */

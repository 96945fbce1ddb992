/*
 * fuzz_table.c - libFuzzer target over the policy table reader: open, lookup,
 * block introspection and the full decide() path.
 *
 * Each input is tried twice: as given (exercising magic, sizes and the CRC),
 * and with its CRC recomputed, so that mutations reach the header, index and
 * payload checks behind the CRC. The last 52 bytes of the input, read as 13
 * floats, are the two aircraft states and the previous command for decide();
 * where decide() succeeds, the cost of the header's slot is checked too.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "flock/crc32.h"
#include "flock/model.h"
#include "flock/table.h"
#include "flock/table_format.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/*
 * The cost with the header's slot (docs/model.md, "The cost"): g finite and >= 0; the distance to
 * the slot at least that to the whole annulus (the slot lies in it), at most rho + b, to float
 * rounding of values up to 1e6 m.
 */
static void slot_check(const flock_cost_params_t *cost, float z1, float z2, float g)
{
    flock_cost_params_t annulus = *cost;
    float d = -1.0f, d_annulus = -1.0f;
    const float rho = sqrtf(z1 * z1 + z2 * z2), tol = 1e-5f * (rho + cost->b_m) + 1e-3f;
    annulus.slot_width_rad = 0.0f;
    if (!(g >= 0.0f && g <= 1e7f) || flock_slot_distance(cost, z1, z2, &d) != FLOCK_OK ||
        flock_slot_distance(&annulus, z1, z2, &d_annulus) != FLOCK_OK) {
        abort();
    }
    if (!(d >= 0.0f && d >= d_annulus - tol && d <= rho + cost->b_m + tol)) {
        abort();
    }
}

static void exercise(const uint8_t *buf, size_t size, const uint8_t *tail)
{
    flock_table_t t;
    uint32_t i;
    uint32_t blocks = 0;
    int8_t a;
    if (flock_table_open(&t, buf, size) != FLOCK_OK) {
        return;
    }
    /* Lookups: all states of a small table, else a spread of them. */
    if (t.n_states <= 100000u) {
        for (i = 0; i < t.n_states; ++i) {
            if (flock_table_action(&t, i, &a) != FLOCK_OK || a < -1 || a > 1) {
                abort();
            }
        }
    } else {
        for (i = 0; i < 4096u; ++i) {
            const uint32_t f = (uint32_t)(((uint64_t)i * 2654435761u) % t.n_states);
            if (flock_table_action(&t, f, &a) != FLOCK_OK || a < -1 || a > 1) {
                abort();
            }
        }
    }
    if (flock_table_action(&t, t.n_states, &a) != FLOCK_EINVAL) {
        abort();
    }
    (void)flock_table_block_count(&t, &blocks);
    for (i = 0; i < blocks && i < 4096u; ++i) {
        uint32_t first, n, off, bytes;
        if (flock_table_block_info(&t, i, &first, &n, &off, &bytes) != FLOCK_OK ||
            (uint64_t)off + bytes > t.file_bytes) {
            abort();
        }
    }
    if (tail != NULL) {
        float v[13];
        flock_aircraft_t leader, follower;
        flock_decision_t d;
        int st;
        memcpy(v, tail, sizeof v);
        leader.x_m = v[0];
        leader.y_m = v[1];
        leader.heading_rad = v[2];
        leader.roll_rad = v[3];
        leader.airspeed_mps = v[4];
        leader.roll_cmd_rad = v[5];
        follower.x_m = v[6];
        follower.y_m = v[7];
        follower.heading_rad = v[8];
        follower.roll_rad = v[9];
        follower.airspeed_mps = v[10];
        follower.roll_cmd_rad = v[11];
        st = flock_table_decide(&t, &leader, &follower, v[12], &d);
        if (st >= 0 && (d.action < -1 || d.action > 1 || d.flat >= t.n_states)) {
            abort();
        }
        if (st >= 0) {
            slot_check(&t.cost, d.z[FLOCK_Z1], d.z[FLOCK_Z2], d.cost_g);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *tail = size >= 52u ? data + size - 52u : NULL;
    uint8_t *copy;
    exercise(data, size, tail);
    /* Same bytes with a correct CRC (where the claimed size fits the input). */
    if (size >= FLOCK_TBL_HEADER_BYTES + FLOCK_TBL_CRC_BYTES) {
        const uint32_t n = le32(data + FLOCK_TBL_OFF_FILE_BYTES);
        if (n >= FLOCK_TBL_HEADER_BYTES + FLOCK_TBL_CRC_BYTES && n <= size) {
            uint32_t crc = 0u;
            copy = (uint8_t *)malloc(size);
            if (copy == NULL) {
                return 0;
            }
            memcpy(copy, data, size);
            (void)flock_crc32(&crc, copy, n - FLOCK_TBL_CRC_BYTES);
            copy[n - 4u] = (uint8_t)crc;
            copy[n - 3u] = (uint8_t)(crc >> 8);
            copy[n - 2u] = (uint8_t)(crc >> 16);
            copy[n - 1u] = (uint8_t)(crc >> 24);
            exercise(copy, size, tail);
            free(copy);
        }
    }
    return 0;
}

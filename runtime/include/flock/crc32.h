/*
 * crc32.h - CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the same
 * checksum as zlib's crc32(), so a writer can cross-check with zlib.
 *
 * Cost: no allocation, 64-byte constant table (nibble-wise), stack < 32 B,
 * about two table reads per input byte.
 *
 * Example (one shot, equal to zlib's crc32(0, data, size)):
 *   uint32_t crc = 0;
 *   flock_crc32(&crc, data, size);
 */
#ifndef FLOCK_CRC32_H
#define FLOCK_CRC32_H

#include <stddef.h>
#include <stdint.h>

#include "flock/flock.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Updates the running CRC *crc with size bytes at data. Start with *crc = 0;
 * the value after the last call is the CRC of all the bytes passed, in order.
 * Returns FLOCK_OK, or FLOCK_EINVAL (crc NULL, or data NULL with size > 0;
 * *crc untouched).
 */
int flock_crc32(uint32_t *crc, const void *data, size_t size);

#ifdef __cplusplus
}
#endif

#endif /* FLOCK_CRC32_H */

/*
 * table_bytes.h - little-endian reads at any alignment for the table reader's
 * files (internal; compilers fold each into one load).
 */
#ifndef FLOCK_TABLE_BYTES_H
#define FLOCK_TABLE_BYTES_H

#include <stdint.h>

static inline uint32_t tbl_rd16(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8);
}

static inline uint32_t tbl_rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* Entry i of an array of 2- or 4-byte values. */
static inline uint32_t tbl_rd_width(const uint8_t *p, uint32_t width, uint32_t i)
{
    return width == 2u ? tbl_rd16(p + 2u * i) : tbl_rd32(p + 4u * i);
}

#endif /* FLOCK_TABLE_BYTES_H */

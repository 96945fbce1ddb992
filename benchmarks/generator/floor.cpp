// floor.cpp - the vectorised gather floor: the solver's loop structure and
// memory pattern (same value array, same target slices per sample, same tile
// of points), with the rounding and index arithmetic replaced by indices
// loaded from a precomputed table. Nothing can gather-accumulate faster.
#include "floor.hpp"

#include <algorithm>

namespace flockbench {

void gather_floor(const float* v, const int32_t* idx, uint32_t n_padded, const uint32_t* bases, uint32_t samples,
                  float* out, float* acc)
{
    constexpr uint32_t kTile = 128;
    for (uint32_t p0 = 0; p0 < n_padded; p0 += kTile) {
        for (uint32_t p = 0; p < kTile; ++p) acc[p] = 0.0f;
        const int32_t* tidx = idx + p0;
        for (uint32_t i = 0; i < samples; ++i) {
            const float* vt = v + bases[i];
#pragma omp simd
            for (uint32_t p = 0; p < kTile; ++p) acc[p] += vt[tidx[p]];
        }
        for (uint32_t p = 0; p < kTile; ++p) out[p0 + p] = acc[p];
    }
}

}  // namespace flockbench

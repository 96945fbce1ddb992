// floor.hpp - see floor.cpp.
#pragma once
#include <cstdint>

namespace flockbench {
/// out[p] = sum_i v[bases[i] + idx[p]] for p < n_padded (a multiple of 128).
void gather_floor(const float* v, const int32_t* idx, uint32_t n_padded, const uint32_t* bases, uint32_t samples,
                  float* out, float* acc);
}

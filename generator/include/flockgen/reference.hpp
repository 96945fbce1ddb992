// reference.hpp - the plain per-state Bellman backup, in double precision.
//
// Used by the audit test and the benchmark to check the fast solver. It does
// the textbook computation for one state and knows nothing of slices or
// affine maps: z from the grid, z' by the formulas of docs/model.md in
// double, q(z') with the runtime's flock_quantize(), V_{k+1} looked up by the
// runtime's flat index, the mean in double.
//
// `slack` reports, per action, how far the result may legitimately differ
// from a float implementation: for every sample whose z' lies within 1e-3
// grid steps of a rounding boundary, |V(one side) - V(other side)| / N.
#pragma once

#include <cstdint>

#include "flock/model.h"
#include "flockgen/samples.hpp"

namespace flockgen {

struct ReferenceBackup {
    uint32_t actions = 0;
    int8_t offset[3] = {0, 0, 0};
    double q[3] = {0, 0, 0};      ///< expected V_{k+1} after action a
    double slack[3] = {0, 0, 0};  ///< boundary tolerance of q[a]
    double v = 0.0;               ///< g + min q
    int8_t f = 0;                 ///< argmin offset (tie-break 0, -1, +1)
};

ReferenceBackup reference_backup(const flock_grid_t& grid, const flock_cost_params_t& cost,
                                 const SampleSet& samples, const float* v_next,
                                 const uint32_t idx[FLOCK_DIMS]);

}  // namespace flockgen

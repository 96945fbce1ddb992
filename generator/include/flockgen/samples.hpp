// samples.hpp - the transition sample set (common random numbers).
//
// One sample i fixes everything random about a 2 s step for both aircraft:
// the follower's and the leader's airspeed ~ N(s_bar, sigma_s^2) (clipped to
// >= 0.25 s_bar), one error trajectory per family for each aircraft, and one
// uniform draw that picks the leader's next command from the leader command
// model. The set is drawn once and reused for every state, so the outcome of
// sample i only depends on (command, family): it is tabulated here, per
// aircraft, as a StepOutcome for every command index c and family f.
//
// Mirror option: sample Np + i is the mirror image of sample i (commands and
// errors negated, families swapped): outcome'[c][f] = (dx, -dy, -dpsi, -roll)
// of outcome[n-1-c][2-f]; leader_next'[c] = -leader_next[n-1-c]. Requires a
// command set symmetric about 0.
//
// Example:
//   flockgen::SampleSet s = flockgen::build_samples(config, roll_data);
//   const flockgen::StepOutcome& o = s.follower(i, c, flockgen::Family::hold);
#pragma once

#include <cstdint>
#include <vector>

#include "flockgen/config.hpp"
#include "flockgen/kinematics.hpp"
#include "flockgen/roll_data.hpp"

namespace flockgen {

class SampleSet {
public:
    SampleSet() = default;
    SampleSet(uint32_t count, uint32_t commands);

    uint32_t count() const { return count_; }        ///< samples used (2 Np with mirror)
    uint32_t commands() const { return commands_; }  ///< size of the command set
    bool mirrored() const { return mirrored_; }

    StepOutcome& follower(uint32_t i, uint32_t c, Family f) { return follower_[at(i, c, f)]; }
    StepOutcome& leader(uint32_t i, uint32_t c, Family f) { return leader_[at(i, c, f)]; }
    const StepOutcome& follower(uint32_t i, uint32_t c, Family f) const { return follower_[at(i, c, f)]; }
    const StepOutcome& leader(uint32_t i, uint32_t c, Family f) const { return leader_[at(i, c, f)]; }
    /// Offset (-1, 0, +1) of the leader's next command when its command index is c.
    int8_t& leader_next(uint32_t i, uint32_t c) { return next_[static_cast<size_t>(i) * commands_ + c]; }
    int8_t leader_next(uint32_t i, uint32_t c) const { return next_[static_cast<size_t>(i) * commands_ + c]; }

    // Provenance (stored in policy.h5): per sample airspeeds (follower, leader)
    // and trajectory indices [aircraft][family].
    std::vector<double> airspeed_mps;     ///< [count][2]
    std::vector<uint32_t> trajectory;     ///< [count][2][3]
    void set_mirrored(bool m) { mirrored_ = m; }

    const std::vector<StepOutcome>& follower_all() const { return follower_; }
    const std::vector<StepOutcome>& leader_all() const { return leader_; }
    const std::vector<int8_t>& leader_next_all() const { return next_; }

private:
    size_t at(uint32_t i, uint32_t c, Family f) const
    {
        return (static_cast<size_t>(i) * commands_ + c) * 3u + static_cast<size_t>(f);
    }
    uint32_t count_ = 0, commands_ = 0;
    bool mirrored_ = false;
    std::vector<StepOutcome> follower_, leader_;
    std::vector<int8_t> next_;
};

/// The leader command model of `config` (validated): for every command index c
/// the probabilities of the offsets -1, 0, +1 (row c of command_transitions, or
/// command_weights), renormalised over the offsets inside the set; [n][3].
std::vector<double> leader_probabilities(const Config& config);

/// The kind of `config`'s leader command model (the table header's leader_model,
/// docs/model.md "Leader command model"): FLOCK_TBL_LEADER_UNIFORM (command_weights
/// all equal), FLOCK_TBL_LEADER_ONE_ROW (other command_weights) or FLOCK_TBL_LEADER_ROWS
/// (command_transitions).
uint32_t leader_model_kind(const Config& config);

/// The header's leader_model_hash: 0 for the uniform leader, otherwise FNV-1a 64 of
/// leader_probabilities(config), [n][3] row-major, each an IEEE 754 double in
/// little-endian byte order (docs/table-format.md).
uint64_t leader_model_hash(const Config& config);

/// Draws the sample set of `config` (validated) from `roll` (validated against
/// config.step_s). Deterministic for config.seed. Cost: 6 * Np * |C| step
/// integrations (milliseconds for Np = 1000).
SampleSet build_samples(const Config& config, const RollData& roll);

}  // namespace flockgen

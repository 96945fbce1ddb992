// config.hpp - every parameter of a flockgen run, presets, TOML in and out.
//
// Precedence: preset (flockgen's default "flock"; a Config{} is "paper") < config file < `--set key=value`
// < dedicated command-line flags. The canonical TOML (canonical_toml()) lists
// every parameter with full precision in a fixed order; its FNV-1a 64 hash
// identifies the configuration in policy.h5 and in policy tables.
//
// Human edge in degrees (grid angles, rate limits), SI radians inside.
// File format and every key: docs/generator.md.
//
// Example:
//   flockgen::Config c = flockgen::Config::preset("quick");
//   flockgen::apply_toml_file(c, "my.toml");      // throws Error on a bad key or value
//   c.validate();                                 // throws Error naming the problem
//   flock_grid_t g = c.grid();
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "flock/model.h"
#include "flockgen/roll_data.hpp"

namespace flockgen {

/// A clamping position axis: first + i * step, i < count (metres).
struct PositionAxis {
    double first_m = -300.0;
    double step_m = 5.0;
    int64_t count = 121;
};

/// An angle axis in degrees at the human edge: first + i * step, i < count.
struct AngleAxis {
    double first_deg = 0.0;
    double step_deg = 15.0;
    int64_t count = 24;
};

struct Config {
    std::string preset_name = "paper";

    // Grid: z1, z2 positions; z3 relative heading (wraps, must span 360 deg);
    // commands: the roll-command set C used for z4, z5 and z6.
    PositionAxis z1, z2;
    AngleAxis z3{0.0, 15.0, 24};
    AngleAxis commands{-30.0, 10.0, 7};

    // Cost (paper eq. 5-6).
    double a_m = FLOCK_PAPER_COST_A_M, b_m = FLOCK_PAPER_COST_B_M, beta_per_m = FLOCK_PAPER_COST_BETA_PER_M;
    // The follower's slot (docs/model.md, "The cost"): centre bearing from the leader's heading,
    // counter-clockwise (+90: its left), and width; width 0: no slot, the whole annulus.
    double slot_bearing_deg = 0.0, slot_width_deg = 0.0;

    // Dynamics.
    double airspeed_mean_mps = 18.0, airspeed_sigma_mps = 0.8;
    /// Relative drift: per-step position noise of the follower relative to the leader, m per
    /// axis (the air moving the aircraft apart; docs/model.md). 0: none, as before.
    double drift_sigma_m = 0.0;
    double step_s = 2.0, gravity_mps2 = FLOCK_PAPER_GRAVITY_MPS2;

    // Solver.
    int64_t horizon_k = 4;
    int64_t samples_np = 1000;
    uint64_t seed = 1;
    bool mirror = false;  ///< also use every sample mirrored (z2, z3, rolls negated)
    /// "finite" (K stages from V_K = g) or "average": the average-cost stationary policy by
    /// relative value iteration to tolerance_m, at most max_iterations (docs/model.md).
    /// The two keys below appear in canonical_toml() only with "average".
    std::string solver_mode = "finite";
    double tolerance_m = 0.05;
    int64_t max_iterations = 1000;

    // Leader command model: weights of (decrease, hold, increase) of the
    // leader's next command within U(z6); renormalised over the available ones.
    std::vector<double> leader_weights{1.0, 1.0, 1.0};
    // Or one such row per command (leader.command_transitions, docs/model.md
    // "Leader command model"); empty: command_weights for every command.
    std::vector<std::vector<double>> leader_transitions;
    /// The weights (decrease, hold, increase) the leader's next command is drawn
    /// with at command index c: its row of command_transitions, or command_weights.
    const std::vector<double>& leader_row(uint32_t c) const
    {
        return leader_transitions.empty() ? leader_weights : leader_transitions.at(c);
    }

    // Roll-response data: file (HDF5, docs/roll-data.md) or, if empty, the
    // synthetic model with its own seed.
    std::string roll_file;
    SyntheticRollParams roll_model;
    uint64_t roll_seed = 1;

    // Output.
    bool keep_stages = false;
    int64_t deflate_level = 4;

    /// Named preset: "flock" (the paper grid and Table I with K = 8 and the bench
    /// leader's fitted per-command rows: flockgen's default), "paper" (Table I, full grid), "quick" (10 m, 30 deg,
    /// Np = 100: seconds), "tiny" (20 m over +-200 m, 30 deg, Np = 40, K = 3:
    /// well under a second; tests). Throws Error for an unknown name.
    static Config preset(const std::string& name);
    static std::vector<std::string> preset_names();

    /// Throws Error with one line naming the first problem found.
    void validate() const;
    void validate_leader_rows() const;

    /// The runtime grid (angles converted in float exactly as the runtime does:
    /// float(deg) * FLOCK_DEG_TO_RAD_F). Call validate() first.
    flock_grid_t grid() const;
    /// Command values in radians (double, from the float grid values).
    std::vector<double> command_values_rad() const;
    flock_cost_params_t cost() const;

    /// Canonical TOML of the whole configuration (stable order, %.17g numbers).
    std::string canonical_toml() const;
    /// FNV-1a 64 of canonical_toml().
    uint64_t hash() const;
};

/// Applies a TOML document (text, `origin` names it in messages). Unknown keys,
/// wrong types and parse errors throw Error.
void apply_toml_text(Config& config, const std::string& text, const std::string& origin);
void apply_toml_file(Config& config, const std::string& path);
/// Applies one `section.key=value` override (value in TOML syntax, e.g.
/// `solver.samples_np=200`, `grid.z1={first_m=-100,step_m=10,count=21}`).
void apply_override(Config& config, const std::string& assignment);

/// FNV-1a 64-bit hash of bytes.
uint64_t fnv1a64(const void* data, std::size_t size);

}  // namespace flockgen

// roll_data.hpp - roll-response data: families of tracking-error trajectories.
//
// The autopilot's roll loop is described, as in the paper, by recorded
// tracking-error trajectories e(tau) = phi(tau) - r over one decision step
// tau in [0, step_s], where r is the new roll setpoint. They come in three
// families, chosen by the setpoint change at the start of the step:
// decrease (r - r_prev = -one command step), hold (0) and increase (+one step).
// An aircraft that is commanded r with change c then flies phi(tau) = r + e(tau)
// with e drawn from family c.
//
// Sources:
//   * read_roll_data(): an HDF5 file (schema in docs/roll-data.md) written by a
//     6-DoF simulator, a flight-log converter or `flockgen roll-model`;
//   * SyntheticRollModel::collect(): the built-in second-order roll loop with a
//     roll-rate limit and gust noise, sampled by the paper's procedure (a long
//     chain of random setpoints from U(r), one every step_s, cut into windows
//     and split by the change).
//
// Example:
//   flockgen::SyntheticRollParams p;                 // documented defaults
//   flockgen::RollData d = flockgen::SyntheticRollModel(p).collect(commands_rad, 2.0, 42);
//   flockgen::write_roll_data("roll.h5", d);
//   flockgen::RollData back = flockgen::read_roll_data("roll.h5", 2.0);
//   const double* e = back.trajectory(flockgen::Family::hold, 0);  // back.samples() values
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace flockgen {

/// Setpoint-change family; the numeric value is the change in command steps + 1.
enum class Family : int { decrease = 0, hold = 1, increase = 2 };

/// Family for a command change of `offset` steps (-1, 0, +1).
inline Family family_of_offset(int offset) { return static_cast<Family>(offset + 1); }

/// Name used in files and messages: "decrease", "hold", "increase".
const char* family_name(Family f);

/// Three families of error trajectories sampled every dt_s over one step.
class RollData {
public:
    RollData() = default;
    /// samples = values per trajectory (tau = 0, dt, ..., step): step_s / dt_s + 1.
    RollData(double dt_s, uint32_t samples);

    double dt_s() const { return dt_s_; }
    uint32_t samples() const { return samples_; }
    double step_s() const { return dt_s_ * (samples_ - 1); }
    uint32_t count(Family f) const
    {
        return static_cast<uint32_t>(data_[static_cast<int>(f)].size() / (samples_ ? samples_ : 1));
    }
    /// Pointer to samples() values of e (radians) of trajectory j of family f.
    const double* trajectory(Family f, uint32_t j) const
    {
        return data_[static_cast<int>(f)].data() + static_cast<size_t>(j) * samples_;
    }
    /// Appends one trajectory of samples() values to family f.
    void add(Family f, const double* e_rad);
    /// All values of family f, row-major [count(f)][samples()].
    const std::vector<double>& values(Family f) const { return data_[static_cast<int>(f)]; }

    /// Throws Error unless: dt > 0, >= 2 samples, every family non-empty,
    /// every value finite with |e| < pi/2, and step_s() == expected_step_s
    /// (to 1e-9 relative). `origin` names the data in the message.
    void validate(double expected_step_s, const std::string& origin) const;

    /// Free-form description of where the data came from (stored in files).
    std::string source;

private:
    double dt_s_ = 0.0;
    uint32_t samples_ = 0;
    std::array<std::vector<double>, 3> data_;
};

/// Parameters of the synthetic roll loop (defaults: a small UAV autopilot).
///   phi'' = wn^2 (r - phi) - 2 zeta wn phi' + w(t),  |phi'| <= rate limit,
///   w = Ornstein-Uhlenbeck gust roll acceleration, stationary std gust_sigma,
///       correlation time gust_tau.
struct SyntheticRollParams {
    double natural_frequency_rad_s = 3.0;  ///< wn, > 0
    double damping_ratio = 0.8;            ///< zeta, > 0
    double rate_limit_deg_s = 45.0;        ///< |phi'| limit, > 0
    double gust_sigma_deg_s2 = 20.0;       ///< std of w, >= 0
    double gust_tau_s = 0.5;               ///< correlation time of w, > 0
    double sample_dt_s = 0.05;             ///< recording interval; step_s / dt must be an integer
    uint32_t substeps = 10;                ///< integration steps per recording interval, >= 1
    uint32_t windows = 3000;               ///< steps in the random setpoint chain, >= 30

    /// Throws Error naming the first bad field.
    void validate(double step_s) const;
};

/// The synthetic roll loop and the paper's data-collection procedure.
class SyntheticRollModel {
public:
    explicit SyntheticRollModel(const SyntheticRollParams& p) : p_(p) {}

    /// Runs the setpoint chain over the command set `commands_rad` (ascending,
    /// equally spaced; the chain starts at the value nearest 0), one setpoint
    /// every step_s drawn uniformly from U(r) = {r - 1 step, r, r + 1 step}
    /// clipped to the set, and returns the windows split by the change.
    /// Deterministic for a seed. Cost: windows * step_s / dt * substeps steps.
    RollData collect(const std::vector<double>& commands_rad, double step_s, uint64_t seed) const;

private:
    SyntheticRollParams p_;
};

/// Reads roll data (docs/roll-data.md). Throws Error with one line naming the
/// file and the problem (unreadable, not HDF5, missing/ill-shaped dataset,
/// NaN/inf or |e| >= pi/2, wrong step length).
RollData read_roll_data(const std::string& path, double expected_step_s);

/// Parses roll data in the text form `flockgen roll-data` reads (docs/roll-data.md, "The text
/// form"): one trajectory per line, its family name then its samples() values in radians,
/// separated by blanks; '#' starts a comment line. Every family needs a trajectory, every line
/// the same number (>= 2) of values, each finite with |e| < 90 deg. Throws Error (a bad input)
/// with one line naming `origin`, the line and the problem.
RollData parse_roll_text(const std::string& text, double dt_s, const std::string& origin);

/// How the file's string attributes (format, units, source) are padded: each writer keeps the
/// bytes its files have always had - flockgen roll-model NUL-terminated, flockgen roll-data
/// (flock-rollid's files, written by h5py before) NUL-padded. Readers take either.
enum class RollStringPad { null_terminated, null_padded };

/// Writes roll data atomically (temporary name, then rename). Reproducible bytes.
void write_roll_data(const std::string& path, const RollData& data,
                     RollStringPad pad = RollStringPad::null_terminated);

}  // namespace flockgen

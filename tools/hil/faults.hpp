// faults.hpp - the bench's fault schedule, parsed from --fault options.
//
// Each fault is KIND[:VALUE]@T0-T1 (seconds of simulated time, T0 < T1):
//   loss:RATE@T0-T1     each leader state message is dropped with probability RATE (0..1)
//   delay:SEC@T0-T1     leader state messages carry data SEC old (whole steps in lock-step)
//   silent@T0-T1        no leader state messages at all
//   kill:ID@T0-T1       follower process ID is killed (SIGKILL) at T0 and restarted at T1
//   garbage:N@T0-T1     N messages of random bytes per step on every state, command and
//                       the tick channel
//   implausible@T0-T1   one well-formed but implausible leader message per step, cycling
//                       through NaN, a position jump, a future and a past timestamp, a wrong
//                       aircraft id and an out-of-range airspeed
// Every fault is bounded by its window, so a run always ends by itself.
#pragma once

#include <string>
#include <vector>

namespace flockbench {

struct Fault {
    enum class Kind { loss, delay, silent, kill, garbage, implausible };
    Kind kind = Kind::loss;
    double value = 0.0;  // rate, seconds, aircraft id or count
    double t0_s = 0.0;
    double t1_s = 0.0;
    std::string text;    // as given
    bool active(double t_s) const { return t_s >= t0_s && t_s < t1_s; }
};

/// Parses one fault spec; throws std::invalid_argument with a message naming the problem.
Fault parse_fault(const std::string& spec);

/// All faults of a run, joined with ';' (for bench_info_t.faults).
std::string describe_faults(const std::vector<Fault>& faults);

}  // namespace flockbench

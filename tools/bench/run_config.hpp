// run_config.hpp - what one bench run is (flock-bench run's options) and what it counted.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "faults.hpp"

namespace flockbench {

struct RunConfig {
    uint64_t seed = 1;
    double duration_s = 180.0;
    bool lockstep = true;
    std::string controller = "table";      // table | pursuit
    std::string table_path;                // required: command set, cost and model parameters
    std::vector<std::string> follower_tables;  // one per follower (ids 1..n) or empty: table_path for all
    std::string slots;                     // --slots: bearings in deg, one per follower; empty: the tables'
    double slot_width_deg = -1.0;          // --slot-width-deg; < 0: the tables' (or slots.hpp's default)
    std::string roll_path;                 // roll-response HDF5; empty: the synthetic roll model
    std::string plant = "kinematic";       // kinematic | jsbsim (plant.hpp, docs/bench.md)
    std::string jsbsim_plant;              // the JSBSim plant program; empty: found (plant.hpp)
    std::string wind;                      // jsbsim: SPEED@FROM_DEG; empty: no wind
    std::string turbulence;                // jsbsim: off | light | moderate | severe; empty: off
    std::string turbulence_field;          // jsbsim: field | shared | independent; empty: field
    std::string log_path = "flock-run.lcmlog";
    std::string lcm_url = "udpm://239.255.76.67:7667?ttl=0";
    bool netns = true;                     // make a private network namespace first
    std::function<void()> on_network;      // called once the run's network is set up (--view)
    std::string follower_exe;              // empty: next to flock-bench, then ../follower/
    std::vector<std::string> follower_args;// passed to every follower
    std::vector<int> no_spawn;             // follower ids run elsewhere (hardware in the loop)
    std::vector<int> external;             // real aircraft: not simulated, their own FLOCK_STATE_<id>
                                           // messages are sampled as truth (lock-step: one, held
                                           // at each tick by its bridge, flock-mavlink --bench-lockstep)
    std::string follower_log_dir;          // empty: followers inherit stderr
    int n_followers = 2;
    double leader_altitude_m = 170.0;
    double follower_altitude_m = 200.0;    // first follower; each next one +altitude_step
    double follower_altitude_step_m = 30.0;
    double standoff_m = 150.0;             // leader's orbit radius around the target
    double leader_gain_per_s = 0.3;        // leader heading-rate gain
    double target_min_speed_mps = 2.0;
    double target_max_speed_mps = 8.0;
    double start_min_range_m = 130.0;      // followers start this far from the leader ...
    double start_max_range_m = 250.0;      // ... at most this far,
    double start_min_heading_deg = 90.0;   // ... heading off the leader's by at least this
    double airspeed_sigma_mps = -1.0;      // < 0: the table's
    double cmd_timeout_s = 2.0;            // lock-step: wait this long (wall) for each command
    double start_timeout_s = 10.0;         // wait this long for a follower to come up
    bool hold_steps = false;               // lock-step: hold between steps for a driver (--hold-steps)
    double recover_g_m = 40.0;             // analysis: g(z) threshold for "recovered"
    double recover_hold_s = 30.0;          // analysis: ... held this long
    double sensor_sigma_deg = 1.9;         // analysis: geolocation angular error (see docs/bench.md)
    std::vector<Fault> faults;
    bool sign = false;                     // sign every state the bench publishes (keys.hpp)
    std::string key_dir;                   // --sign: the run's keys; empty: <log_path>.keys
    bool verbose = false;
};

struct RunSummary {
    int64_t steps = 0;
    int64_t commands_received = 0;
    int64_t commands_missed = 0;
    int64_t bad_command_messages = 0;
    int64_t refused_external_states = 0;  // --sign --external: real aircraft states not genuinely signed
    int64_t command_step_violations = 0;  // a follower asked for more than one step of change
    int64_t restarts = 0;
    int64_t follower_failures = 0;        // follower processes that ended abnormally (not our kills)
    int64_t logged_events = 0;
    int64_t external_late = 0;            // lock-step: ticks at which a real aircraft's state was late
    double wall_s = 0.0;
};

}  // namespace flockbench

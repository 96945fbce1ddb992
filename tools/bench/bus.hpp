// bus.hpp - the bench's side of LCM: one subscription to every channel, everything
// received written to the run's LCM event log, and what the step loop needs kept: each
// follower's latest command and each real aircraft's latest own state. The followers'
// commands are used from an LCM instance of their own, served first: its receive thread drops
// every other channel's datagrams unqueued, so a flood of forged states on the other
// instance (whose every message is logged, commands included) does not delay them.
#pragma once

#include <lcm/eventlog.h>
#include <lcm/lcm.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "flock/flock_aircraft_state_t.h"
#include "flock/flock_roll_command_t.h"
#include "flock/host/clock.h"
#include "signing.h"

namespace flockbench {

/// Latest command seen from one follower.
struct CommandSlot {
    bool started = false;     // its MODE_STARTING message arrived (since the last (re)start)
    int64_t step = -2;        // step of the latest command
    double roll_cmd_rad = 0.0;
    bool instruction = true;  // false for MODE_NO_OWN_STATE: keep the setpoint
};

class Bus {
public:
    /// Opens the log for writing and LCM at url; a command slot for each of followers, a
    /// state for each of external (real aircraft). Throws std::runtime_error.
    Bus(const std::string& url, const std::string& log_path, const std::vector<int>& followers,
        const std::vector<int>& external);
    ~Bus();
    Bus(const Bus&) = delete;
    Bus& operator=(const Bus&) = delete;

    lcm_t* lcm() const { return lcm_; }
    /// Serves LCM (the commands' instance first) until something was handled or timeout_ms.
    void serve(int timeout_ms);
    /// Serves LCM for us microseconds.
    void handle_for(int64_t us);
    /// Serves LCM until each of ids has announced itself (CommandSlot::started), at most
    /// timeout_s. Returns whether they all did.
    bool wait_started(const std::vector<int>& ids, double timeout_s);
    /// Serves LCM until every real aircraft has reported a state, at most timeout_s.
    bool wait_external(double timeout_s) { return wait_external_until(1, timeout_s); }
    /// Serves LCM until every real aircraft's latest state is stamped utime_us or later, at
    /// most timeout_s of wall clock. Returns whether they all are.
    bool wait_external_until(int64_t utime_us, double timeout_s);

    CommandSlot& slot(int id) { return slots_[id]; }
    const std::map<int, CommandSlot>& slots() const { return slots_; }
    /// From now on real aircraft id's state counts only signed with pub (docs/security.md):
    /// a genuine signature, a counter above every earlier one; anything else is dropped.
    void trust_external(int id, const signing_public_t& pub);
    /// Real aircraft states dropped for their signature (unsigned, forged, replayed, malformed).
    int64_t refused_external() const { return refused_external_; }
    /// The latest plausible own state of real aircraft id.
    const flock_aircraft_state_t& external_state(int id) const { return external_.at(id); }

    /// The latest of the bench's own FLOCK_TICKs handled (logged) by the main instance: all
    /// it published before that tick is in the log too. -1: none yet.
    int64_t tick_logged() const { return tick_logged_; }
    /// The step of follower id's latest command in the log (the main instance's copy): all it
    /// published before that command is logged too. -2: none.
    int64_t command_logged(int id) const { return logged_step_.at(id); }

    int64_t bad_commands() const { return bad_commands_; }
    int64_t events_logged() const { return event_num_; }

private:
    static void on_any(const lcm_recv_buf_t* rbuf, const char* channel, void* user);
    static void on_command_message(const lcm_recv_buf_t* rbuf, const char* channel, void* user);
    void log_event(const lcm_recv_buf_t* rbuf, const char* channel);
    /// 1 a valid command of one of our followers, -1 one that is not valid (counted), 0 another channel.
    int decode_command(const lcm_recv_buf_t* rbuf, const char* channel, int* id, flock_roll_command_t* cmd) const;
    void on_external_state(const lcm_recv_buf_t* rbuf, const char* channel);
    void on_command(const lcm_recv_buf_t* rbuf, const char* channel);

    lcm_eventlog_t* log_ = nullptr;
    lcm_t* lcm_ = nullptr;
    lcm_t* cmd_lcm_ = nullptr;  // FLOCK_CMD_* only
    int64_t event_num_ = 0;
    int64_t tick_logged_ = -1;
    std::map<int, CommandSlot> slots_;
    std::map<int, int64_t> logged_step_;  // per follower: its latest command's step in the log
    std::map<int, flock_aircraft_state_t> external_;
    struct ExternalTrust {
        signing_trust_t trust{};
        signing_replay_t replay{};  // in memory: the bench's counters last one run
    };
    std::map<int, ExternalTrust> external_trust_;
    int64_t refused_external_ = 0;
    int64_t bad_commands_ = 0;
};

}  // namespace flockbench

// bus.cpp - see bus.hpp.
#include "bus.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <poll.h>

#include "flock/flock_bench_tick_t.h"
#include "flock/flock_roll_command_t.h"
#include "follower_core.h"
#include "flock/host/channels.h"
#include "errors.hpp"

namespace flockbench {

Bus::Bus(const std::string& url, const std::string& log_path, const std::vector<int>& followers,
         const std::vector<int>& external)
{
    for (int id : external) external_[id].utime = -1;
    log_ = lcm_eventlog_create(log_path.c_str(), "w");
    if (log_ == nullptr) throw IoError("cannot write log '" + log_path + "': " + std::strerror(errno));
    lcm_ = lcm_create(url.c_str());
    cmd_lcm_ = lcm_ != nullptr ? lcm_create(url.c_str()) : nullptr;
    if (cmd_lcm_ == nullptr) {
        if (lcm_ != nullptr) lcm_destroy(lcm_);
        lcm_eventlog_destroy(log_);
        throw IoError("cannot create LCM for '" + url + "'");
    }
    lcm_subscribe(lcm_, ".*", on_any, this);
    lcm_subscribe(cmd_lcm_, HOST_CH_CMD ".*", on_command_message, this);
    for (int id : followers) {
        slots_[id] = CommandSlot{};
        logged_step_[id] = -2;
    }
}

Bus::~Bus()
{
    lcm_destroy(cmd_lcm_);
    lcm_destroy(lcm_);
    lcm_eventlog_destroy(log_);
}

void Bus::serve(int timeout_ms)
{
    constexpr int kMaxBatch = 256;
    pollfd fds[2] = {{lcm_get_fileno(cmd_lcm_), POLLIN, 0}, {lcm_get_fileno(lcm_), POLLIN, 0}};
    if (poll(fds, 2, std::max(0, timeout_ms)) <= 0) return;
    if (fds[0].revents & POLLIN) {
        while (lcm_handle_timeout(cmd_lcm_, 0) > 0) {
        }
    }
    // the rest in bounded batches: all of it in a normal step (the log complete, in order),
    // while a flood never holds the commands back for long
    for (int i = 0; i < kMaxBatch && (fds[1].revents & POLLIN) && lcm_handle_timeout(lcm_, 0) > 0; i++) {
    }
}

void Bus::handle_for(int64_t us)
{
    const int64_t end = host_mono_us() + us;
    for (;;) {
        const int64_t left = end - host_mono_us();
        if (left <= 0) break;
        serve(static_cast<int>(std::max<int64_t>(1, left / 1000)));
    }
}

bool Bus::wait_started(const std::vector<int>& ids, double timeout_s)
{
    const int64_t end = host_mono_us() + static_cast<int64_t>(timeout_s * 1e6);
    for (;;) {
        bool all = true;
        for (int id : ids) all = all && slots_[id].started;
        if (all) return true;
        if (host_mono_us() > end) return false;
        serve(20);
    }
}

bool Bus::wait_external_until(int64_t utime_us, double timeout_s)
{
    const int64_t end = host_mono_us() + static_cast<int64_t>(timeout_s * 1e6);
    for (;;) {
        bool all = true;
        for (auto& [id, m] : external_) all = all && m.utime >= utime_us;
        if (all) return true;
        if (host_mono_us() > end) return false;
        serve(20);
    }
}

void Bus::log_event(const lcm_recv_buf_t* rbuf, const char* channel)
{
    lcm_eventlog_event_t ev;
    ev.eventnum = event_num_++;
    ev.timestamp = rbuf->recv_utime;
    ev.channellen = static_cast<int32_t>(std::strlen(channel));
    ev.datalen = static_cast<int32_t>(rbuf->data_size);
    ev.channel = const_cast<char*>(channel);
    ev.data = rbuf->data;
    lcm_eventlog_write_event(log_, &ev);
}

void Bus::on_any(const lcm_recv_buf_t* rbuf, const char* channel, void* user)
{
    Bus* bus = static_cast<Bus*>(user);
    bus->log_event(rbuf, channel);
    int id = 0;
    flock_roll_command_t cmd;
    if (std::strncmp(channel, HOST_CH_STATE, std::strlen(HOST_CH_STATE)) == 0 && !bus->external_.empty()) {
        bus->on_external_state(rbuf, channel);
    } else if (std::strncmp(channel, HOST_CH_CMD, std::strlen(HOST_CH_CMD)) == 0) {
        // used from the commands' instance; here only its place in the log
        if (bus->decode_command(rbuf, channel, &id, &cmd) > 0 && cmd.mode != FLOCK_ROLL_COMMAND_T_MODE_STARTING &&
            cmd.step > bus->logged_step_[id]) {
            bus->logged_step_[id] = cmd.step;
        }
    } else if (std::strcmp(channel, HOST_CH_TICK) == 0 && rbuf->data_size <= 0x7fffffff) {
        flock_bench_tick_t t;  // garbage injected on the channel does not decode
        if (flock_bench_tick_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &t) >= 0 &&
            t.step > bus->tick_logged_) {
            bus->tick_logged_ = t.step;
        }
    }
}

void Bus::on_command_message(const lcm_recv_buf_t* rbuf, const char* channel, void* user)
{
    static_cast<Bus*>(user)->on_command(rbuf, channel);
}

void Bus::trust_external(int id, const signing_public_t& pub)
{
    ExternalTrust& t = external_trust_[id];
    char err[200] = "";
    if (signing_trust_add(&t.trust, &pub) != 0 || signing_replay_open(&t.replay, nullptr, err, sizeof err) != 0) {
        throw std::runtime_error(std::string("cannot trust aircraft ") + std::to_string(id) + "'s key: " + err);
    }
}

void Bus::on_external_state(const lcm_recv_buf_t* rbuf, const char* channel)
{
    // A real aircraft's own report: kept if it passes the follower's plausibility checks.
    static const follower_config_t limits = [] {
        follower_config_t c;
        follower_config_default(&c);
        return c;
    }();
    char* e = nullptr;
    const long sid = std::strtol(channel + 12, &e, 10);
    auto ext = external_.find(static_cast<int>(sid));
    if (e == channel + 12 || *e != '\0' || static_cast<long>(static_cast<int32_t>(sid)) != sid ||
        ext == external_.end() || rbuf->data_size > 0x7fffffff) {
        return;
    }
    const void* data = rbuf->data;
    int n = static_cast<int>(rbuf->data_size);
    auto signer = external_trust_.find(ext->first);
    signing_envelope_t env;
    if (signer != external_trust_.end()) {
        // no freshness window: the bench's clock is not the aircraft's
        if (signing_verify(&signer->second.trust, &signer->second.replay, rbuf->data, rbuf->data_size, ext->first,
                           -1, 0, &env) != SIGNING_OK) {
            refused_external_++;
            return;
        }
        data = env.state;
        n = static_cast<int>(env.state_len);
    }
    flock_aircraft_state_t m;
    if (flock_aircraft_state_t_decode(data, 0, n, &m) >= 0 &&
        follower_check_state(&limits, &m, static_cast<int32_t>(sid), -1) == FOLLOWER_ACCEPTED) {
        ext->second = m;
    }
}

int Bus::decode_command(const lcm_recv_buf_t* rbuf, const char* channel, int* id_out, flock_roll_command_t* cmd) const
{
    char* end = nullptr;
    const long id = std::strtol(channel + std::strlen(HOST_CH_CMD), &end, 10);
    if (end == channel + std::strlen(HOST_CH_CMD) || *end != '\0' || slots_.count(static_cast<int>(id)) == 0) {
        return 0;  // not one of our followers' channels
    }
    *id_out = static_cast<int>(id);
    const bool ok = rbuf->data_size <= 0x7fffffff &&
                    flock_roll_command_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), cmd) >= 0 &&
                    cmd->aircraft_id == id && std::isfinite(cmd->roll_cmd_rad);
    return ok ? 1 : -1;
}

void Bus::on_command(const lcm_recv_buf_t* rbuf, const char* channel)
{
    int id = 0;
    flock_roll_command_t cmd;
    const int r = decode_command(rbuf, channel, &id, &cmd);
    if (r < 0) bad_commands_++;
    if (r <= 0) return;
    auto it = slots_.find(id);
    it->second.started = true;  // MODE_STARTING, or a node that was already running
    if (cmd.mode == FLOCK_ROLL_COMMAND_T_MODE_STARTING) return;
    it->second.step = cmd.step;
    it->second.roll_cmd_rad = cmd.roll_cmd_rad;
    it->second.instruction = cmd.mode != FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE;
}

}  // namespace flockbench

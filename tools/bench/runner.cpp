// runner.cpp - see runner.hpp.
#include "runner.hpp"

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "bus.hpp"
#include "faults.hpp"
#include "fleet.hpp"
#include "flock/flock.h"
#include "flock/model.h"
#include "flock/flock_aircraft_state_t.h"
#include "flock/flock_bench_event_t.h"
#include "flock/flock_bench_flock_t.h"
#include "flock/flock_bench_info_t.h"
#include "flock/flock_bench_tick_t.h"
#include "flock/flock_target_state_t.h"
#include "plant.hpp"
#include "keys.hpp"
#include "scenario.hpp"
#include "slots.hpp"
#include "flock/host/angle.h"
#include "flock/host/channels.h"
#include "errors.hpp"

namespace flockbench {

namespace {

bool write_proc(const char* path, const std::string& text)
{
    const int fd = open(path, O_WRONLY);
    if (fd < 0) return false;
    const bool ok = write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    close(fd);
    return ok;
}

}  // namespace

void enter_private_netns()
{
    if (unshare(CLONE_NEWNET) != 0) {
        // Not privileged: a user namespace in which we are root may make one (like unshare -rn).
        const int err = errno;
        const uid_t uid = getuid();
        const gid_t gid = getgid();
        if (unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0 || !write_proc("/proc/self/setgroups", "deny") ||
            !write_proc("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1") ||
            !write_proc("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1")) {
            throw std::runtime_error(std::string("cannot create a private network namespace (") +
                                     std::strerror(err) +
                                     "); run as root, or under 'unshare -rn', or see DEVELOPERS.md");
        }
    }
    if (std::system("ip link set lo up && ip route add 224.0.0.0/4 dev lo") != 0) {
        throw std::runtime_error("cannot set up loopback multicast in the private namespace (needs iproute2's ip)");
    }
}

void check_config(const RunConfig& cfg)
{
    if (cfg.table_path.empty()) throw std::runtime_error("--table FILE is required");
    if (!cfg.follower_tables.empty() && static_cast<int>(cfg.follower_tables.size()) != cfg.n_followers) {
        throw std::runtime_error("--table given " + std::to_string(cfg.follower_tables.size()) + " times for " +
                                 std::to_string(cfg.n_followers) + " follower(s): give one table, or one per follower");
    }
    parse_slot_bearings(cfg.slots, cfg.n_followers);
    if (cfg.n_followers < 1 || cfg.n_followers > 16) throw std::runtime_error("--followers must be 1..16");
    if (!(cfg.duration_s > 0.0 && cfg.duration_s <= 24 * 3600.0)) throw std::runtime_error("--duration-s out of range");
    if (cfg.controller != "table" && cfg.controller != "pursuit") {
        throw std::runtime_error("--controller must be table or pursuit");
    }
    if (cfg.lcm_url.rfind("udpm://", 0) == 0 && !cfg.netns && cfg.lcm_url.find("ttl=0") == std::string::npos) {
        throw std::runtime_error("refusing udpm:// without ?ttl=0 outside a private namespace (see DEVELOPERS.md)");
    }
    if (cfg.plant != "kinematic" && cfg.plant != "jsbsim") throw std::runtime_error("--plant must be kinematic or jsbsim");
    if (cfg.plant == "kinematic" && (!cfg.wind.empty() || !cfg.turbulence.empty() || !cfg.turbulence_field.empty() ||
                                     !cfg.jsbsim_plant.empty())) {
        throw std::runtime_error(
            "--wind, --turbulence, --turbulence-field and --jsbsim-plant need --plant jsbsim (the kinematic plant has no wind)");
    }
    if (cfg.plant == "jsbsim" && (!cfg.roll_path.empty() || cfg.airspeed_sigma_mps >= 0.0)) {
        throw std::runtime_error("--roll and --airspeed-sigma are the kinematic plant's (the JSBSim aircraft fly their own roll and airspeed)");
    }
    if (!cfg.wind.empty()) parse_wind(cfg.wind);
    if (!cfg.turbulence.empty() && cfg.turbulence != "off" && cfg.turbulence != "light" &&
        cfg.turbulence != "moderate" && cfg.turbulence != "severe") {
        throw std::runtime_error("--turbulence must be off, light, moderate or severe");
    }
    if (!cfg.turbulence_field.empty() && cfg.turbulence_field != "field" && cfg.turbulence_field != "shared" &&
        cfg.turbulence_field != "independent") {
        throw std::runtime_error("--turbulence-field must be field, shared or independent");
    }
    for (const Fault& f : cfg.faults) {
        if (is_attack(f.kind) && f.kind != Fault::Kind::unsigned_state && !cfg.sign) {
            throw std::runtime_error("fault '" + f.text + "' attacks signed messages: it needs --sign");
        }
    }
    const bool external_leader = std::find(cfg.external.begin(), cfg.external.end(), 0) != cfg.external.end();
    for (const Fault& f : cfg.faults) {
        if ((f.kind == Fault::Kind::replay || f.kind == Fault::Kind::tamper) && external_leader) {
            throw std::runtime_error("fault '" + f.text + "' re-sends the leader's own signed messages: the bench has none of an --external leader");
        }
    }
    for (int id : cfg.external) {
        if (id < 0 || id > cfg.n_followers) throw std::runtime_error("--external id " + std::to_string(id) + " is not an aircraft of the run");
    }
    if (cfg.hold_steps && !cfg.lockstep) throw std::runtime_error("--hold-steps holds a lock-step run; --realtime has no steps to hold");
    if (cfg.lockstep && cfg.external.size() > 1) {
        // each held aircraft keeps its own clock; the bench's is the one it starts from
        throw std::runtime_error("lock-step flies one --external aircraft (held at each tick by its bridge, "
                                 "flock-mavlink --bench-lockstep); several need --realtime");
    }
}

namespace {

constexpr int64_t kLockstepEpochUs = 1600000000LL * 1000000LL;  // fixed clock: deterministic logs

flock_aircraft_state_t to_msg(const AircraftState& s, int id, int64_t utime, int64_t seq)
{
    flock_aircraft_state_t m;
    std::memset(&m, 0, sizeof m);
    m.utime = utime;
    m.aircraft_id = id;
    m.seq = seq;
    m.x_m = s.x_m;
    m.y_m = s.y_m;
    m.altitude_m = static_cast<float>(s.altitude_m);
    m.heading_rad = static_cast<float>(flock_wrap_angle_d(s.heading_rad));
    m.roll_rad = static_cast<float>(s.roll_rad);
    m.airspeed_mps = static_cast<float>(s.airspeed_mps);
    m.roll_cmd_rad = static_cast<float>(s.roll_cmd_rad);
    m.valid = FLOCK_AIRCRAFT_STATE_T_VALID_ALL;
    return m;
}

std::string chan(const char* prefix, int id) { return std::string(prefix) + std::to_string(id); }

/// A real aircraft's latest own report as its simulated state (the setpoint: its roll
/// command if it reports one, else its roll, as the follower reads it).
void sample_external(AircraftState& a, const flock_aircraft_state_t& m)
{
    a.x_m = m.x_m;
    a.y_m = m.y_m;
    a.heading_rad = m.heading_rad;
    a.roll_rad = m.roll_rad;
    a.airspeed_mps = m.airspeed_mps;
    a.roll_cmd_rad = (m.valid & FLOCK_AIRCRAFT_STATE_T_VALID_ROLL_CMD) ? m.roll_cmd_rad : m.roll_rad;
    a.altitude_m = m.altitude_m;
}

/// The run's description (FLOCK_BENCH_INFO), with the storage its message points into.
class RunInfo {
public:
    RunInfo(const RunConfig& cfg, const PolicyTable& t, const std::string& roll_desc, const Scenario& sc,
            int64_t base_us, const std::vector<Slot>& slots)
        : faults_(describe_faults(cfg.faults)), ids_(sc.ids.begin(), sc.ids.end()), plant_(plant_name(cfg)),
          turbulence_(cfg.turbulence.empty() ? "off" : cfg.turbulence)
    {
        set_flock(cfg, sc, slots);
        for (size_t i = 0; i < sc.ids.size(); ++i) {
            alt_.push_back(static_cast<float>(sc.aircraft[i].altitude_m));
            sim_.push_back(sc.is_external(sc.ids[i]) ? 0 : 1);
        }
        msg_.utime = base_us;
        msg_.seed = static_cast<int64_t>(cfg.seed);
        msg_.step_s = static_cast<float>(t.table.step_s);
        msg_.duration_s = static_cast<float>(cfg.duration_s);
        msg_.lockstep = cfg.lockstep ? 1 : 0;
        msg_.controller = const_cast<char*>(cfg.controller.c_str());
        msg_.roll_data = const_cast<char*>(roll_desc.c_str());
        msg_.table = const_cast<char*>(cfg.table_path.c_str());
        msg_.table_config_hash = static_cast<int64_t>(t.table.config_hash);
        msg_.faults = const_cast<char*>(faults_.c_str());
        msg_.a_m = t.table.cost.a_m;
        msg_.b_m = t.table.cost.b_m;
        msg_.beta_per_m = t.table.cost.beta_per_m;
        msg_.recover_g_m = static_cast<float>(cfg.recover_g_m);
        msg_.recover_hold_s = static_cast<float>(cfg.recover_hold_s);
        msg_.for_min_rad = static_cast<float>(FLOCK_BENCH_INFO_T_FOR_MIN_DEG * HOST_DEG_TO_RAD);
        msg_.for_max_rad = static_cast<float>(FLOCK_BENCH_INFO_T_FOR_MAX_DEG * HOST_DEG_TO_RAD);
        msg_.sensor_sigma_rad = static_cast<float>(cfg.sensor_sigma_deg * HOST_DEG_TO_RAD);
        msg_.leader_id = sc.leader_id;
        msg_.n_aircraft = static_cast<int32_t>(sc.ids.size());
        msg_.aircraft_id = ids_.data();
        msg_.altitude_m = alt_.data();
        msg_.simulated = sim_.data();
        const Wind wind = cfg.wind.empty() ? Wind{} : parse_wind(cfg.wind);
        msg_.plant = const_cast<char*>(plant_.c_str());
        msg_.wind_speed_mps = static_cast<float>(wind.speed_mps);
        msg_.wind_from_deg = static_cast<float>(wind.from_deg);
        msg_.turbulence = const_cast<char*>(turbulence_.c_str());
    }
    RunInfo(const RunInfo&) = delete;
    RunInfo& operator=(const RunInfo&) = delete;
    void publish(lcm_t* lcm, int64_t utime)
    {
        msg_.utime = utime;
        flock_bench_info_t_publish(lcm, HOST_CH_BENCH_INFO, &msg_);
        if (flock_on_) {
            flock_.utime = utime;
            flock_bench_flock_t_publish(lcm, HOST_CH_BENCH_FLOCK, &flock_);
        }
    }

private:
    /// FLOCK_BENCH_FLOCK: only with a slot or more than one table (a log without it is
    /// a run of one shared table, the annulus).
    void set_flock(const RunConfig& cfg, const Scenario& sc, const std::vector<Slot>& slots)
    {
        for (const Slot& s : slots) flock_on_ = flock_on_ || s.width_rad > 0.0;
        flock_on_ = flock_on_ || !cfg.follower_tables.empty();
        for (size_t i = 1; i < sc.ids.size(); ++i) {
            const Slot& s = slots.at(i - 1);
            tables_ += (i > 1 ? "\n" : "") + (cfg.follower_tables.empty() ? cfg.table_path : cfg.follower_tables[i - 1]);
            fid_.push_back(sc.ids[i]);
            bearing_.push_back(static_cast<float>(s.bearing_rad));
            width_.push_back(static_cast<float>(s.width_rad));
            in_cost_.push_back(s.in_cost ? 1 : 0);
        }
        flock_.tables = const_cast<char*>(tables_.c_str());
        flock_.n_followers = static_cast<int32_t>(fid_.size());
        flock_.follower_id = fid_.data();
        flock_.slot_bearing_rad = bearing_.data();
        flock_.slot_width_rad = width_.data();
        flock_.slot_in_cost = in_cost_.data();
    }

    flock_bench_info_t msg_{};
    flock_bench_flock_t flock_{};
    bool flock_on_ = false;
    std::string tables_;
    std::vector<int32_t> fid_;
    std::vector<float> bearing_, width_;
    std::vector<int8_t> in_cost_;
    std::string faults_;
    std::vector<int32_t> ids_;
    std::vector<float> alt_;
    std::vector<int8_t> sim_;
    std::string plant_, turbulence_;
};

/// What the step loop works with: the run's configuration and model, its bus, fleet and
/// fault schedule, and what it counts.
struct RunParts {
    const RunConfig& cfg;
    const std::vector<double>& commands;  // the table's command set
    Plant& plant;
    const LeaderGuidance& guidance;
    Scenario& sc;
    Bus& bus;
    Fleet& fleet;
    FaultSchedule& faults;
    RunSummary& sum;
    BenchKeys& keys;
};

/// The step loop. At every decision instant t_k = k step: kills and restarts due, the
/// leader's command, ground truth, what the followers see (the leader through the faults),
/// the injections, the tick; then the followers' answers, and every aircraft flies the step.
class StepLoop {
public:
    StepLoop(const RunParts& p, double step_s, int64_t base_us);
    /// Flies the whole run, from the run-start event to the run-end one.
    void run(RunInfo& info);

private:
    void event(int64_t t_us, int64_t step, int8_t kind, int id, const std::string& text);
    void process_faults(int64_t k, double t_s, int64_t t_us);
    void publish_truth(int64_t t_us);
    void publish_leader(int64_t k, double t_s, int64_t t_us);
    void inject(int64_t k, int64_t t_us, const std::vector<Injection>& injections);
    void publish_state(const std::string& channel, const flock_aircraft_state_t& m);
    void attack(int64_t k, int64_t t_us, const Injection& inj);
    void publish_tick(int64_t k, int64_t t_us);
    void wait_commands(int64_t k);
    void wait_external(int64_t k, int64_t t_us);
    void hold(int64_t k);
    void fly(int64_t k, int64_t t_us);

    RunParts p_;
    const RunConfig& cfg_;
    Scenario& sc_;
    Bus& bus_;
    const double step_s_;
    const int64_t base_us_;
    const int64_t step_us_;
    const int64_t n_steps_;
    const std::vector<double>& commands_;
    std::vector<std::string> garbage_channels_;
    std::vector<flock_aircraft_state_t> leader_history_;  // published copies, for the delay fault
    std::vector<std::vector<uint8_t>> leader_sealed_;     // --sign: the same, as signed
    std::vector<int64_t> seq_;
    double leader_cmd_ = 0.0;
    bool holding_ = false;  // --hold-steps, until the driver's input ends
};

StepLoop::StepLoop(const RunParts& p, double step_s, int64_t base_us)
    : p_(p), cfg_(p.cfg), sc_(p.sc), bus_(p.bus), step_s_(step_s), base_us_(base_us),
      step_us_(static_cast<int64_t>(std::llround(step_s * 1e6))),
      n_steps_(static_cast<int64_t>(std::floor(p.cfg.duration_s / step_s + 1e-9))),
      commands_(p.commands), seq_(p.sc.ids.size(), 0), holding_(p.cfg.hold_steps && p.cfg.lockstep)
{
    garbage_channels_.push_back(HOST_CH_TICK);
    for (int id : sc_.ids) {
        garbage_channels_.push_back(chan(HOST_CH_STATE, id));
        if (id != sc_.leader_id) garbage_channels_.push_back(chan(HOST_CH_CMD, id));
    }
}

void StepLoop::event(int64_t t_us, int64_t step, int8_t kind, int id, const std::string& text)
{
    flock_bench_event_t e;
    e.utime = t_us;
    e.step = step;
    e.kind = kind;
    e.aircraft_id = id;
    e.text = const_cast<char*>(text.c_str());
    flock_bench_event_t_publish(bus_.lcm(), HOST_CH_BENCH_EVENT, &e);
    if (cfg_.verbose) std::fprintf(stderr, "flock-bench: t=%.0f s %s\n", (double)(t_us - base_us_) * 1e-6, text.c_str());
}

void StepLoop::run(RunInfo& info)
{
    info.publish(bus_.lcm(), base_us_);
    event(base_us_, 0, FLOCK_BENCH_EVENT_T_KIND_RUN_START, -1,
          "run start, seed " + std::to_string(cfg_.seed) + ", controller " + cfg_.controller);
    const int64_t mono_base = host_mono_us();
    for (int64_t k = 0; k <= n_steps_; ++k) {
        const double t_s = static_cast<double>(k) * step_s_;
        const int64_t t_us = base_us_ + k * step_us_;
        if (!cfg_.lockstep) {
            // Pace at wall-clock speed, serving LCM in between.
            const int64_t due = mono_base + 500000 + k * step_us_;
            bus_.handle_for(due - host_mono_us());
        }
        process_faults(k, t_s, t_us);
        if (cfg_.lockstep && k > 0) wait_external(k, t_us);
        for (size_t i = 0; i < sc_.ids.size(); ++i) {
            // real aircraft: its latest own report
            if (sc_.is_external(sc_.ids[i])) sample_external(sc_.aircraft[i], bus_.external_state(sc_.ids[i]));
        }
        // The leader decides its command for the coming step (it broadcasts its current setpoint).
        if (!sc_.is_external(sc_.leader_id)) {
            const TargetPath& tg = sc_.target;
            const double tvx = tg.speed_mps() * std::cos(tg.heading_rad());
            const double tvy = tg.speed_mps() * std::sin(tg.heading_rad());
            leader_cmd_ = p_.guidance.command(sc_.aircraft[0], tg.x_m(), tg.y_m(), tvx, tvy, leader_cmd_);
            sc_.aircraft[0].roll_cmd_rad = leader_cmd_;
        }
        publish_truth(t_us);
        publish_leader(k, t_s, t_us);
        publish_tick(k, t_us);
        if (cfg_.lockstep) {
            wait_commands(k);
        } else {
            bus_.serve(0);
        }
        p_.sum.steps = k;
        if (k == n_steps_) break;
        hold(k);
        fly(k, t_us);
    }
    const int64_t end_us = base_us_ + n_steps_ * step_us_;
    event(end_us, n_steps_, FLOCK_BENCH_EVENT_T_KIND_RUN_END, -1, "run end");
    info.publish(bus_.lcm(), end_us);
}

/// Kill faults due, then restarts due.
void StepLoop::process_faults(int64_t k, double t_s, int64_t t_us)
{
    for (const auto& [fi, id] : p_.faults.kills_due(t_s)) {
        if (!p_.fleet.running(id)) continue;  // not ours, or not running (yet)
        p_.faults.killed(fi);
        p_.fleet.kill(id, bus_);
        event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_PROCESS_KILLED, id, "follower " + std::to_string(id) + " killed (SIGKILL)");
    }
    for (int id : p_.faults.restarts_due(t_s)) {
        p_.fleet.restart(id, bus_);
        p_.sum.restarts++;
        event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_PROCESS_STARTED, id, "follower " + std::to_string(id) + " restarted");
    }
}

/// Ground truth: the target and every aircraft; then what the followers see of themselves.
void StepLoop::publish_truth(int64_t t_us)
{
    flock_target_state_t tm;
    tm.utime = t_us;
    tm.x_m = sc_.target.x_m();
    tm.y_m = sc_.target.y_m();
    tm.heading_rad = static_cast<float>(sc_.target.heading_rad());
    tm.speed_mps = static_cast<float>(sc_.target.speed_mps());
    flock_target_state_t_publish(bus_.lcm(), HOST_CH_TARGET, &tm);
    for (size_t i = 0; i < sc_.ids.size(); ++i) {
        const flock_aircraft_state_t m = to_msg(sc_.aircraft[i], sc_.ids[i], t_us, seq_[i]);
        flock_aircraft_state_t_publish(bus_.lcm(), chan(HOST_CH_TRUTH, sc_.ids[i]).c_str(), &m);
    }
    for (size_t i = 1; i < sc_.ids.size(); ++i) {
        if (sc_.is_external(sc_.ids[i])) continue;  // it reports itself
        const flock_aircraft_state_t m = to_msg(sc_.aircraft[i], sc_.ids[i], t_us, seq_[i]++);
        publish_state(chan(HOST_CH_STATE, sc_.ids[i]), m);
    }
}

/// The leader's state through the faults (silent, loss, delay), then the injections.
void StepLoop::publish_leader(int64_t k, double t_s, int64_t t_us)
{
    const int leader = sc_.leader_id;
    if (sc_.is_external(leader)) return;
    const std::string channel = chan(HOST_CH_STATE, leader);
    const flock_aircraft_state_t lm = to_msg(sc_.aircraft[0], leader, t_us, seq_[0]++);
    leader_history_.push_back(lm);
    if (p_.keys.on()) leader_sealed_.push_back(p_.keys.seal(leader, lm));
    const LeaderFate fate = p_.faults.leader_fate(t_s);
    if (fate.silent_changed) {
        event(t_us, k, fate.silent ? FLOCK_BENCH_EVENT_T_KIND_SILENT_START : FLOCK_BENCH_EVENT_T_KIND_SILENT_END,
              leader, fate.silent ? "leader silent" : "leader talking again");
    }
    if (fate.silent) {
        // nothing
    } else if (fate.dropped) {
        event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_LEADER_DROPPED, leader, "leader message dropped");
    } else if (fate.delayed) {
        const size_t back = fate.delay_steps;
        if (leader_history_.size() > back) {
            const size_t j = leader_history_.size() - 1 - back;
            if (p_.keys.on()) {
                // a delayed message is the one signed back then
                lcm_publish(bus_.lcm(), channel.c_str(), leader_sealed_[j].data(), static_cast<unsigned>(leader_sealed_[j].size()));
            } else {
                flock_aircraft_state_t_publish(bus_.lcm(), channel.c_str(), &leader_history_[j]);
            }
            event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_LEADER_DELAYED, leader,
                  "leader message delayed " + std::to_string(back * step_s_) + " s");
        }
    } else if (p_.keys.on()) {
        lcm_publish(bus_.lcm(), channel.c_str(), leader_sealed_.back().data(), static_cast<unsigned>(leader_sealed_.back().size()));
    } else {
        flock_aircraft_state_t_publish(bus_.lcm(), channel.c_str(), &lm);
    }
    inject(k, t_us, p_.faults.injections(t_s, lm, garbage_channels_));
}

void StepLoop::inject(int64_t k, int64_t t_us, const std::vector<Injection>& injections)
{
    const int leader = sc_.leader_id;
    for (const Injection& inj : injections) {
        if (inj.kind == Injection::Kind::garbage) {
            for (const auto& [c, junk] : inj.junk) {
                lcm_publish(bus_.lcm(), c.c_str(), junk.data(), static_cast<unsigned>(junk.size()));
            }
            event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_GARBAGE_SENT, -1,
                  std::to_string(static_cast<int>(inj.junk.size())) + " garbage messages sent");
        } else if (inj.kind == Injection::Kind::attack) {
            attack(k, t_us, inj);
        } else {
            flock_aircraft_state_t_publish(bus_.lcm(), chan(HOST_CH_STATE, leader).c_str(), &inj.message);
            event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_GARBAGE_SENT, leader, "implausible leader message: " + inj.what);
        }
    }
}

/// A state on its channel: signed with the aircraft's key under --sign, else plain.
void StepLoop::publish_state(const std::string& channel, const flock_aircraft_state_t& m)
{
    if (p_.keys.on()) {
        const std::vector<uint8_t> env = p_.keys.seal(m.aircraft_id, m);
        lcm_publish(bus_.lcm(), channel.c_str(), env.data(), static_cast<unsigned>(env.size()));
    } else {
        flock_aircraft_state_t_publish(bus_.lcm(), channel.c_str(), &m);
    }
}

/// One attack message on the leader's channel (faults.hpp), logged as KIND_ATTACK_SENT with
/// the fault's name first.
void StepLoop::attack(int64_t k, int64_t t_us, const Injection& inj)
{
    const int leader = sc_.leader_id;
    const std::string channel = chan(HOST_CH_STATE, leader);
    std::vector<uint8_t> bytes;
    std::string what;
    switch (inj.attack) {
    case Fault::Kind::spoof:
        // a counter far above the leader's: only the key can stop it
        bytes = p_.keys.seal_forged(leader, inj.message, (int64_t{1} << 40) + inj.n);
        what = "forged leader state signed with untrusted key " + p_.keys.attacker_id();
        break;
    case Fault::Kind::replay: {
        const size_t j = static_cast<size_t>(inj.n) % leader_sealed_.size();
        bytes = leader_sealed_[j];
        what = "leader's signed message of step " + std::to_string(j) + " re-sent";
        break;
    }
    case Fault::Kind::tamper: {
        // one byte flipped among those the signature covers after the key id and the length
        // (bytes 16..35 and 40..): a wrong signature for a trusted key, never a parse error
        bytes = leader_sealed_.back();
        const size_t span = bytes.size() - 20;
        size_t at = 16 + static_cast<size_t>(inj.draw % span);
        if (at >= 36) at += 4;
        bytes[at] ^= 0x01;
        what = "leader's signed message with byte " + std::to_string(at) + " flipped";
        break;
    }
    default: {
        flock_aircraft_state_t m = inj.message;
        const int n = flock_aircraft_state_t_encoded_size(&m);
        bytes.resize(static_cast<size_t>(n));
        flock_aircraft_state_t_encode(bytes.data(), 0, n, &m);
        what = "forged leader state, unsigned";
        break;
    }
    }
    lcm_publish(bus_.lcm(), channel.c_str(), bytes.data(), static_cast<unsigned>(bytes.size()));
    event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_ATTACK_SENT, leader, std::string(attack_name(inj.attack)) + ": " + what);
}

void StepLoop::publish_tick(int64_t k, int64_t t_us)
{
    flock_bench_tick_t tick;
    tick.utime = t_us;
    tick.step = k;
    tick.last = k == n_steps_ ? 1 : 0;
    flock_bench_tick_t_publish(bus_.lcm(), HOST_CH_TICK, &tick);
}

/// Lock-step: serves LCM until every live follower has answered tick k and the log holds its
/// answer (and so all it published before), at most --cmd-timeout-s of wall clock; an answer
/// there in time is used even when the log is late (it is written as the rest is served).
void StepLoop::wait_commands(int64_t k)
{
    const int64_t end = host_mono_us() + static_cast<int64_t>(cfg_.cmd_timeout_s * 1e6);
    for (;;) {
        bool all = bus_.tick_logged() >= k;
        for (const auto& [id, slot] : bus_.slots()) {
            const bool alive = p_.fleet.alive(id);
            if (alive && (slot.step != k || bus_.command_logged(id) < k)) all = false;
        }
        if (all) break;
        const int64_t left = end - host_mono_us();
        if (left <= 0) break;
        bus_.serve(static_cast<int>(std::max<int64_t>(1, left / 1000)));
    }
}

/// --hold-steps: between step k's answers and the next step, when every live follower has
/// handled all that step k sent it and nothing more is sent, says so on stdout and waits for a
/// line on stdin: what the driver does there (benchmarks/soak: the replay state's disk faults)
/// falls on the same simulated instant whatever the machine's load, and the wait is not one
/// of --cmd-timeout-s. End of input: the run goes on without holding.
void StepLoop::hold(int64_t k)
{
    if (!holding_) return;
    std::printf("flock-bench: held after step %lld\n", static_cast<long long>(k));
    std::fflush(stdout);
    int c;
    while ((c = std::getchar()) != EOF && c != '\n') {
    }
    if (c == EOF) holding_ = false;
}

/// Lock-step with a real aircraft: its bridge (flock-mavlink --bench-lockstep) lets it fly
/// from one tick to the next once its follower has answered, and holds it at its first state
/// stamped at or after the next tick's instant. Waits for that state, at most --cmd-timeout-s
/// of wall clock; a miss is a timing miss (the step then uses the latest state).
void StepLoop::wait_external(int64_t k, int64_t t_us)
{
    if (sc_.external.empty() || bus_.wait_external_until(t_us, cfg_.cmd_timeout_s)) return;
    p_.sum.external_late++;
    std::fprintf(stderr,
                 "flock-bench: timing miss: aircraft %d's state for step %lld (t = %.1f s) did not arrive within "
                 "--cmd-timeout-s %.1f s of wall clock; the step uses its latest state\n",
                 sc_.external.front(), static_cast<long long>(k), static_cast<double>(t_us - base_us_) * 1e-6,
                 cfg_.cmd_timeout_s);
}

/// Applies the commands (a missing one: the autopilot keeps its setpoint) and flies the step.
void StepLoop::fly(int64_t k, int64_t t_us)
{
    std::vector<double> setpoint(sc_.ids.size(), leader_cmd_);
    std::vector<char> simulated(sc_.ids.size());
    for (size_t i = 0; i < sc_.ids.size(); ++i) simulated[i] = sc_.is_external(sc_.ids[i]) ? 0 : 1;
    for (size_t i = 1; i < sc_.ids.size(); ++i) {
        const int id = sc_.ids[i];
        const CommandSlot& slot = bus_.slot(id);
        AircraftState& a = sc_.aircraft[i];
        const bool fresh = cfg_.lockstep ? slot.step == k : slot.step >= 0;
        double cmd = a.roll_cmd_rad;
        if (fresh && !slot.instruction) {
            p_.sum.commands_received++;  // answered, but "keep your setpoint"
        } else if (fresh) {
            p_.sum.commands_received++;
            const size_t want = nearest_command(commands_, slot.roll_cmd_rad);
            const size_t have = nearest_command(commands_, a.roll_cmd_rad);
            if ((want > have ? want - have : have - want) > 1) p_.sum.command_step_violations++;
            cmd = commands_[want];
        } else {
            p_.sum.commands_missed++;
            event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_COMMAND_MISSED, id,
                  "no command from follower " + std::to_string(id) + " for step " + std::to_string(k));
        }
        setpoint[i] = cmd;
    }
    p_.plant.step(sc_.aircraft, setpoint, simulated);
    sc_.target.advance(step_s_);
}

/// Each follower's table must fly the run's model and cost (they differ in the slot only):
/// the bench simulates one model, and its analysis measures one annulus.
void check_same_model(const PolicyTable& run, const PolicyTable& f, const std::string& path)
{
    const flock_table_t& a = run.table;
    const flock_table_t& b = f.table;
    if (run.commands != f.commands || a.step_s != b.step_s || a.airspeed_mean_mps != b.airspeed_mean_mps ||
        a.airspeed_sigma_mps != b.airspeed_sigma_mps || a.gravity_mps2 != b.gravity_mps2 || a.cost.a_m != b.cost.a_m ||
        a.cost.b_m != b.cost.b_m || a.cost.beta_per_m != b.cost.beta_per_m) {
        throw std::runtime_error("table '" + path +
                                 "' has another model or annulus than the first --table (command set, step, airspeed, "
                                 "gravity, a, b and beta must agree; only the slot may differ)");
    }
}

/// Each follower's slot (slots.hpp), from --slots and the cost of its table.
std::vector<Slot> flock_slots(const RunConfig& cfg, const PolicyTable& table)
{
    std::vector<flock_cost_params_t> costs(static_cast<size_t>(cfg.n_followers), table.table.cost);
    for (size_t i = 0; i < cfg.follower_tables.size(); ++i) {
        const PolicyTable ft = load_table(cfg.follower_tables[i]);
        check_same_model(table, ft, cfg.follower_tables[i]);
        costs[i] = ft.table.cost;
    }
    return resolve_slots(parse_slot_bearings(cfg.slots, cfg.n_followers), cfg.slot_width_deg, costs);
}

}  // namespace

RunSummary run_bench(const RunConfig& cfg)
{
    RunSummary sum;
    const int64_t wall_start = host_mono_us();
    check_config(cfg);
    const PolicyTable table = load_table(cfg.table_path);
    const std::vector<Slot> slots = flock_slots(cfg, table);
    const double step_s = table.table.step_s;
    std::string roll_desc;
    const bool kinematic = cfg.plant == "kinematic";
    const flockgen::RollData roll = kinematic ? load_roll(cfg.roll_path, table.commands, step_s, &roll_desc)
                                              : flockgen::RollData();
    if (!kinematic) roll_desc = "JSBSim Zagi under its autopilot (aircraft/zagi, docs/jsbsim.md)";
    const double sigma = cfg.airspeed_sigma_mps >= 0.0 ? cfg.airspeed_sigma_mps : table.table.airspeed_sigma_mps;
    const AircraftModel model(roll, table.commands, table.table.airspeed_mean_mps, sigma, table.table.gravity_mps2);
    const LeaderGuidance guidance(table.commands, cfg.standoff_m, cfg.leader_gain_per_s, table.table.gravity_mps2);
    if (cfg.netns) enter_private_netns();
    if (cfg.on_network) cfg.on_network();

    Scenario sc(cfg, table.table.airspeed_mean_mps);
    const std::unique_ptr<Plant> plant = make_plant(cfg, &model, step_s, sc);
    FaultSchedule faults(cfg.faults, cfg.seed, step_s);
    Bus bus(cfg.lcm_url, cfg.log_path, std::vector<int>(sc.ids.begin() + 1, sc.ids.end()), cfg.external);
    BenchKeys keys(cfg, sc.ids);
    for (const auto& [id, pub] : keys.external()) bus.trust_external(id, pub);
    Fleet fleet(cfg, sc.ids, find_follower(cfg.follower_exe));
    fleet.start(bus);
    if (!cfg.external.empty()) {
        // Wait for every real aircraft's first state, then start from where they are.
        if (!bus.wait_external(cfg.start_timeout_s)) {
            throw RunFailure("no FLOCK_STATE from an --external aircraft within --start-timeout-s");
        }
        for (size_t i = 0; i < sc.ids.size(); ++i) {
            if (sc.is_external(sc.ids[i])) sample_external(sc.aircraft[i], bus.external_state(sc.ids[i]));
        }
    }
    // Real time: the clock starts once every follower and real aircraft is up, so that the first
    // step's messages are not stamped with the time spent waiting for them. Lock-step: the fixed
    // epoch, or the real aircraft's clock, from its first state (where its bridge holds it).
    int64_t base_us = host_wall_us() + 500000;
    if (cfg.lockstep) base_us = cfg.external.empty() ? kLockstepEpochUs : bus.external_state(cfg.external.front()).utime;
    RunInfo info(cfg, table, roll_desc, sc, base_us, slots);
    StepLoop loop(RunParts{cfg, table.commands, *plant, guidance, sc, bus, fleet, faults, sum, keys}, step_s, base_us);
    loop.run(info);
    if (sum.external_late > 0) {
        std::fprintf(stderr, "flock-bench: timing miss: the real aircraft's state was late at %lld tick(s)\n",
                     static_cast<long long>(sum.external_late));
    }

    bus.handle_for(150000);  // drain what is still in flight into the log
    sum.follower_failures = fleet.stop_all();
    sum.bad_command_messages = bus.bad_commands();
    sum.refused_external_states = bus.refused_external();
    sum.logged_events = bus.events_logged();
    sum.wall_s = static_cast<double>(host_mono_us() - wall_start) * 1e-6;
    return sum;
}

}  // namespace flockbench

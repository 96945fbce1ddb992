// runner.cpp - see runner.hpp.
#include "runner.hpp"

#include <lcm/eventlog.h>
#include <lcm/lcm.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <memory>
#include <stdexcept>
#include <thread>

#include "flock/flock.h"
#include "flock/table.h"
#include "flock/flock_aircraft_state_t.h"
#include "flock/flock_bench_event_t.h"
#include "flock/flock_bench_info_t.h"
#include "flock/flock_bench_tick_t.h"
#include "flock/flock_roll_command_t.h"
#include "flock/flock_target_state_t.h"
#include "flockgen/error.hpp"
#include "flockgen/rng.hpp"
#include "flockgen/roll_data.hpp"
#include "scenario.hpp"

namespace flockbench {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr int64_t kLockstepEpochUs = 1600000000LL * 1000000LL;  // fixed clock: deterministic logs

int64_t mono_us()
{
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

int64_t wall_us()
{
    return std::chrono::duration_cast<std::chrono::microseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

std::vector<uint8_t> read_all(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open '" + path + "': " + std::strerror(errno));
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return bytes;
}

std::string self_dir()
{
    char buf[4096];
    const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return ".";
    buf[n] = '\0';
    std::string p(buf);
    const auto slash = p.rfind('/');
    return slash == std::string::npos ? "." : p.substr(0, slash);
}

std::string find_follower(const std::string& given)
{
    if (!given.empty()) {
        if (access(given.c_str(), X_OK) != 0) throw std::runtime_error("follower '" + given + "' is not executable");
        return given;
    }
    const std::string d = self_dir();
    for (const std::string& c : {d + "/flock-follower", d + "/../follower/flock-follower"}) {
        if (access(c.c_str(), X_OK) == 0) return c;
    }
    throw std::runtime_error("cannot find flock-follower next to flock-bench; give --follower PATH");
}

/// One follower process.
class FollowerProcess {
public:
    FollowerProcess(int id, std::vector<std::string> argv, std::string log_path)
        : id_(id), argv_(std::move(argv)), log_path_(std::move(log_path)) {}
    ~FollowerProcess() { stop(); }
    FollowerProcess(const FollowerProcess&) = delete;
    FollowerProcess& operator=(const FollowerProcess&) = delete;

    void start()
    {
        const pid_t parent = getpid();
        const pid_t pid = fork();
        if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
        if (pid == 0) {
            prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the bench
            if (getppid() != parent) _exit(127);
            if (!log_path_.empty()) {
                const int fd = open(log_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
                if (fd >= 0) {
                    dup2(fd, 1);
                    dup2(fd, 2);
                    close(fd);
                }
            }
            std::vector<char*> args;
            for (auto& a : argv_) args.push_back(const_cast<char*>(a.c_str()));
            args.push_back(nullptr);
            execv(args[0], args.data());
            std::fprintf(stderr, "flock-bench: cannot run %s: %s\n", args[0], std::strerror(errno));
            _exit(127);
        }
        pid_ = pid;
    }
    void kill_now()
    {
        if (pid_ > 0) {
            ::kill(pid_, SIGKILL);
            waitpid(pid_, nullptr, 0);
            pid_ = -1;
        }
    }
    /// Asks the process to end (it normally has, after the final tick); kills it if it
    /// has not after timeout. Returns false if it ended abnormally (non-zero exit status,
    /// or a signal other than our SIGTERM), or had to be killed.
    bool stop(double timeout_s = 2.0)
    {
        if (pid_ <= 0) return clean_;
        int status = 0;
        if (waitpid(pid_, &status, WNOHANG) == pid_) {
            pid_ = -1;
            note(status, false);
            return clean_;
        }
        ::kill(pid_, SIGTERM);
        const int64_t end = mono_us() + static_cast<int64_t>(timeout_s * 1e6);
        while (mono_us() < end) {
            if (waitpid(pid_, &status, WNOHANG) == pid_) {
                pid_ = -1;
                note(status, true);
                return clean_;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        kill_now();
        clean_ = false;
        return clean_;
    }
    /// Reaps the process if it ended by itself; true if it is running.
    bool running()
    {
        if (pid_ <= 0) return false;
        int status = 0;
        if (waitpid(pid_, &status, WNOHANG) == pid_) {
            pid_ = -1;
            note(status, false);
            return false;
        }
        return true;
    }
    bool clean() const { return clean_; }
    int id() const { return id_; }

private:
    int id_;
    std::vector<std::string> argv_;
    std::string log_path_;
    pid_t pid_ = -1;
    bool clean_ = true;
    void note(int status, bool sent_term)
    {
        if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
        if (sent_term && WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) return;
        clean_ = false;
    }
};

/// Latest command seen from one follower.
struct CommandSlot {
    bool started = false;     // its MODE_STARTING message arrived (since the last (re)start)
    int64_t step = -2;        // step of the latest command
    double roll_cmd_rad = 0.0;
    bool instruction = true;  // false for MODE_NO_OWN_STATE: keep the setpoint
};

/// Everything the LCM handler touches.
struct Bus {
    std::map<int, flock_aircraft_state_t> external;  // latest state of each real aircraft
    int64_t external_seen = 0;
    lcm_t* lcm = nullptr;
    lcm_eventlog_t* log = nullptr;
    int64_t event_num = 0;
    std::map<int, CommandSlot> slots;
    int64_t bad_commands = 0;
    bool verbose = false;
};

void on_any(const lcm_recv_buf_t* rbuf, const char* channel, void* user)
{
    Bus* bus = static_cast<Bus*>(user);
    lcm_eventlog_event_t ev;
    ev.eventnum = bus->event_num++;
    ev.timestamp = rbuf->recv_utime;
    ev.channellen = static_cast<int32_t>(std::strlen(channel));
    ev.datalen = static_cast<int32_t>(rbuf->data_size);
    ev.channel = const_cast<char*>(channel);
    ev.data = rbuf->data;
    lcm_eventlog_write_event(bus->log, &ev);

    if (std::strncmp(channel, "FLOCK_STATE_", 12) == 0 && !bus->external.empty()) {
        char* e = nullptr;
        const long sid = std::strtol(channel + 12, &e, 10);
        auto ext = bus->external.find(static_cast<int>(sid));
        flock_aircraft_state_t m;
        if (e != channel + 12 && *e == '\0' && ext != bus->external.end() && rbuf->data_size <= 0x7fffffff &&
            flock_aircraft_state_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &m) >= 0 &&
            m.aircraft_id == sid && std::isfinite(m.x_m) && std::isfinite(m.y_m) && std::isfinite(m.heading_rad) &&
            std::isfinite(m.roll_rad) && std::isfinite(m.airspeed_mps) && std::isfinite(m.roll_cmd_rad) &&
            std::fabs(m.x_m) < 1e6 && std::fabs(m.y_m) < 1e6 && m.airspeed_mps > 0.0f && m.airspeed_mps < 100.0f) {
            ext->second = m;
            bus->external_seen++;
        }
        return;
    }
    if (std::strncmp(channel, "FLOCK_CMD_", 10) != 0) return;
    char* end = nullptr;
    const long id = std::strtol(channel + 10, &end, 10);
    if (end == channel + 10 || *end != '\0') return;
    auto it = bus->slots.find(static_cast<int>(id));
    if (it == bus->slots.end()) return;
    flock_roll_command_t cmd;
    if (rbuf->data_size > 0x7fffffff ||
        flock_roll_command_t_decode(rbuf->data, 0, static_cast<int>(rbuf->data_size), &cmd) < 0 ||
        cmd.aircraft_id != id || !std::isfinite(cmd.roll_cmd_rad)) {
        bus->bad_commands++;
        return;
    }
    it->second.started = true;  // MODE_STARTING, or a node that was already running
    if (cmd.mode == FLOCK_ROLL_COMMAND_T_MODE_STARTING) return;
    it->second.step = cmd.step;
    it->second.roll_cmd_rad = cmd.roll_cmd_rad;
    it->second.instruction = cmd.mode != FLOCK_ROLL_COMMAND_T_MODE_NO_OWN_STATE;
}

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

}  // namespace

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

RunSummary run_bench(const RunConfig& cfg)
{
    RunSummary sum;
    const int64_t wall_start = mono_us();
    if (cfg.table_path.empty()) throw std::runtime_error("--table FILE is required");
    if (cfg.n_followers < 1 || cfg.n_followers > 16) throw std::runtime_error("--followers must be 1..16");
    if (!(cfg.duration_s > 0.0 && cfg.duration_s <= 24 * 3600.0)) throw std::runtime_error("--duration-s out of range");
    if (cfg.controller != "table" && cfg.controller != "pursuit") {
        throw std::runtime_error("--controller must be table or pursuit");
    }
    if (cfg.lcm_url.rfind("udpm://", 0) == 0 && !cfg.netns && cfg.lcm_url.find("ttl=0") == std::string::npos) {
        throw std::runtime_error("refusing udpm:// without ?ttl=0 outside a private namespace (see DEVELOPERS.md)");
    }

    // The table: command set, cost and model parameters.
    const std::vector<uint8_t> table_bytes = read_all(cfg.table_path);
    flock_table_t table;
    const int trc = flock_table_open(&table, table_bytes.data(), table_bytes.size());
    if (trc < 0) throw std::runtime_error("table '" + cfg.table_path + "': " + flock_strerror(trc));
    std::vector<double> commands;
    const flock_axis_t& cax = table.grid.axis[FLOCK_Z4];
    for (uint32_t i = 0; i < cax.count; ++i) commands.push_back(static_cast<double>(cax.first + static_cast<float>(i) * cax.step));
    const double step_s = table.step_s;
    const double sigma = cfg.airspeed_sigma_mps >= 0.0 ? cfg.airspeed_sigma_mps : table.airspeed_sigma_mps;

    // The roll-response data the aircraft fly.
    flockgen::RollData roll;
    std::string roll_desc;
    try {
        if (!cfg.roll_path.empty()) {
            roll = flockgen::read_roll_data(cfg.roll_path, step_s);
            roll_desc = cfg.roll_path;
        } else {
            flockgen::SyntheticRollParams p;
            roll = flockgen::SyntheticRollModel(p).collect(commands, step_s, 1000003ULL);
            roll_desc = "synthetic roll model (defaults, seed 1000003)";
        }
    } catch (const flockgen::Error& e) {
        throw std::runtime_error(e.what());
    }
    const AircraftModel model(roll, commands, table.airspeed_mean_mps, sigma, table.gravity_mps2);
    const LeaderGuidance guidance(commands, cfg.standoff_m, cfg.leader_gain_per_s);

    if (cfg.netns) enter_private_netns();

    // Scenario set-up (deterministic for the seed).
    flockgen::Rng setup_rng(cfg.seed * 0x9E3779B97F4A7C15ULL + 17);
    flockgen::Rng fault_rng(cfg.seed * 0x9E3779B97F4A7C15ULL + 29);
    TargetPath target(cfg.seed, cfg.target_min_speed_mps, cfg.target_max_speed_mps);
    const int leader_id = 0;
    std::vector<int> ids{leader_id};
    for (int i = 1; i <= cfg.n_followers; ++i) ids.push_back(i);
    std::vector<AircraftState> ac(ids.size());
    std::vector<flockgen::Rng> ac_rng;
    for (size_t i = 0; i < ids.size(); ++i) ac_rng.emplace_back(cfg.seed * 1000003ULL + 7919ULL * (i + 1));
    {
        // Leader on its standoff circle, flying the counter-clockwise tangent.
        const double bearing = (setup_rng.uniform01() * 2.0 - 1.0) * kPi;
        AircraftState& l = ac[0];
        l.x_m = target.x_m() + cfg.standoff_m * std::cos(bearing);
        l.y_m = target.y_m() + cfg.standoff_m * std::sin(bearing);
        l.heading_rad = flock_wrap_angle_d(bearing + kPi / 2.0);
        l.airspeed_mps = table.airspeed_mean_mps;
        l.altitude_m = cfg.leader_altitude_m;
        for (size_t i = 1; i < ids.size(); ++i) {
            AircraftState& f = ac[i];
            const double rng_m = cfg.start_min_range_m + (cfg.start_max_range_m - cfg.start_min_range_m) * setup_rng.uniform01();
            const double brg = (setup_rng.uniform01() * 2.0 - 1.0) * kPi;
            const double off = (cfg.start_min_heading_deg + (180.0 - cfg.start_min_heading_deg) * setup_rng.uniform01()) * kDeg;
            const double side = setup_rng.uniform01() < 0.5 ? -1.0 : 1.0;
            f.x_m = l.x_m + rng_m * std::cos(brg);
            f.y_m = l.y_m + rng_m * std::sin(brg);
            f.heading_rad = flock_wrap_angle_d(l.heading_rad + side * off);
            f.airspeed_mps = table.airspeed_mean_mps;
            f.altitude_m = cfg.follower_altitude_m + cfg.follower_altitude_step_m * static_cast<double>(i - 1);
        }
    }

    // LCM and the log.
    Bus bus;
    auto is_external = [&](int id) {
        return std::find(cfg.external.begin(), cfg.external.end(), id) != cfg.external.end();
    };
    for (int id : cfg.external) {
        if (id < 0 || id > cfg.n_followers) throw std::runtime_error("--external id " + std::to_string(id) + " is not an aircraft of the run");
        if (cfg.lockstep) throw std::runtime_error("--external needs --realtime (a real aircraft does not wait for the bench's clock)");
        bus.external[id].utime = -1;
    }
    bus.verbose = cfg.verbose;
    bus.log = lcm_eventlog_create(cfg.log_path.c_str(), "w");
    if (bus.log == nullptr) throw std::runtime_error("cannot write log '" + cfg.log_path + "': " + std::strerror(errno));
    struct LogCloser { lcm_eventlog_t* l; ~LogCloser() { lcm_eventlog_destroy(l); } } log_closer{bus.log};
    bus.lcm = lcm_create(cfg.lcm_url.c_str());
    if (bus.lcm == nullptr) throw std::runtime_error("cannot create LCM for '" + cfg.lcm_url + "'");
    struct LcmCloser { lcm_t* l; ~LcmCloser() { lcm_destroy(l); } } lcm_closer{bus.lcm};
    lcm_subscribe(bus.lcm, ".*", on_any, &bus);
    for (size_t i = 1; i < ids.size(); ++i) bus.slots[ids[i]] = CommandSlot{};

    auto handle_for = [&](int64_t us) {
        const int64_t end = mono_us() + us;
        for (;;) {
            const int64_t left = end - mono_us();
            if (left <= 0) break;
            lcm_handle_timeout(bus.lcm, static_cast<int>(std::max<int64_t>(1, left / 1000)));
        }
    };
    int64_t base_us = cfg.lockstep ? kLockstepEpochUs : wall_us() + 1000000;
    auto event = [&](int64_t t_us, int64_t step, int8_t kind, int id, const std::string& text) {
        flock_bench_event_t e;
        e.utime = t_us;
        e.step = step;
        e.kind = kind;
        e.aircraft_id = id;
        e.text = const_cast<char*>(text.c_str());
        flock_bench_event_t_publish(bus.lcm, "FLOCK_BENCH_EVENT", &e);
        if (cfg.verbose) std::fprintf(stderr, "flock-bench: t=%.0f s %s\n", (double)(t_us - base_us) * 1e-6, text.c_str());
    };

    // Followers.
    const std::string follower_exe = find_follower(cfg.follower_exe);
    std::map<int, std::unique_ptr<FollowerProcess>> procs;
    for (size_t i = 1; i < ids.size(); ++i) {
        const int id = ids[i];
        if (std::find(cfg.no_spawn.begin(), cfg.no_spawn.end(), id) != cfg.no_spawn.end()) continue;
        std::vector<std::string> argv{follower_exe, "--id", std::to_string(id), "--leader", std::to_string(leader_id),
                                      "--table", cfg.table_path, "--controller", cfg.controller,
                                      "--lcm-url", cfg.lcm_url,
                                      "--max-runtime-s", std::to_string(static_cast<int>(cfg.duration_s * 4 + 600))};
        if (cfg.lockstep) argv.push_back("--lockstep");
        for (const auto& a : cfg.follower_args) argv.push_back(a);
        const std::string logp = cfg.follower_log_dir.empty() ? "" : cfg.follower_log_dir + "/follower" + std::to_string(id) + ".txt";
        procs[id] = std::make_unique<FollowerProcess>(id, argv, logp);
    }
    auto wait_started = [&](const std::vector<int>& which) {
        const int64_t end = mono_us() + static_cast<int64_t>(cfg.start_timeout_s * 1e6);
        for (;;) {
            bool all = true;
            for (int id : which) all = all && bus.slots[id].started;
            if (all) return true;
            if (mono_us() > end) return false;
            lcm_handle_timeout(bus.lcm, 20);
        }
    };
    {
        std::vector<int> started;
        for (auto& [id, p] : procs) {
            p->start();
            started.push_back(id);
        }
        if (!wait_started(started)) throw std::runtime_error("a follower did not come up within --start-timeout-s (see its stderr)");
        // Followers that run elsewhere announce themselves the same way; wait for them too.
        if (!cfg.no_spawn.empty() && !wait_started(cfg.no_spawn)) throw std::runtime_error("an external follower (--no-spawn) did not announce itself");
    }
    if (!cfg.lockstep) base_us = wall_us() + 500000;
    if (!cfg.external.empty()) {
        // Wait for every real aircraft's first state, then start from where they are.
        const int64_t end = mono_us() + static_cast<int64_t>(cfg.start_timeout_s * 1e6);
        for (;;) {
            bool all = true;
            for (auto& [id, m] : bus.external) all = all && m.utime > 0;
            if (all) break;
            if (mono_us() > end) throw std::runtime_error("no FLOCK_STATE from an --external aircraft within --start-timeout-s");
            lcm_handle_timeout(bus.lcm, 20);
        }
    }
    auto sample_external = [&](size_t i) {
        const flock_aircraft_state_t& m = bus.external.at(ids[i]);
        ac[i].x_m = m.x_m;
        ac[i].y_m = m.y_m;
        ac[i].heading_rad = m.heading_rad;
        ac[i].roll_rad = m.roll_rad;
        ac[i].airspeed_mps = m.airspeed_mps;
        ac[i].roll_cmd_rad = m.roll_cmd_rad;
        ac[i].altitude_m = m.altitude_m;
    };
    for (size_t i = 0; i < ids.size(); ++i) {
        if (is_external(ids[i])) sample_external(i);
    }

    // Run description, first message of the log's content.
    flock_bench_info_t info;
    std::string faults_desc = describe_faults(cfg.faults);
    std::vector<int32_t> info_ids(ids.begin(), ids.end());
    std::vector<float> info_alt;
    std::vector<int8_t> info_sim;
    for (size_t i = 0; i < ids.size(); ++i) {
        info_alt.push_back(static_cast<float>(ac[i].altitude_m));
        info_sim.push_back(is_external(ids[i]) ? 0 : 1);
    }
    info.utime = base_us;
    info.seed = static_cast<int64_t>(cfg.seed);
    info.step_s = static_cast<float>(step_s);
    info.duration_s = static_cast<float>(cfg.duration_s);
    info.lockstep = cfg.lockstep ? 1 : 0;
    info.controller = const_cast<char*>(cfg.controller.c_str());
    info.roll_data = const_cast<char*>(roll_desc.c_str());
    info.table = const_cast<char*>(cfg.table_path.c_str());
    info.table_config_hash = static_cast<int64_t>(table.config_hash);
    info.faults = const_cast<char*>(faults_desc.c_str());
    info.a_m = table.cost.a_m;
    info.b_m = table.cost.b_m;
    info.beta_per_m = table.cost.beta_per_m;
    info.recover_g_m = static_cast<float>(cfg.recover_g_m);
    info.recover_hold_s = static_cast<float>(cfg.recover_hold_s);
    info.for_min_rad = static_cast<float>(-152.0 * kDeg);
    info.for_max_rad = static_cast<float>(32.0 * kDeg);
    info.sensor_sigma_rad = static_cast<float>(cfg.sensor_sigma_deg * kDeg);
    info.leader_id = leader_id;
    info.n_aircraft = static_cast<int32_t>(ids.size());
    info.aircraft_id = info_ids.data();
    info.altitude_m = info_alt.data();
    info.simulated = info_sim.data();
    flock_bench_info_t_publish(bus.lcm, "FLOCK_BENCH_INFO", &info);
    event(base_us, 0, FLOCK_BENCH_EVENT_T_KIND_RUN_START, -1, "run start, seed " + std::to_string(cfg.seed) + ", controller " + cfg.controller);

    const int64_t step_us = static_cast<int64_t>(std::llround(step_s * 1e6));
    const int64_t n_steps = static_cast<int64_t>(std::floor(cfg.duration_s / step_s + 1e-9));
    std::vector<flock_aircraft_state_t> leader_history;  // published copies, for the delay fault
    std::vector<int64_t> seq(ids.size(), 0);
    std::map<int, double> restart_at;  // killed follower -> restart time
    std::set<size_t> kills_done;       // kill faults already carried out
    bool silent_on = false;
    int implausible_k = 0;
    double prev_leader_cmd = 0.0;
    const int64_t mono_base = mono_us();

    for (int64_t k = 0; k <= n_steps; ++k) {
        const double t_s = static_cast<double>(k) * step_s;
        const int64_t t_us = base_us + k * step_us;
        if (!cfg.lockstep) {
            // Pace at wall-clock speed, serving LCM in between.
            const int64_t due = mono_base + 500000 + k * step_us;
            handle_for(due - mono_us());
        }
        // Process faults: kill and restart.
        for (size_t fi = 0; fi < cfg.faults.size(); ++fi) {
            const Fault& f = cfg.faults[fi];
            if (f.kind != Fault::Kind::kill || kills_done.count(fi)) continue;
            const int id = static_cast<int>(f.value);
            auto it = procs.find(id);
            if (it == procs.end()) continue;
            if (t_s >= f.t0_s && it->second->running()) {  // the first instant at or after T0
                kills_done.insert(fi);
                it->second->kill_now();
                bus.slots[id].started = false;
                restart_at[id] = f.t1_s;
                event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_PROCESS_KILLED, id, "follower " + std::to_string(id) + " killed (SIGKILL)");
            }
        }
        for (auto it = restart_at.begin(); it != restart_at.end();) {
            if (t_s >= it->second) {
                procs[it->first]->start();
                sum.restarts++;
                if (!wait_started({it->first})) throw std::runtime_error("restarted follower did not come up");
                event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_PROCESS_STARTED, it->first, "follower " + std::to_string(it->first) + " restarted");
                it = restart_at.erase(it);
            } else {
                ++it;
            }
        }

        for (size_t i = 0; i < ids.size(); ++i) {
            if (is_external(ids[i])) sample_external(i);  // real aircraft: its latest own report
        }
        // The leader decides its command for the coming step (it broadcasts its current setpoint).
        if (!is_external(leader_id)) {
            const double tvx = target.speed_mps() * std::cos(target.heading_rad());
            const double tvy = target.speed_mps() * std::sin(target.heading_rad());
            prev_leader_cmd = guidance.command(ac[0], target.x_m(), target.y_m(), tvx, tvy, prev_leader_cmd);
            ac[0].roll_cmd_rad = prev_leader_cmd;
        }
        // Ground truth.
        {
            flock_target_state_t tm;
            tm.utime = t_us;
            tm.x_m = target.x_m();
            tm.y_m = target.y_m();
            tm.heading_rad = static_cast<float>(target.heading_rad());
            tm.speed_mps = static_cast<float>(target.speed_mps());
            flock_target_state_t_publish(bus.lcm, "FLOCK_TARGET", &tm);
            for (size_t i = 0; i < ids.size(); ++i) {
                const flock_aircraft_state_t m = to_msg(ac[i], ids[i], t_us, seq[i]);
                flock_aircraft_state_t_publish(bus.lcm, chan("FLOCK_TRUTH_", ids[i]).c_str(), &m);
            }
        }
        // What the followers see: their own state, and the leader's through the faults.
        for (size_t i = 1; i < ids.size(); ++i) {
            if (is_external(ids[i])) continue;  // it reports itself
            const flock_aircraft_state_t m = to_msg(ac[i], ids[i], t_us, seq[i]++);
            flock_aircraft_state_t_publish(bus.lcm, chan("FLOCK_STATE_", ids[i]).c_str(), &m);
        }
        if (!is_external(leader_id)) {
            const flock_aircraft_state_t lm = to_msg(ac[0], leader_id, t_us, seq[0]++);
            leader_history.push_back(lm);
            bool silent = false, drop = false;
            double delay_s = 0.0;
            for (const Fault& f : cfg.faults) {
                if (!f.active(t_s)) continue;
                if (f.kind == Fault::Kind::silent) silent = true;
                if (f.kind == Fault::Kind::loss && fault_rng.uniform01() < f.value) drop = true;
                if (f.kind == Fault::Kind::delay) delay_s = std::max(delay_s, f.value);
            }
            if (silent != silent_on) {
                silent_on = silent;
                event(t_us, k, silent ? FLOCK_BENCH_EVENT_T_KIND_SILENT_START : FLOCK_BENCH_EVENT_T_KIND_SILENT_END,
                      leader_id, silent ? "leader silent" : "leader talking again");
            }
            if (silent) {
                // nothing
            } else if (drop) {
                event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_LEADER_DROPPED, leader_id, "leader message dropped");
            } else if (delay_s > 0.0) {
                const size_t back = static_cast<size_t>(std::llround(delay_s / step_s));
                if (leader_history.size() > back) {
                    flock_aircraft_state_t_publish(bus.lcm, chan("FLOCK_STATE_", leader_id).c_str(),
                                                   &leader_history[leader_history.size() - 1 - back]);
                    event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_LEADER_DELAYED, leader_id,
                          "leader message delayed " + std::to_string(back * step_s) + " s");
                }
            } else {
                flock_aircraft_state_t_publish(bus.lcm, chan("FLOCK_STATE_", leader_id).c_str(), &lm);
            }
            for (const Fault& f : cfg.faults) {
                if (!f.active(t_s)) continue;
                if (f.kind == Fault::Kind::garbage) {
                    std::vector<std::string> chans{"FLOCK_TICK"};
                    for (int id : ids) {
                        chans.push_back(chan("FLOCK_STATE_", id));
                        if (id != leader_id) chans.push_back(chan("FLOCK_CMD_", id));
                    }
                    for (int n = 0; n < static_cast<int>(f.value); ++n) {
                        for (const auto& c : chans) {
                            std::vector<uint8_t> junk(1 + fault_rng.index(200));
                            for (auto& b : junk) b = static_cast<uint8_t>(fault_rng.index(256));
                            lcm_publish(bus.lcm, c.c_str(), junk.data(), static_cast<unsigned>(junk.size()));
                        }
                    }
                    event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_GARBAGE_SENT, -1,
                          std::to_string(static_cast<int>(f.value) * static_cast<int>(chans.size())) + " garbage messages sent");
                }
                if (f.kind == Fault::Kind::implausible) {
                    flock_aircraft_state_t bad = lm;
                    bad.seq = -1;
                    std::string what;
                    switch (implausible_k++ % 6) {
                    case 0: bad.x_m = std::nan(""); what = "NaN position"; break;
                    case 1: bad.x_m += 5000.0; bad.utime = t_us + 1; what = "position jump of 5 km"; break;
                    case 2: bad.utime = t_us + 3600LL * 1000000; what = "timestamp 1 h in the future"; break;
                    case 3: bad.utime = t_us - 3600LL * 1000000; what = "timestamp 1 h in the past"; break;
                    case 4: bad.aircraft_id = 99; bad.utime = t_us + 1; what = "wrong aircraft id"; break;
                    default: bad.airspeed_mps = 400.0f; bad.utime = t_us + 1; what = "airspeed 400 m/s"; break;
                    }
                    flock_aircraft_state_t_publish(bus.lcm, chan("FLOCK_STATE_", leader_id).c_str(), &bad);
                    event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_GARBAGE_SENT, leader_id, "implausible leader message: " + what);
                }
            }
        }
        // The clock.
        {
            flock_bench_tick_t tick;
            tick.utime = t_us;
            tick.step = k;
            tick.last = k == n_steps ? 1 : 0;
            flock_bench_tick_t_publish(bus.lcm, "FLOCK_TICK", &tick);
        }
        if (cfg.lockstep) {
            // Wait for every live follower's answer to this tick.
            const int64_t end = mono_us() + static_cast<int64_t>(cfg.cmd_timeout_s * 1e6);
            for (;;) {
                bool all = true;
                for (auto& [id, slot] : bus.slots) {
                    const bool alive = procs.count(id) ? procs[id]->running() : true;
                    if (alive && slot.step != k) all = false;
                }
                if (all) break;
                const int64_t left = end - mono_us();
                if (left <= 0) break;
                lcm_handle_timeout(bus.lcm, static_cast<int>(std::max<int64_t>(1, left / 1000)));
            }
        } else {
            lcm_handle_timeout(bus.lcm, 0);
        }
        sum.steps = k;
        if (k == n_steps) break;

        // Apply the commands (a missing one: the autopilot keeps its setpoint) and fly the step.
        for (size_t i = 1; i < ids.size(); ++i) {
            CommandSlot& slot = bus.slots[ids[i]];
            const bool fresh = cfg.lockstep ? slot.step == k : slot.step >= 0;
            double cmd = ac[i].roll_cmd_rad;
            if (fresh && !slot.instruction) {
                sum.commands_received++;  // answered, but "keep your setpoint"
            } else if (fresh) {
                sum.commands_received++;
                const size_t want = nearest_command(commands, slot.roll_cmd_rad);
                const size_t have = nearest_command(commands, ac[i].roll_cmd_rad);
                if ((want > have ? want - have : have - want) > 1) sum.command_step_violations++;
                cmd = commands[want];
            } else {
                sum.commands_missed++;
                event(t_us, k, FLOCK_BENCH_EVENT_T_KIND_COMMAND_MISSED, ids[i],
                      "no command from follower " + std::to_string(ids[i]) + " for step " + std::to_string(k));
            }
            if (!is_external(ids[i])) model.step(ac[i], cmd, ac_rng[i]);
        }
        if (!is_external(leader_id)) model.step(ac[0], prev_leader_cmd, ac_rng[0]);
        target.advance(step_s);
    }
    event(base_us + n_steps * step_us, n_steps, FLOCK_BENCH_EVENT_T_KIND_RUN_END, -1, "run end");
    info.utime = base_us + n_steps * step_us;
    flock_bench_info_t_publish(bus.lcm, "FLOCK_BENCH_INFO", &info);
    handle_for(150000);  // drain what is still in flight into the log
    for (auto& [id, p] : procs) {
        if (!p->stop()) sum.follower_failures++;
    }
    sum.bad_command_messages = bus.bad_commands;
    sum.logged_events = bus.event_num;
    sum.wall_s = static_cast<double>(mono_us() - wall_start) * 1e-6;
    return sum;
}

}  // namespace flockbench

// fleet.cpp - see fleet.hpp.
#include "fleet.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "keys.hpp"
#include "self_exe.hpp"
#include "errors.hpp"

namespace flockbench {

std::string find_follower(const std::string& given)
{
    if (!given.empty()) {
        if (access(given.c_str(), X_OK) != 0) throw std::runtime_error("follower '" + given + "' is not executable");
        return given;
    }
    const std::string d = executable_dir();
    for (const std::string& c : {d + "/flock-follower", d + "/../follower/flock-follower"}) {
        if (access(c.c_str(), X_OK) == 0) return c;
    }
    throw std::runtime_error("cannot find flock-follower next to flock-bench; give --follower PATH");
}

std::string follower_table(const RunConfig& cfg, int id)
{
    if (cfg.follower_tables.empty()) return cfg.table_path;
    if (id < 1 || static_cast<size_t>(id) > cfg.follower_tables.size()) {
        throw std::runtime_error("no --table for follower " + std::to_string(id));
    }
    return cfg.follower_tables[static_cast<size_t>(id) - 1];
}

std::vector<std::string> follower_argv(const RunConfig& cfg, const std::string& exe, int id, int leader_id)
{
    std::vector<std::string> argv{exe, "--id", std::to_string(id), "--leader", std::to_string(leader_id),
                                  "--table", follower_table(cfg, id), "--controller", cfg.controller,
                                  "--lcm-url", cfg.lcm_url,
                                  "--max-runtime-s", std::to_string(static_cast<int>(cfg.duration_s * 4 + 600))};
    if (cfg.lockstep) argv.push_back("--lockstep");
    for (const auto& a : signing_args(cfg, id, leader_id)) argv.push_back(a);
    if (!cfg.sign) argv.push_back("--allow-unsigned");  // the bench's default: unsigned, on purpose
    for (const auto& a : cfg.follower_args) argv.push_back(a);
    return argv;
}

FollowerProcess::FollowerProcess(int id, std::vector<std::string> argv, std::string log_path)
    : id_(id), argv_(std::move(argv)), log_path_(std::move(log_path))
{
}

/// In the child: none of the bench's descriptors (its LCM sockets, whose multicast queues
/// nobody would read, the log) goes on into the follower.
static void close_inherited()
{
#ifdef SYS_close_range
    if (syscall(SYS_close_range, 3U, ~0U, 0U) == 0) return;
#endif
    for (int fd = 3; fd < 1024; fd++) close(fd);
}

void FollowerProcess::start()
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
        close_inherited();
        std::vector<char*> args;
        for (auto& a : argv_) args.push_back(const_cast<char*>(a.c_str()));
        args.push_back(nullptr);
        execv(args[0], args.data());
        std::fprintf(stderr, "flock-bench: cannot run %s: %s\n", args[0], std::strerror(errno));
        _exit(127);
    }
    pid_ = pid;
}

void FollowerProcess::kill_now()
{
    if (pid_ > 0) {
        ::kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        pid_ = -1;
    }
}

bool FollowerProcess::stop(double timeout_s)
{
    if (pid_ <= 0) return clean_;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        note(status, false);
        return clean_;
    }
    ::kill(pid_, SIGTERM);
    const int64_t end = host_mono_us() + static_cast<int64_t>(timeout_s * 1e6);
    while (host_mono_us() < end) {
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

bool FollowerProcess::running()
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

void FollowerProcess::note(int status, bool sent_term)
{
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
    if (sent_term && WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) return;
    clean_ = false;
}

Fleet::Fleet(const RunConfig& cfg, const std::vector<int>& ids, const std::string& follower_exe)
    : no_spawn_(cfg.no_spawn), start_timeout_s_(cfg.start_timeout_s)
{
    for (size_t i = 1; i < ids.size(); ++i) {
        const int id = ids[i];
        if (std::find(cfg.no_spawn.begin(), cfg.no_spawn.end(), id) != cfg.no_spawn.end()) continue;
        const std::string logp =
            cfg.follower_log_dir.empty() ? "" : cfg.follower_log_dir + "/follower" + std::to_string(id) + ".txt";
        procs_[id] = std::make_unique<FollowerProcess>(id, follower_argv(cfg, follower_exe, id, ids[0]), logp);
    }
}

void Fleet::start(Bus& bus)
{
    std::vector<int> started;
    for (auto& [id, p] : procs_) {
        p->start();
        started.push_back(id);
    }
    if (!bus.wait_started(started, start_timeout_s_)) {
        throw RunFailure("a follower did not come up within --start-timeout-s (see its stderr)");
    }
    // Followers that run elsewhere announce themselves the same way; wait for them too.
    if (!no_spawn_.empty() && !bus.wait_started(no_spawn_, start_timeout_s_)) {
        throw RunFailure("an external follower (--no-spawn) did not announce itself");
    }
}

bool Fleet::alive(int id)
{
    return procs_.count(id) ? procs_[id]->running() : true;
}

bool Fleet::running(int id)
{
    auto it = procs_.find(id);
    return it != procs_.end() && it->second->running();
}

void Fleet::kill(int id, Bus& bus)
{
    procs_.at(id)->kill_now();
    bus.slot(id).started = false;
}

void Fleet::restart(int id, Bus& bus)
{
    procs_.at(id)->start();
    if (!bus.wait_started({id}, start_timeout_s_)) throw RunFailure("restarted follower did not come up");
}

int64_t Fleet::stop_all()
{
    int64_t failures = 0;
    for (auto& [id, p] : procs_) {
        if (!p->stop()) failures++;
    }
    return failures;
}

}  // namespace flockbench

// progress.hpp - progress bar with rate and ETA on stderr.
//
// On a terminal: one line redrawn in place at most 4 times a second.
// Otherwise (a log file, a pipe): a plain line every 10 % of the work.
// add() is thread-safe and cheap (one atomic add; printing is try-locked).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

namespace flockgen {

class Progress {
public:
    /// total: work units (gather-accumulates); unit: what the rate counts.
    Progress(uint64_t total, std::string label, bool quiet, std::FILE* out = stderr);
    void add(uint64_t units);
    /// Ends the bar (newline on a terminal). Idempotent.
    void finish();
    double elapsed_s() const;

private:
    void print(uint64_t done, bool final_line);
    uint64_t total_;
    std::string label_;
    bool quiet_, tty_;
    std::FILE* out_;
    std::atomic<uint64_t> done_{0};
    std::mutex mutex_;
    std::chrono::steady_clock::time_point start_;
    double last_print_s_ = -1.0;
    int last_decile_ = 0;
    bool finished_ = false;
};

/// "1m23s" style duration.
std::string format_duration(double seconds);

}  // namespace flockgen

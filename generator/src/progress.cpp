// progress.cpp - see progress.hpp.
#include "flockgen/progress.hpp"

#include <unistd.h>

#include <cmath>

namespace flockgen {

std::string format_duration(double seconds)
{
    if (!std::isfinite(seconds) || seconds < 0) return "?";
    char buf[32];
    const long s = std::lround(seconds);
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
    else if (s >= 60)
        std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
    else
        std::snprintf(buf, sizeof buf, "%.1fs", seconds);
    return buf;
}

Progress::Progress(uint64_t total, std::string label, bool quiet, std::FILE* out)
    : total_(total ? total : 1),
      label_(std::move(label)),
      quiet_(quiet),
      tty_(isatty(fileno(out)) != 0),
      out_(out),
      start_(std::chrono::steady_clock::now())
{
}

double Progress::elapsed_s() const
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::add(uint64_t units)
{
    const uint64_t done = done_.fetch_add(units, std::memory_order_relaxed) + units;
    if (quiet_) return;
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    print(done, false);
}

void Progress::print(uint64_t done, bool final_line)
{
    const double t = elapsed_s();
    const double frac = static_cast<double>(done) / static_cast<double>(total_);
    const double rate = t > 0 ? static_cast<double>(done) / t : 0.0;
    const double eta = rate > 0 ? static_cast<double>(total_ - std::min(done, total_)) / rate : NAN;
    if (tty_) {
        if (!final_line && t - last_print_s_ < 0.25) return;
        last_print_s_ = t;
        const int width = 30;
        const int fill = static_cast<int>(frac * width);
        std::string bar(static_cast<size_t>(fill), '#');
        bar.resize(width, ' ');
        std::fprintf(out_, "\r%s [%s] %5.1f%%  %.2e/s  elapsed %s  ETA %s   ", label_.c_str(), bar.c_str(),
                     100.0 * frac, rate, format_duration(t).c_str(), format_duration(eta).c_str());
        if (final_line) std::fputc('\n', out_);
        std::fflush(out_);
    } else {
        const int decile = static_cast<int>(frac * 10.0);
        if (!final_line && decile <= last_decile_) return;
        last_decile_ = decile;
        std::fprintf(out_, "%s: %5.1f%%  %.2e/s  elapsed %s  ETA %s\n", label_.c_str(), 100.0 * frac, rate,
                     format_duration(t).c_str(), format_duration(final_line ? 0.0 : eta).c_str());
        std::fflush(out_);
    }
}

void Progress::finish()
{
    std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    finished_ = true;
    if (!quiet_ && tty_) print(done_.load(), true);
}

}  // namespace flockgen

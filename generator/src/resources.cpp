// resources.cpp - see resources.hpp.
#include "flockgen/resources.hpp"

#include <cstdio>
#include <cstring>

namespace flockgen {

namespace {
uint64_t read_kib(const char* file, const char* key)
{
    std::FILE* f = std::fopen(file, "r");
    if (!f) return 0;
    char line[256];
    uint64_t v = 0;
    const size_t n = std::strlen(key);
    while (std::fgets(line, sizeof line, f)) {
        if (std::strncmp(line, key, n) == 0) {
            unsigned long long kib = 0;
            if (std::sscanf(line + n, " %llu", &kib) == 1) v = kib * 1024ull;
            break;
        }
    }
    std::fclose(f);
    return v;
}
}  // namespace

uint64_t available_memory_bytes() { return read_kib("/proc/meminfo", "MemAvailable:"); }
uint64_t peak_rss_bytes() { return read_kib("/proc/self/status", "VmHWM:"); }

std::string format_bytes(uint64_t bytes)
{
    char buf[32];
    const double b = static_cast<double>(bytes);
    if (b >= 1024.0 * 1024 * 1024)
        std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1024.0 * 1024 * 1024));
    else if (b >= 1024.0 * 1024)
        std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
    else
        std::snprintf(buf, sizeof buf, "%.0f KiB", b / 1024.0);
    return buf;
}

}  // namespace flockgen

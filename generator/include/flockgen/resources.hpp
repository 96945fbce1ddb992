// resources.hpp - what the machine offers (memory, peak use).
#pragma once

#include <cstdint>
#include <string>

namespace flockgen {

/// MemAvailable from /proc/meminfo in bytes (0 if unknown).
uint64_t available_memory_bytes();
/// Peak resident set size of this process so far, bytes (VmHWM).
uint64_t peak_rss_bytes();
/// "1.23 GiB" style.
std::string format_bytes(uint64_t bytes);

}  // namespace flockgen

// libFuzzer target: the sweep list parser of `flockgen sweep` (generator/src/sweep.cpp).
// Any input must either be rejected with flockgen::Error or give entries with valid,
// unique names, each of whose configs builds or is rejected with flockgen::Error.
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>

#include "flockgen/error.hpp"
#include "flockgen/sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<flockgen::SweepEntry> entries;
    try {
        entries = flockgen::parse_sweep_list(text, "fuzz", "");
    } catch (const flockgen::Error&) {
        return 0;
    }
    if (entries.empty()) std::abort();  // an empty list must be an error
    std::set<std::string> names;
    for (const auto& e : entries) {
        if (e.name.empty() || e.name.size() > 64 || e.name.find('/') != std::string::npos || e.name[0] == '.')
            std::abort();  // a name that is not a plain file name got through
        if (!names.insert(e.name).second) std::abort();  // a duplicate name got through
        if (!e.config.empty()) continue;  // no files read while fuzzing
        try {
            (void)e.build("fuzz");
        } catch (const flockgen::Error&) {
        }
    }
    return 0;
}

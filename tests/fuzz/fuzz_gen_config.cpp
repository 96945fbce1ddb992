// libFuzzer target: flockgen's TOML configuration parser and validation.
// Any input must either be rejected with flockgen::Error or give a config whose
// canonical text parses back to itself and whose grid the runtime accepts.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "flockgen/config.hpp"
#include "flockgen/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    flockgen::Config c = flockgen::Config::preset("tiny");
    try {
        flockgen::apply_toml_text(c, text, "fuzz");
        c.validate();
    } catch (const flockgen::Error&) {
        return 0;
    }
    const flock_grid_t g = c.grid();
    if (flock_grid_validate(&g) != FLOCK_OK) std::abort();  // validate() let a bad grid through
    flockgen::Config d;
    try {
        flockgen::apply_toml_text(d, c.canonical_toml(), "canonical");
        d.validate();
    } catch (const flockgen::Error&) {
        std::abort();  // the canonical text of a valid config must be valid
    }
    if (d.canonical_toml() != c.canonical_toml()) std::abort();
    return 0;
}

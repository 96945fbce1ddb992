// sweep.hpp - the list of configs that `flockgen sweep` solves (docs/generator.md).
//
// One config per line, whitespace-separated words; '#' starts a comment:
//   NAME [preset=P] [config=FILE.toml] [KEY=VALUE ...]
// NAME ([A-Za-z0-9._-], at most 64 characters, unique) names the outputs
// NAME.h5, NAME.flkt and NAME.tsv; preset (default flock, as flockgen solve), then config (a TOML
// file, relative to the list's directory), then the --set overrides in order.
//
// Example:
//   std::vector<SweepEntry> e = parse_sweep_list(text, "runs.txt", ".");
//   Config c = e[0].build();
#pragma once

#include <string>
#include <vector>

#include "flockgen/config.hpp"

namespace flockgen {

struct SweepEntry {
    std::string name;
    std::string preset = "flock";  // flockgen's default preset
    std::string config;                  ///< TOML file ("" = none), already joined with the list's directory
    std::vector<std::string> overrides;  ///< KEY=VALUE, as --set takes them
    unsigned line = 0;

    /// The config: the preset, the file, the overrides. Throws Error ("LIST line N: ...").
    Config build(const std::string& origin) const;
};

/// Parses a sweep list. origin names it in errors; dir is prefixed to relative
/// config paths. Throws Error on a malformed line, a duplicate name or an empty list.
std::vector<SweepEntry> parse_sweep_list(const std::string& text, const std::string& origin, const std::string& dir);

/// The summary table's header and one row (tab-separated).
extern const char* const kSweepHeader;

}  // namespace flockgen

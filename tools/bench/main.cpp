// flock-bench - the hardware-in-the-loop bench: `run` flies a scenario with one
// flock-follower process per follower over LCM and records the LCM event log;
// `analyze` recomputes metrics and figures from a log. See docs/bench.md.
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>

#include "analysis.hpp"
#include "errors.hpp"
#include "faults.hpp"
#include "flock/host/exit.h"
#include "runner.hpp"
#include "self_exe.hpp"
#include "view.hpp"

namespace {

std::string plot_script()
{
    if (const char* env = std::getenv("FLOCK_PLOT_SCRIPT")) return env;
    const std::string dir = flockbench::executable_dir();
    for (const std::string& c : {dir + "/flock-bench-plot", std::string(FLOCK_PYTHON_BUILD_DIR) + "/flock-bench-plot"}) {
        if (access(c.c_str(), X_OK) == 0) return c;
    }
    return "";
}

int do_analyze(const std::string& log, const std::string& out, bool plot, bool quiet)
{
    if (mkdir(out.c_str(), 0755) != 0 && errno != EEXIST) {
        std::fprintf(stderr, "flock-bench: cannot create '%s': %s\n", out.c_str(), std::strerror(errno));
        return HOST_EXIT_IO;
    }
    const flockbench::RunMetrics m = flockbench::analyze_log(log, out, true);
    if (!quiet) std::fputs(flockbench::format_metrics(m).c_str(), stdout);
    if (plot) {
        const std::string script = plot_script();
        if (script.empty()) {
            std::fprintf(stderr, "flock-bench: plotting script not found (set FLOCK_PLOT_SCRIPT)\n");
            return HOST_EXIT_FAILURE;
        }
        const std::string cmd = "'" + script + "' '" + out + "'";
        if (std::system(cmd.c_str()) != 0) {
            std::fprintf(stderr, "flock-bench: plotting failed (%s)\n", cmd.c_str());
            return HOST_EXIT_FAILURE;
        }
        if (!quiet) std::printf("figures: %s/trajectories.png %s/flocking.png %s/sensing.png\n", out.c_str(), out.c_str(), out.c_str());
    }
    if (!quiet) std::printf("metrics: %s/metrics.json, time series: %s/timeseries.csv\n", out.c_str(), out.c_str());
    return HOST_EXIT_OK;
}

/// CLI11's refusal as the one line every flock program prints; --help exits 0.
int refuse(const CLI::App& app, const CLI::ParseError& e)
{
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "flock-bench: %s\n", e.what());
    return HOST_EXIT_USAGE;
}

/// The run's summary line on stdout, the real aircraft's refused states (signed, with real
/// aircraft), and the followers that ended abnormally on stderr.
void print_summary(const flockbench::RunConfig& cfg, const flockbench::RunSummary& s)
{
    std::printf("flock-bench: %lld steps, %lld commands, %lld missed, %lld restarts, %lld follower failures, "
                "%lld over-step requests, %lld bad command messages, %lld log events, %.2f s wall; log %s\n",
                static_cast<long long>(s.steps), static_cast<long long>(s.commands_received),
                static_cast<long long>(s.commands_missed), static_cast<long long>(s.restarts),
                static_cast<long long>(s.follower_failures),
                static_cast<long long>(s.command_step_violations),
                static_cast<long long>(s.bad_command_messages), static_cast<long long>(s.logged_events),
                s.wall_s, cfg.log_path.c_str());
    if (cfg.sign && !cfg.external.empty()) {
        std::printf("flock-bench: %lld real aircraft states refused (not signed by the aircraft's key, or replayed)\n",
                    static_cast<long long>(s.refused_external_states));
    }
    if (s.follower_failures > 0) {
        std::fprintf(stderr, "flock-bench: %lld follower process(es) ended abnormally (see their stderr)\n",
                     static_cast<long long>(s.follower_failures));
    }
}

/// The wall-clock bounds of a run (never waited for by a run whose processes keep up).
void add_wait_options(CLI::App* run, flockbench::RunConfig& cfg)
{
    run->add_option("--cmd-timeout-s", cfg.cmd_timeout_s, "lock-step: wait per command (wall clock)")->capture_default_str();
    run->add_option("--start-timeout-s", cfg.start_timeout_s,
                    "wait this long for each follower to come up and for an --external aircraft's first state")
        ->capture_default_str();
    run->add_flag("--hold-steps", cfg.hold_steps,
                  "lock-step: after each step's answers print 'flock-bench: held after step K' on stdout and wait "
                  "for a line on stdin (end of input: hold no more), so that a driving program acts between two steps");
}

void add_analysis_options(CLI::App* run, flockbench::RunConfig& cfg)
{
    run->add_option("--recover-g", cfg.recover_g_m, "analysis: g threshold for recovery, m")->capture_default_str();
    run->add_option("--recover-hold-s", cfg.recover_hold_s, "analysis: how long g must stay below it")->capture_default_str();
    run->add_option("--sensor-sigma-deg", cfg.sensor_sigma_deg, "analysis: geolocation angular error")->capture_default_str();
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"flock-bench: hardware-in-the-loop bench for flock followers (see docs/bench.md)"};
    app.require_subcommand(1);

    flockbench::RunConfig cfg;
    std::vector<std::string> fault_specs;
    std::string analyze_dir;
    bool plot = true;
    bool realtime = false;
    bool no_netns = false;
    int view_port = -1;
    CLI::App* run = app.add_subcommand("run", "fly a scenario and record it as an LCM event log");
    std::vector<std::string> tables;
    run->add_option("-t,--table", tables,
                    "policy table (.flkt): command set, cost, model; once for every follower, or once per follower "
                    "in id order (repeatable)")
        ->required()
        ->allow_extra_args(false);
    run->add_option("--slots", cfg.slots, "each follower's slot: bearings from the leader's heading, deg, one per follower (e.g. 90,-90); default: the tables'");
    run->add_option("--slot-width-deg", cfg.slot_width_deg, "width of the --slots slots, deg (default: the tables', else 60)");
    run->add_option("-r,--roll", cfg.roll_path, "roll-response HDF5 the aircraft fly (default: the synthetic roll model)");
    run->add_option("--plant", cfg.plant, "what flies the aircraft: kinematic (the policy's model) | jsbsim (6-DoF Zagi, docs/bench.md)")->capture_default_str();
    run->add_option("--wind", cfg.wind, "jsbsim: steady wind SPEED@FROM_DEG, m/s and deg clockwise from north (e.g. 5@270)");
    run->add_option("--turbulence", cfg.turbulence, "jsbsim: off | light | moderate | severe (MIL-F-8785C; default off)");
    run->add_option("--turbulence-field", cfg.turbulence_field,
                    "jsbsim: field (one gust field for the flock; default) | shared (one stream for all) | "
                    "independent (each aircraft its own stream: the worst case)");
    run->add_option("--jsbsim-plant", cfg.jsbsim_plant, "jsbsim: the plant program (default: flock-jsbsim, the Python program of python/flock, with the project's venv python)");
    run->add_option("-o,--log", cfg.log_path, "LCM event log to write")->capture_default_str();
    run->add_option("-s,--seed", cfg.seed, "scenario seed (target path, start, noise, faults)")->capture_default_str();
    run->add_option("-d,--duration-s", cfg.duration_s, "scenario length, s")->capture_default_str();
    run->add_option("-c,--controller", cfg.controller, "follower controller: table | pursuit")->capture_default_str();
    run->add_option("-n,--followers", cfg.n_followers, "number of followers")->capture_default_str();
    run->add_flag("--realtime", realtime, "pace at wall-clock speed (for hardware); default lock-step");
    run->add_option("--lcm-url", cfg.lcm_url, "LCM provider")->capture_default_str();
    run->add_flag("--no-netns", no_netns, "do not make a private network namespace (only with memq or ?ttl=0)");
    run->add_option("--follower", cfg.follower_exe, "flock-follower executable");
    run->add_option("--follower-arg", cfg.follower_args, "extra argument for every follower (repeatable)");
    run->add_option("--no-spawn", cfg.no_spawn, "follower id run elsewhere, e.g. on a companion computer (repeatable)");
    run->add_option("--external", cfg.external, "aircraft id flown by real hardware that publishes its own FLOCK_STATE_<id> (repeatable with --realtime; lock-step: one, held at each tick by flock-mavlink --bench-lockstep)");
    run->add_option("--follower-log-dir", cfg.follower_log_dir, "write each follower's stderr to DIR/followerN.txt");
    run->add_option("--fault", fault_specs, "KIND[:VALUE]@T0-T1, repeatable: loss:RATE, delay:SEC, silent, kill:ID, garbage:N, implausible, spoof, replay, tamper, unsigned");
    run->add_flag("--sign", cfg.sign, "sign every aircraft state with keys made for this run; the followers trust them (docs/security.md)");
    run->add_option("--key-dir", cfg.key_dir, "with --sign: where the run's keys and the followers' replay states go (default: LOG.keys)");
    run->add_option("--leader-altitude-m", cfg.leader_altitude_m)->capture_default_str();
    run->add_option("--follower-altitude-m", cfg.follower_altitude_m, "first follower; next ones +30 m")->capture_default_str();
    run->add_option("--standoff-m", cfg.standoff_m, "leader's orbit radius around the target")->capture_default_str();
    run->add_option("--leader-gain", cfg.leader_gain_per_s, "leader heading-rate gain, 1/s")->capture_default_str();
    run->add_option("--target-speed-min", cfg.target_min_speed_mps)->capture_default_str();
    run->add_option("--target-speed-max", cfg.target_max_speed_mps)->capture_default_str();
    run->add_option("--start-range-min-m", cfg.start_min_range_m)->capture_default_str();
    run->add_option("--start-range-max-m", cfg.start_max_range_m)->capture_default_str();
    run->add_option("--airspeed-sigma", cfg.airspeed_sigma_mps, "m/s (default: the table's)");
    add_wait_options(run, cfg);
    add_analysis_options(run, cfg);
    run->add_option("--analyze", analyze_dir, "after the run, analyze the log into DIR");
    run->add_flag("!--no-plot", plot, "with --analyze: CSV and JSON only, no PNG figures");
    run->add_flag("-v,--verbose", cfg.verbose, "print bench events");
    run->add_option("--view", view_port, "serve flock-view's page of the run at http://127.0.0.1:PORT/ (default 8470; 0: any free port)")
        ->expected(0, 1)->default_str("8470")->type_name("[PORT]");

    std::string log_in, out_dir = "analysis";
    bool plot2 = true;
    CLI::App* an = app.add_subcommand("analyze", "recompute metrics and figures from a bench log");
    an->add_option("log", log_in, "LCM event log of a bench run")->required();
    an->add_option("-o,--out", out_dir, "output directory")->capture_default_str();
    an->add_flag("!--no-plot", plot2, "CSV and JSON only, no PNG figures");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return refuse(app, e);
    }
    try {
        if (run->parsed()) {
            cfg.table_path = tables.front();
            if (tables.size() > 1) cfg.follower_tables = tables;
            cfg.lockstep = !realtime;
            cfg.netns = !no_netns;
            for (const auto& s : fault_specs) cfg.faults.push_back(flockbench::parse_fault(s));
            std::unique_ptr<flockbench::ViewProcess> view;
            if (run->count("--view") > 0) {
                view = std::make_unique<flockbench::ViewProcess>(view_port);
                cfg.on_network = [&view, &cfg] { view->start(cfg.lcm_url); };
            }
            const flockbench::RunSummary s = flockbench::run_bench(cfg);
            if (view) view->stop();
            print_summary(cfg, s);
            const int rc = analyze_dir.empty() ? 0 : do_analyze(cfg.log_path, analyze_dir, plot, false);
            return rc != 0 ? rc : (s.follower_failures > 0 ? HOST_EXIT_FAILURE : HOST_EXIT_OK);
        }
        return do_analyze(log_in, out_dir, plot2, false);
    } catch (const flockbench::InputError& e) {
        std::fprintf(stderr, "flock-bench: %s\n", e.what());
        return HOST_EXIT_BAD_INPUT;
    } catch (const flockbench::IoError& e) {
        std::fprintf(stderr, "flock-bench: %s\n", e.what());
        return HOST_EXIT_IO;
    } catch (const flockbench::RunFailure& e) {
        std::fprintf(stderr, "flock-bench: %s\n", e.what());
        return HOST_EXIT_FAILURE;
    } catch (const std::exception& e) {  // a bad option or run configuration
        std::fprintf(stderr, "flock-bench: %s\n", e.what());
        return HOST_EXIT_USAGE;
    }
}

// plant.hpp - what flies the simulated aircraft of a bench run, behind one interface:
// the kinematic plant (the generator's stochastic model, AircraftModel in scenario.hpp; the
// default) and the JSBSim plant (every aircraft a 6-DoF Zagi under its autopilot, flown by
// the lock-step plant process flock-jsbsim, python/flock/jsbsim.py, protocol in docs/jsbsim.md).
// See docs/bench.md, "The plant".
#pragma once

#include <sys/types.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "flockgen/rng.hpp"
#include "run_config.hpp"
#include "scenario.hpp"

namespace flockbench {

/// Flies every simulated aircraft of a run through one decision step.
class Plant {
public:
    virtual ~Plant() = default;
    /// Flies aircraft[i] (those with simulated[i]) one step with roll setpoint setpoint_rad[i]
    /// (a member of the command set); updates their states in place.
    virtual void step(std::vector<AircraftState>& aircraft, const std::vector<double>& setpoint_rad,
                      const std::vector<char>& simulated) = 0;
};

/// The kinematic plant: AircraftModel::step() with each aircraft's own random stream.
class KinematicPlant : public Plant {
public:
    KinematicPlant(const AircraftModel& model, std::vector<flockgen::Rng>& rng) : model_(model), rng_(rng) {}
    void step(std::vector<AircraftState>& aircraft, const std::vector<double>& setpoint_rad,
              const std::vector<char>& simulated) override;

private:
    const AircraftModel& model_;
    std::vector<flockgen::Rng>& rng_;
};

/// Steady wind and turbulence of the JSBSim plant (flock-bench run --wind, --turbulence).
struct Wind {
    double speed_mps = 0.0;
    double from_deg = 0.0;  // where it comes from, clockwise from north
};

/// "SPEED@FROM_DEG" (e.g. 5@270): speed 0..15 m/s, direction -360..360 deg. Throws
/// std::runtime_error with one line.
Wind parse_wind(const std::string& text);

/// The plant process's command line: cfg.jsbsim_plant if given (run as it is), else the
/// program flock-jsbsim (python/) next to flock-bench (install tree) or in the build tree,
/// which runs the project venv's python (FLOCK_PYTHON, else the one the build was configured
/// with). Throws std::runtime_error (one line) if the program or the venv is missing.
std::vector<std::string> jsbsim_plant_argv(const RunConfig& cfg);

/// The JSBSim plant: one plant process for all simulated aircraft, fed JSON lines over a
/// pipe (docs/jsbsim.md). Construction sends init with the aircraft's start states and
/// overwrites them with the plant's (trimmed) ones. Throws std::runtime_error on a plant
/// error, with its one line.
class JsbsimPlant : public Plant {
public:
    JsbsimPlant(const std::vector<std::string>& argv, uint64_t seed, double step_s, const Wind& wind,
                const std::string& turbulence, const std::string& turbulence_field, std::vector<AircraftState>& aircraft,
                const std::vector<char>& simulated);
    ~JsbsimPlant() override;
    JsbsimPlant(const JsbsimPlant&) = delete;
    JsbsimPlant& operator=(const JsbsimPlant&) = delete;
    void step(std::vector<AircraftState>& aircraft, const std::vector<double>& setpoint_rad,
              const std::vector<char>& simulated) override;

private:
    /// Sends one request line, reads the reply, and copies its states into aircraft.
    void exchange(const std::string& request, std::vector<AircraftState>& aircraft,
                  const std::vector<char>& simulated);
    std::string name_;
    pid_t pid_ = -1;
    FILE* to_ = nullptr;
    FILE* from_ = nullptr;
};

/// The run's plant (cfg.plant), for the scenario's aircraft. Throws std::runtime_error.
std::unique_ptr<Plant> make_plant(const RunConfig& cfg, const AircraftModel* model, double step_s, Scenario& sc);

/// One line naming the plant, for bench_info_t.plant and the docs ("kinematic", "jsbsim").
std::string plant_name(const RunConfig& cfg);

}  // namespace flockbench

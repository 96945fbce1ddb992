"""flock's Python tools and their shared code (docs/architecture.md: the layers; README: the layout).

Programs (each module has main(); the build tree's python/<program> and the installed
bin/<program> run them with the project's Python; flock-launch, of the standard
library alone, with the system's python3):

  flock.launch          flock-launch          the companion computer's follower and bridge from one TOML file
  flock.rollid          flock-rollid          roll-response identification, writes roll.h5
  flock.fit_leader      flock-fit-leader      the leader's command chain from logs
  flock.jsbsim          flock-jsbsim          the JSBSim 6-DoF plant process of flock-bench
  flock.sim_autopilot   flock-sim-autopilot   a simulated ArduPlane for flock-mavlink
  flock.bench_plot      flock-bench-plot      figures of one flock-bench run
  flock.view            flock-view            the flock's LCM traffic, live or from a log, in the browser
  flock.autopilot_steps (no program)          step responses of the Zagi's autopilot

Shared code: flock.cli (the command line, exit codes, the refusal line), flock.files (the one
atomic writer), flock.programs (the C++ programs run from Python: flockgen, the one writer of
roll.h5), flock.angles, flock.table (the table header, CRC checked).

Modules generated at build time (CMake, python/CMakeLists.txt) live in the build tree's
python/flock/ and join this package through its __path__: flock.lcmtypes, the LCM message
classes (lcm-gen --python from lcmtypes/flock/*.lcm); flock.table_format, the table
format's constants (from runtime/include/flock/table_format.h); flock.host, the exit codes and
LCM channel names every program shares (from host/include/flock/host/exit.h and channels.h).
"""
import pkgutil

# The build tree's python/flock/ (on PYTHONPATH, set by the program wrappers and the tests)
# holds the generated modules: it becomes part of this package.
__path__ = pkgutil.extend_path(__path__, __name__)

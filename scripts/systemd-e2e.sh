#!/usr/bin/env bash
# The service end to end under a real systemd (tests/systemd/e2e_systemd.sh): flock@follower and
# flock@mavlink installed by `cmake --install`, with signed state, against simulated ArduPlanes;
# the replay state kept across `systemctl restart`, a SIGKILL answered by Restart=on-failure,
# a replay state the service cannot write refused at start. About 45 s; needs root. Not part of
# the default test run (it boots systemd as PID 1 of its own namespaces).
# usage: scripts/systemd-e2e.sh [BUILD_DIR]     (default build/dev; built with -DFLOCK_BUILD_TESTS=ON)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/dev}
table=$build/tests/work/tiny.flkt
[ -f "$table" ] || ctest --test-dir "$build" -R '^fixture\.tiny_table$' --output-on-failure >/dev/null
# the simulated ArduPlane: the build's wrapper (python/flock-tool.in)
sim=$build/python/flock-sim-autopilot
[ -x "$sim" ] || { echo "systemd-e2e.sh: no $sim (build with the venv: scripts/setup.sh)" >&2; exit 4; }
exec bash tests/systemd/e2e_systemd.sh "$build" . "$table" "$sim" "$build/tests/systemd/e2e"

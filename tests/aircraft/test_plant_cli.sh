#!/usr/bin/env bash
# The plant as a bench spawns it: the build tree's python/flock-jsbsim (the wrapper, with the venv python),
# JSON lines in and out through a pipe; a bad request ends it with status 3 (a bad input) and one stderr line.
set -euo pipefail
plant=${1:?usage: test_plant_cli.sh PATH/TO/flock-jsbsim}
out=$(printf '%s\n' \
  '{"op":"init","seed":5,"wind":{"speed_mps":5,"from_deg":270},"turbulence":"light","aircraft":[{"id":7,"altitude_m":170}]}' \
  '{"op":"step","roll_setpoints_rad":[0.1745]}' '{"op":"quit"}' | "$plant")
[ "$(printf '%s\n' "$out" | wc -l)" -eq 3 ] || { echo "expected 3 reply lines, got: $out"; exit 1; }
printf '%s\n' "$out" | sed -n 2p | grep -q '"ok": true, "t_s": 2.0, "aircraft": \[{"id": 7,' || { echo "bad step reply: $out"; exit 1; }
printf '%s\n' "$out" | sed -n 3p | grep -qx '{"ok": true}' || { echo "bad quit reply: $out"; exit 1; }
set +e
err=$(printf '{"op":"step","roll_setpoints_rad":[0]}\n' | "$plant" 2>&1 >/dev/null)
rc=$?
set -e
[ $rc -eq 3 ] || { echo "step before init: exit $rc, expected 3"; exit 1; }
[ "$err" = "flock-jsbsim: error: step before init" ] || { echo "unexpected stderr: $err"; exit 1; }
echo "plant cli: ok"

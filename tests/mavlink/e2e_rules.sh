#!/bin/sh
# The bridge's rules end to end, one scenario each (tests/mavlink/check_e2e_rules.py names them):
# cmd_source (a steady follower) -> LCM -> flock-mavlink -> MAVLink/UDP on 127.0.0.1 ->
# flock-sim-autopilot, whose scenario runs by events (what the bridge sends and says), not by
# the clock, and ends itself ("end"); --duration-s is only the cap. In a private network namespace.
# Time: the bridge and the autopilot share the autopilot's simulated clock (--clock autopilot,
# --lockstep, paced to the wall clock as cmd_source is), so the bounds the checks put on how soon
# the bridge reacts are simulated time. gcs_and_move stays on the wall clock: a ground station
# that speaks first and an autopilot that moves to a new port leave steps no bridge can answer;
# so does reboot_short (a reboot the bridge must notice by the telemetry's silence alone).
# usage: e2e_rules.sh FLOCK_MAVLINK SIM_AUTOPILOT CMD_SOURCE WORKDIR SCENARIO
set -eu
bridge=$1 sim=$2 src=$3 work=$4 kind=$5
rm -rf "$work"
mkdir -p "$work"
roll=0.2 cap=25 bargs="" simargs="--mode GUIDED" clock=lockstep
case $kind in
  fence_guided)
    bargs="--accept-risk fence"
    simargs="--mode GUIDED --param FENCE_ENABLE=1,FENCE_ACTION=6 --events targets+6/fence;text~HELD/fence_clear;wait=2/mode=LOITER;text~hold^cleared/mode=GUIDED;targets+4/end" ;;
  fence_into_guided)
    bargs="--accept-risk fence"
    simargs="--mode LOITER --param FENCE_ENABLE=1,FENCE_ACTION=6 --events text~pre-flight^check^passed/fence;wait=3/fence_clear;wait=1.5/end" ;;
  avoidance)
    bargs="--accept-risk avoid-recovery"
    simargs="--mode GUIDED --param AVD_ENABLE=1,AVD_F_RCVRY=1 --events targets+6/avoid;text~HELD/avoid_end;wait=2/mode=LOITER;text~hold^cleared/mode=GUIDED;targets+4/end" ;;
  preflight_refuse)
    simargs="--mode GUIDED --param STICK_MIXING=1 --events text~STICK_MIXING=1/mark;wait=2/param=STICK_MIXING:0;targets+4/end" ;;
  stick_mismatch)
    bargs="--accept-risk stick-mixing"
    simargs="--mode GUIDED --param STICK_MIXING=1 --events targets+4/stick=10;text~MISMATCH/stick=0;text~COMMANDING/end" ;;
  stall_mismatch)
    roll=0.5236 bargs="--accept-risk stall"
    simargs="--mode GUIDED --param AIRSPEED_MIN=17 --events text~MISMATCH/mark;wait=1/end" ;;
  gcs_resume)
    bargs="--accept-risk fence --gcs-sysid 255"
    simargs="--mode GUIDED --param FENCE_ENABLE=1,FENCE_ACTION=6 --events targets+6/fence;text~HELD/resume_from=254;wait=0.5/resume;text~resume^refused/fence_clear;text~breach^over/resume;targets+4/end" ;;
  gcs_and_move)
    simargs="--mode GUIDED --gcs-heartbeats --events targets+6/move;targets+6/end" clock=wall ;;
  manual)
    simargs="--mode MANUAL --no-airspeed --events wait=11/end" ;;
  reboot)
    # two reboots, 2 s silent each, the first back in GUIDED, the second in MANUAL
    cap=40
    simargs="--mode GUIDED --events targets+6/reboot=2;text~pre-flight^check^passed/mark;targets+6/reboot=2:MANUAL;wait=6/end" ;;
  reboot_short)
    # a reboot shorter than the link timeout, 1 s silent, back with HEARTBEATs only (its rates
    # forgotten): on the wall clock, as on an aircraft, since the lock-step clock's SYSTEM_TIME
    # would show the new boot at once
    cap=30 clock=wall
    simargs="--mode GUIDED --events targets+24/reboot=1;text~pre-flight^check^passed/mark;targets+6/end" ;;
  *) echo "e2e_rules.sh: unknown scenario $kind" >&2; exit 2 ;;
esac
# the autopilot's wall-clock wait for each answer is a bound for a starved bridge, never waited
if [ $clock = lockstep ]; then bargs="$bargs --clock autopilot" simargs="--lockstep --lockstep-wait-s 30 $simargs"; fi
ns="$(cd "$(dirname "$0")/../../scripts" && pwd)/netns.sh"  # a private network namespace, LCM multicast on its loopback
# the spaces inside the events are written as "^" above (one shell word); put them back
"$ns" sh -c '
  set -eu
  url="udpm://239.255.76.67:7667?ttl=0"
  w=$4
  "$3" "$url" 1 $7 $((${8} + 5)) &
  cpid=$!
  "$1" --id 1 --origin 46.5197,6.6323,380 --udp-listen 127.0.0.1:14550 --lcm-url "$url" $5 \
    --max-runtime-s $((${8} + 5)) 2>"$w/bridge.txt" &
  bpid=$!
  trap "kill \$bpid \$cpid 2>/dev/null || true" EXIT
  set -- "$2" "$6" "$8" "$w"
  sim=$1 simargs=$2 cap=$3
  events=$(printf "%s" "$simargs" | sed -n "s/.*--events \([^ ]*\).*/\1/p" | tr "^" " ")
  rest=$(printf "%s" "$simargs" | sed "s/--events [^ ]*//")
  "$sim" --out 127.0.0.1:14550 --origin 46.5197,6.6323,380 $rest ${events:+--events "$events"} \
    --duration-s "$cap" --log "$w/sim.json" 2>"$w/sim.txt"
  kill -INT $bpid 2>/dev/null || true
  wait $bpid || true
  kill $cpid 2>/dev/null || true
  wait $cpid || true' sh "$bridge" "$sim" "$src" "$work" "$bargs" "$simargs" "$roll" "$cap"
/usr/bin/python3 "$(dirname "$0")/check_e2e_rules.py" "$work" "$kind" "$cap"

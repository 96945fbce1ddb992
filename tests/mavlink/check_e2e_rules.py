"""Checks of tests/mavlink/e2e_rules.sh: the simulated autopilot's record (what it received from
flock-mavlink and when its scenario's events fired, on its own clock) and the bridge's log.
usage: check_e2e_rules.py WORKDIR SCENARIO CAP_S

Margin: where a check bounds how soon the bridge reacts, the bound is the autopilot's report
period (SYS_STATUS / FENCE_STATUS at 2 Hz, HEARTBEAT at 1 Hz) plus 0.5 s. On the shared simulated
clock (every scenario but gcs_and_move) that 0.5 s is never used and a lost lock-step is named;
on the wall clock it is for two processes' scheduling on a loaded machine, and a miss says
"timing miss" so it is not taken for a wrong rule."""
import json
import re
import sys

work, kind, cap = sys.argv[1], sys.argv[2], float(sys.argv[3])
sim = json.load(open(work + "/sim.json"))
log = open(work + "/bridge.txt").read()
bad = []
forced = [a["t"] for a in sim["attitude_targets"] if "roll" in a]
texts = [(s["t"], s["text"]) for s in sim["statustext"]]
events = {}
for e in sim["events"]:   # the first time of each action (mode=, param=, stick= by their name)
    events.setdefault(e["action"].split("=")[0], e["t"])
ev_list = [(e["t"], e["action"]) for e in sim["events"]]
tm = sim.get("time", {"clock": "wall"})
if tm["clock"] == "lockstep" and tm["misses"]:
    bad.append("timing miss under load: lock-step lost, flock-mavlink did not answer the autopilot's step within "
               "the wall-clock wait (--lockstep-wait-s) at %s s of simulated time (machine starved)" % tm["misses"][:5])
print("events: " + "; ".join("%.2f %s" % e for e in ev_list))
print("statustext: " + "; ".join("%.2f %s" % t for t in texts))
print("roll targets accepted: %d (%s)" % (len(forced), ", ".join("%.2f" % t for t in forced[:3] + forced[-3:])))
if not ev_list or ev_list[-1][1] != "end":
    bad.append("the scenario reached its end event before the %.0f s cap (events fired: %s): the bridge did not "
               "do what the next event waits for, or a timing miss on a loaded machine" % (cap, ev_list))


def between(t0, t1):
    return [t for t in forced if t0 < t <= t1]


def said(sub, t0=-1.0, t1=1e9):
    return [t for t, s in texts if sub in s and t0 <= t <= t1]


def pilot_mode_times(mode):
    return [e["t"] for e in sim["events"] if e["action"] == "mode=" + mode]


def check_hold(start_action, clear_action, reason):
    t_stop = events.get(start_action)
    t_clear = events.get(clear_action)
    t_back = (pilot_mode_times("GUIDED") or [None])[-1]
    if t_stop is None or t_clear is None or t_back is None:
        return
    late = between(t_stop + 1.0, t_back)
    if between(t_stop, t_stop + 1.0) and late:
        bad.append("no roll target later than 1.0 s after the %s (%d, first %.2f s after): a wrong rule, or a timing "
                   "miss if only one" % (start_action, len(late), late[0] - t_stop))
    elif late:
        bad.append("no roll target after the %s (%d)" % (start_action, len(late)))
    stop_texts = said("HELD (%s)" % reason, t_stop, t_stop + 1.5)
    if not stop_texts:
        bad.append("STATUSTEXT 'HELD (%s)' within 1.5 s of the %s (timing miss if it came later: %s)"
                   % (reason, start_action, said("HELD")))
    if between(t_clear, t_back):
        bad.append("no resume by itself between the %s and the pilot's GUIDED" % clear_action)
    t_out = pilot_mode_times("LOITER")[-1]
    if not said("hold cleared", t_out, t_back):
        bad.append("STATUSTEXT 'hold cleared' after the pilot left GUIDED")
    if len(between(t_back, 1e9)) < 4:
        bad.append("commanding again after the pilot re-selected GUIDED")
    print("%s at %.2f s: last roll target %.2f s; cleared %.2f s; pilot GUIDED %.2f s, first target after %.2f s"
          % (start_action, t_stop, max([t for t in forced if t <= t_back and t < t_stop + 1.0] or [-1]), t_clear,
             t_back, min(between(t_back, 1e9) or [-1])))


def summary(name):
    m = re.search(r"%s (\d+)" % name, log)
    return int(m.group(1)) if m else None


if kind == "fence_guided":
    check_hold("fence", "fence_clear", "fence breach")
elif kind == "avoidance":
    check_hold("avoid", "avoid_end", "avoidance")
    modes = [c["to"] for c in sim["mode_changes"]]
    if 14 not in modes or modes[modes.index(14) + 1] != 15:
        bad.append("the autopilot resumed GUIDED after avoidance (AVD_F_RCVRY = 1): %s" % modes)
elif kind == "fence_into_guided":
    to_guided = [c for c in sim["mode_changes"] if c["to"] == 15]
    if not to_guided or to_guided[0]["why"] != "fence":
        bad.append("the breach put the aircraft into GUIDED (FENCE_ACTION = 6)")
    if forced:
        bad.append("no roll target in the fence's GUIDED (%d, first at %.2f s)" % (len(forced), forced[0]))
    if not said("HELD (fence breach)"):
        bad.append("STATUSTEXT 'HELD (fence breach)'")
elif kind == "preflight_refuse":
    t_fix = events.get("param")
    if not said("STICK_MIXING=1") or t_fix is None:
        bad.append("STATUSTEXT naming STICK_MIXING=1")
    else:
        if [t for t in forced if t < t_fix]:
            bad.append("no roll target before the parameter was fixed (%d)" % len([t for t in forced if t < t_fix]))
        if not said("CHECKING (pre-flight check failed)", 0, t_fix):
            bad.append("STATUSTEXT 'CHECKING (pre-flight check failed)' while refused")
        if not said("stick-mixing fixed", t_fix):
            bad.append("STATUSTEXT 'pre-flight stick-mixing fixed' after the set")
    names = {r["name"] for r in sim["param_requests"]}
    print("parameters asked: %s" % sorted(names))
    if not {"STICK_MIXING", "ROLL_LIMIT_DEG", "AIRSPEED_MIN", "SYSID_THISMAV"} <= names or "MAV_SYSID" in names:
        bad.append("4.6 parameter names asked")
    if "UNSAFE: STICK_MIXING=1" not in log:
        bad.append("one stderr line for the finding")
elif kind in ("stick_mismatch", "stall_mismatch"):
    want = "MISMATCH (nav_roll differs)"
    t_mis = said(want)
    if not t_mis:
        bad.append("STATUSTEXT '%s'" % want)
    if kind == "stick_mismatch":
        t_stick, t_end = events.get("stick"), events.get("end")
        if t_mis and t_stick is not None and not t_stick < t_mis[0] <= t_stick + 1.5 + 1.0:
            bad.append("MISMATCH within 1.5 s (+1 s margin) of the stick (%.2f s after): timing miss?"
                       % (t_mis[0] - t_stick))
        if not said("COMMANDING (follower ok)", t_mis[0] if t_mis else 0):
            bad.append("COMMANDING again once nav_roll follows")
    else:
        navs = [n[1] for n in sim["nav_roll"] if forced and n[0] > forced[0] + 0.3]
        print("nav_roll while commanding 30 deg: %s" % ["%.1f" % v for v in navs[:8]])
        if not navs or max(navs) > 27.5 or min(navs) < 20.0:
            bad.append("stall prevention clipped the 30 deg command to 26.9 deg (nav_roll max %s)" % max(navs or [0]))
    if len(forced) < 4:
        bad.append("the roll still sent while MISMATCH")
elif kind == "gcs_and_move":
    if sim["gcs_received"]:
        bad.append("nothing sent to the ground station's address (%d datagrams)" % sim["gcs_received"])
    t_move = events.get("move")
    if t_move is None or len(between(t_move, 1e9)) < 6:
        bad.append("roll targets follow the autopilot to its new port")
    for name, want in (("sysid", 0), ("autopilot moved", 1)):
        if summary(name) != want:
            bad.append("bridge exit line: %s %s (want %d)" % (name, summary(name), want))
    if not (summary("heartbeats of ground stations") or 0) >= 2 or not (summary("of other systems") or 0) >= 2:
        bad.append("ground station and other aircraft heartbeats counted apart")
elif kind == "gcs_resume":
    # the ground station's resume, the aircraft in GUIDED throughout (no pilot action)
    acks = [(a["to"][0], a["result"], a["code"]) for a in sim["command_acks"] if a["command"] == 193]
    print("COMMAND_ACKs (from, result, code): %s" % acks)
    if acks != [(254, 2, 1), (255, 1, 4), (255, 0, 0)]:
        bad.append("ACKs: 254 denied (not the ground station), 255 refused during the breach, then accepted")
    t_fence = events.get("fence")
    t_ok = [e["t"] for e in sim["events"] if e["action"] == "resume"][-1:]
    if t_fence is not None and t_ok:
        late = [t for t in forced if t_fence + 1.0 < t < t_ok[0]]   # the answer's step may carry one
        if late:
            bad.append("no roll target from 1 s after the breach until the accepted resume (%d)" % len(late))
        if len([t for t in forced if t >= t_ok[0]]) < 4:
            bad.append("commanding again after the accepted resume")
    for sub in ("HELD (fence breach)", "resume refused (breach not over)", "HELD (breach over, awaiting pilot)",
                "resume by ground station 255 accepted"):
        if not said(sub):
            bad.append("STATUSTEXT '%s'" % sub)
    t_acc = said("resume by ground station 255 accepted")
    if t_acc and not said("COMMANDING (follower ok)", t_acc[0]):
        bad.append("STATUSTEXT 'COMMANDING' after the accepted resume")
    if [c for c in sim["mode_changes"] if c["to"] != 15]:
        bad.append("GUIDED throughout: %s" % sim["mode_changes"])
    for line in ("from system 254: not the ground station", "from system 255: breach not over",
                 "from system 255: accepted"):
        if "command to the bridge " + line not in log:
            bad.append("journal line 'command to the bridge %s'" % line)
    if summary("ground-station resumes") != 1 or summary("refused") != 2:
        bad.append("bridge exit line: ground-station resumes %s (want 1), refused %s (want 2)"
                   % (summary("ground-station resumes"), summary("refused")))
elif kind == "manual":
    nav = [r for r in sim["rate_requests"] if r["msgid"] == 62]
    if len(nav) != 1:
        bad.append("NAV_CONTROLLER_OUTPUT asked for once in MANUAL, not every 5 s (%d)" % len(nav))
    n, n0 = summary("states published,"), None
    m = re.search(r"(\d+) states published, (\d+) without airspeed", log)
    if not m or int(m.group(1)) < 20 or m.group(1) != m.group(2):
        bad.append("states published, none with the airspeed of VFR_HUD 0 (%s)" % (m.group(0) if m else None))
elif kind == "reboot":
    # docs/mavlink.md, "Autopilot reboot": said at once, the rates and parameters asked again,
    # no forced roll but one wings-level until the check has passed, nothing outside GUIDED
    reboots = sim["reboots"]
    if len(reboots) != 2 or any("up_t" not in r for r in reboots):
        bad.append("two reboots made and ended (%s)" % reboots)
    else:
        up1, up2 = reboots[0]["up_t"], reboots[1]["up_t"]
        if not said("autopilot rebooted", up1, up1 + 0.1):
            bad.append("STATUSTEXT 'autopilot rebooted' within 0.1 s of the first reboot's end (%s)"
                       % said("autopilot rebooted"))
        if not [r for r in sim["rate_requests"] if up1 <= r["t"] <= up1 + 1.0]:
            bad.append("message rates asked again within 1 s of the reboot")
        if not [r for r in sim["param_requests"] if r["t"] >= up1]:
            bad.append("the pre-flight check's parameters asked again after the reboot")
        passed = said("pre-flight check passed", up1)
        if not passed:
            bad.append("STATUSTEXT 'pre-flight check passed' after the reboot")
        else:
            got = [a for a in sim["attitude_targets"] if up1 < a["t"] < passed[0] and "roll" in a]
            early = got if len(got) > 1 or any(abs(a["roll"]) > 1e-6 for a in got) else []  # but one wings level
            if early:
                bad.append("no forced roll between the reboot and the check passed again (%d)" % len(early))
            if len(between(passed[0], up2)) < 6:
                bad.append("commanding again once the check passed")
        late = [a for a in sim["attitude_targets"] if a["t"] > up2 + 0.1]
        if late:
            bad.append("no SET_ATTITUDE_TARGET after a reboot into MANUAL (%d)" % len(late))
        if not said("STANDBY", up2):
            bad.append("STATUSTEXT 'STANDBY' after the reboot into MANUAL")
        print("reboots back at %.2f s and %.2f s; check passed again at %s" % (up1, up2, passed[:1]))
    if summary("autopilot reboots") != 2 or log.count("the autopilot rebooted (time_boot_ms") != 2:
        bad.append("bridge: two reboots on stderr and in its exit line (%s)" % summary("autopilot reboots"))
elif kind == "reboot_short":
    # docs/mavlink.md, "Autopilot reboot": a reboot shorter than the link timeout. The stamped
    # telemetry quiet for 0.5 s (BRIDGE_TELEMETRY_GAP_US): released, nothing more sent that sets
    # the roll; the rates asked every second; on their return the reboot seen before anything is
    # sent; not a single SET_ATTITUDE_TARGET reaches the rebooted autopilot before its check passed.
    reboots = sim["reboots"]
    if len(reboots) != 1 or "up_t" not in reboots[0]:
        bad.append("one reboot made and ended (%s)" % reboots)
    else:
        down, up = reboots[0]["t"], reboots[0]["up_t"]
        passed = said("pre-flight check passed", up)
        if not passed:
            bad.append("STATUSTEXT 'pre-flight check passed' after the reboot")
        else:
            got = [a for a in sim["attitude_targets"] if up <= a["t"] <= passed[0]]
            if got:
                bad.append("no SET_ATTITUDE_TARGET at all between the return at %.2f s and the check passed at "
                           "%.2f s (%d, first at %.2f s; the bridge stops 0.5 s after the last stamped message, "
                           "0.5 s before the return: more than that late is a timing miss of a starved "
                           "process)" % (up, passed[0], len(got), got[0]["t"]))
            if len(between(passed[0], 1e9)) < 6:
                bad.append("commanding again once the check passed")
        if not [r for r in sim["rate_requests"] if up <= r["t"] <= up + 1.5]:
            bad.append("message rates asked within 1.5 s of the return (every second while quiet; a timing "
                       "miss if late)")
        print("reboot at %.2f s, back at %.2f s; check passed again at %s; targets to the rebooted autopilot "
              "before it: %d" % (down, up, passed[:1],
                                 len([a for a in sim["attitude_targets"] if passed and up <= a["t"] <= passed[0]])))
    quiet = log.find("RELEASED (telemetry quiet)")
    seen = log.find("the autopilot rebooted (time_boot_ms")
    if quiet < 0 or seen < 0 or quiet > seen:
        bad.append("bridge: RELEASED (telemetry quiet) before it says the reboot (%d, %d)" % (quiet, seen))
    if summary("autopilot reboots") != 1:
        bad.append("bridge: one reboot in its exit line (%s)" % summary("autopilot reboots"))
else:
    bad.append("unknown scenario " + kind)
print([l for l in log.splitlines() if "exit:" in l])
if bad:
    print("\n".join("FAILED: " + b for b in bad))
    sys.exit(1)
print("e2e rules %s: all checks passed" % kind)

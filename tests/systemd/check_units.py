"""The systemd units as installed (tools/mavlink/systemd): `systemd-analyze verify` finds nothing
to say about flock@follower, flock@mavlink (with the drop-in `flock-launch drop-in` writes) and
flock.target, and `systemd-analyze security --offline=yes` rates each instance at most 2.5, for
the example configuration as shipped and with signed state (a key and a replay state). The
example's replay state lies in the unit's StateDirectory, and the unit reads the file flock-launch
reads by default.
usage: check_units.py verify|security FLOCK_LAUNCH UNIT_DIR_SRC EXAMPLE_TOML WORKDIR"""
import os
import re
import shutil
import subprocess
import sys

import flock.launch

mode, launch, src, example, work = sys.argv[1], *map(os.path.abspath, sys.argv[2:6])
LIMIT = 2.5
bad = []


def unit_root(name, config_text):
    """WORKDIR/NAME/etc/systemd/system holding the units as `cmake --install` and
    `flock-launch drop-in` leave them, with ExecStart= pointing at this flock-launch"""
    root = os.path.join(work, name)
    shutil.rmtree(root, ignore_errors=True)
    units, bindir = os.path.join(root, "etc", "systemd", "system"), os.path.join(root, "bin")
    os.makedirs(units)
    os.makedirs(bindir)
    os.symlink(launch, os.path.join(bindir, "flock-launch"))
    with open(os.path.join(src, "flock@.service.in")) as f:
        text = f.read()
    if "@FLOCK_BINDIR@/flock-launch" not in text:
        bad.append("flock@.service.in runs @FLOCK_BINDIR@/flock-launch")
    with open(os.path.join(units, "flock@.service"), "w") as f:
        f.write(text.replace("@FLOCK_BINDIR@", bindir))
    shutil.copy(os.path.join(src, "flock.target"), units)
    config = os.path.join(root, "flock.toml")
    with open(config, "w") as f:
        f.write(config_text)
    p = subprocess.run([launch, "drop-in", "--config", config, "--dir", units],
                       capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        bad.append("%s: flock-launch drop-in failed: %s" % (name, p.stderr.strip()))
    return root, units


with open(example) as f:
    shipped = f.read()
# the documented signed configuration: the example's commented signed-state lines in use
signed = re.sub(r"^# ((trust|own_trust|replay_state|key) = )", r"\1", shipped, flags=re.M)
if signed == shipped or "\nkey = " not in signed or "\nreplay_state = " not in signed:
    bad.append("flock.example.toml documents trust, replay_state and key as commented lines")

unit_text = open(os.path.join(src, "flock@.service.in")).read()
state_dir = re.search(r"^StateDirectory=(\S+)$", unit_text, re.M)
replay = re.search(r'^(?:# )?replay_state = "([^"]+)"', shipped, re.M)
if not state_dir or not replay or os.path.dirname(replay.group(1)) != "/var/lib/" + state_dir.group(1):
    bad.append("the example's replay_state (%s) lies in the unit's StateDirectory (/var/lib/%s)"
               % (replay and replay.group(1), state_dir and state_dir.group(1)))
if "--config /etc/flock/flock.toml" not in unit_text or flock.launch.DEFAULT_CONFIG != "/etc/flock/flock.toml":
    bad.append("the unit and flock-launch read /etc/flock/flock.toml")

for name, text in (("shipped", shipped), ("signed", signed)):
    root, units = unit_root(name, text)
    if mode == "verify":
        paths = [os.path.join(units, u) for u in ("flock@follower.service", "flock@mavlink.service", "flock.target")]
        p = subprocess.run(["systemd-analyze", "verify"] + paths, capture_output=True, text=True, timeout=120)
        if p.returncode != 0 or p.stderr.strip() or p.stdout.strip():
            bad.append("%s: systemd-analyze verify (rc %d):\n%s%s" % (name, p.returncode, p.stdout, p.stderr))
        continue
    for instance in ("flock@follower.service", "flock@mavlink.service"):
        p = subprocess.run(["systemd-analyze", "security", "--offline=yes", "--root=" + root, "--no-pager", instance],
                           capture_output=True, text=True, timeout=120)
        m = re.search(r"Overall exposure level for %s: ([0-9.]+)" % re.escape(instance), p.stdout)
        if not m:
            bad.append("%s %s: no exposure level from systemd-analyze security (rc %d): %s"
                       % (name, instance, p.returncode, p.stderr.strip()))
            continue
        score = float(m.group(1))
        print("%s %s: exposure %.1f" % (name, instance, score))
        if score > LIMIT:
            issues = [l for l in p.stdout.splitlines() if l.startswith("\u2717")]
            bad.append("%s %s: exposure %.1f is above %.1f; open items:\n  %s"
                       % (name, instance, score, LIMIT, "\n  ".join(issues)))

if bad:
    print("\n".join("FAILED: " + b for b in bad))
    sys.exit(1)
print("units %s: all checks passed" % mode)

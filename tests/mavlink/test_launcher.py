"""flock-launch (flock.launch, python/flock/launch.py): the one TOML file -> the follower's and the bridge's command lines,
exactly; bad files refused with the reason (exit 3, docs/architecture.md); the committed example and the systemd units
agree with it. usage: test_launcher.py FLOCK_LAUNCH TOOLS_MAVLINK_DIR"""
import os
import shlex
import subprocess
import sys
import tempfile

launch = sys.argv[1]
here = os.path.abspath(sys.argv[2])  # the example configuration and the units
env = dict(os.environ, FLOCK_BINDIR="/opt/flock/bin")
bad = []


def run(text, what="print"):
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(text)
    try:
        p = subprocess.run([launch, what, "--config", f.name], capture_output=True, text=True, env=env)
    finally:
        os.unlink(f.name)
    return p.returncode, p.stdout, p.stderr


BASE = """
[aircraft]
id = 3
leader = 1
[flock]
origin = [46.5197, 6.6323, 380]
table = "/etc/flock/p.flkt"
lcm_url = "udpm://239.255.76.67:7667?ttl=1"
"""
rc, out, err = run(BASE + """
[follower]
controller = "table"
trust = ["/etc/flock/keys/aircraft1.pub"]
own_trust = ["/etc/flock/keys/aircraft3.pub"]
replay_state = "/var/lib/flock/f.replay"
extra_args = ["--leader-timeout-s", "6"]
[mavlink]
serial = "/dev/ttyAMA0"
baud = 921600
sysid = 3
ap_sysid = 3
gcs_sysid = 255
engage = true
engage_from = ["LOITER", "CIRCLE"]
cmd_timeout_s = 4
accept_risk = ["stick-mixing", "throttle-nudge"]
key = "/etc/flock/keys/aircraft3.key"
""")
want = [
    ["/opt/flock/bin/flock-follower", "--id", "3", "--leader", "1", "--controller", "table", "--table",
     "/etc/flock/p.flkt", "--lcm-url", "udpm://239.255.76.67:7667?ttl=1", "--trust", "/etc/flock/keys/aircraft1.pub",
     "--own-trust", "/etc/flock/keys/aircraft3.pub", "--replay-state", "/var/lib/flock/f.replay",
     "--leader-timeout-s", "6"],
    ["/opt/flock/bin/flock-mavlink", "--id", "3", "--origin", "46.5197,6.6323,380.0", "--lcm-url",
     "udpm://239.255.76.67:7667?ttl=1", "--serial", "/dev/ttyAMA0", "--baud", "921600", "--sysid", "3",
     "--ap-sysid", "3", "--gcs-sysid", "255", "--engage", "--engage-from", "LOITER,CIRCLE", "--cmd-timeout-s", "4.0",
     "--table", "/etc/flock/p.flkt", "--accept-risk", "stick-mixing,throttle-nudge",
     "--key", "/etc/flock/keys/aircraft3.key"]]
got = [shlex.split(line) for line in out.splitlines()]
if rc != 0 or got != want:
    bad.append("serial config: got rc %d %r, err %s" % (rc, got, err))

rc, out, err = run(BASE + '[mavlink]\nudp_listen = "127.0.0.1:14550"\n')
got = [shlex.split(line) for line in out.splitlines()]
link = got[1].index("--udp-listen") if rc == 0 and "--udp-listen" in got[1] else -1
if (rc != 0 or got[1][link:link + 2] != ["--udp-listen", "127.0.0.1:14550"] or "--engage" in got[1] or "--baud" in got[1]
        or "--key" in got[1] or "--trust" in got[0] or "--accept-risk" in got[1]):
    bad.append("udp config, no engage and unsigned by default: %r %s" % (got, err))

for text, reason in (
        (BASE, "[mavlink] section is required"),
        (BASE + '[mavlink]\nserial = "/dev/x"\nudp_listen = "1.2.3.4:5"\n', "exactly one of"),
        (BASE.replace("id = 3", 'id = "3"') + '[mavlink]\nserial = "/dev/x"\n', "aircraft.id must be int"),
        (BASE.replace("[46.5197, 6.6323, 380]", "[46.5, 6.6]") + '[mavlink]\nserial = "/dev/x"\n', "flock.origin"),
        (BASE.replace("[46.5197, 6.6323, 380]", "[95, 6.6, 3]") + '[mavlink]\nserial = "/dev/x"\n', "out of range"),
        (BASE + '[mavlink]\nserial = "/dev/x"\nengage = true\nengage_from = ["GUIDED"]\n', "engage_from"),
        (BASE + '[mavlink]\nserial = "/dev/x"\nsysid = 0\n', "mavlink.sysid must be 1..255"),
        (BASE + '[follower]\ncontroller = "magic"\n[mavlink]\nserial = "/dev/x"\n', "table or pursuit"),
        (BASE + '[follower]\ntrust = "/k.pub"\n[mavlink]\nserial = "/dev/x"\n', "follower.trust must be list"),
        (BASE + '[follower]\nown_trust = [1]\n[mavlink]\nserial = "/dev/x"\n', "follower.own_trust must be a list"),
        (BASE + '[mavlink]\nserial = "/dev/x"\nkey = 3\n', "mavlink.key must be str"),
        (BASE + '[mavlink]\nserial = "/dev/x"\naccept_risk = "fence"\n', "mavlink.accept_risk must be"),
        (BASE + '[mavlink]\nserial = "/dev/x"\nkey = ""\n', "mavlink.key must name"),
        ("[aircraft\n", "flock-launch: ")):
    rc, out, err = run(text)
    if rc != 3 or reason not in err or out:
        bad.append("refused with %r: rc %d, err %r" % (reason, rc, err))

# the committed example is valid, and the systemd unit runs the launcher for both processes
rc, out, err = subprocess.run([launch, "print", "--config", os.path.join(here, "flock.example.toml")],
                              capture_output=True, text=True, env=env).returncode, None, None
if rc != 0:
    bad.append("flock.example.toml is accepted")
# --lock-memory (the unit's): passed on to both programs, right after the program
p = subprocess.run([launch, "print", "--config", os.path.join(here, "flock.example.toml"),
                    "--lock-memory"], capture_output=True, text=True, env=env)
lines = [shlex.split(x) for x in p.stdout.splitlines()]
if p.returncode != 0 or len(lines) != 2 or any(x[1:2] != ["--lock-memory"] or x.count("--lock-memory") != 1
                                                for x in lines):
    bad.append("print --lock-memory: both command lines with --lock-memory once (%r)" % p.stdout)
p = subprocess.run([launch, "drop-in", "--lock-memory"], capture_output=True, text=True, env=env)
if p.returncode != 2:
    bad.append("drop-in --lock-memory: bad usage, exit 2 (%d)" % p.returncode)
unit = open(os.path.join(here, "systemd", "flock@.service.in")).read()
target = open(os.path.join(here, "systemd", "flock.target")).read()
for line in ("ExecStart=@FLOCK_BINDIR@/flock-launch %i --config /etc/flock/flock.toml --lock-memory",
             "LimitMEMLOCK=64M", "Restart=on-failure",
             "StandardError=journal", "WantedBy=flock.target"):
    if line not in unit.splitlines():
        bad.append("flock@.service has %r" % line)
if "Wants=flock@follower.service flock@mavlink.service" not in target or "WantedBy=multi-user.target" not in target:
    bad.append("flock.target starts both at boot")
if bad:
    print("\n".join("FAILED: " + b for b in bad))
    sys.exit(1)
print("launcher: all checks passed")

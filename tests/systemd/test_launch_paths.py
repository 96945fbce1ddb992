"""flock-launch at service start (docs/mavlink.md, "Running as a service"): a key, table or
replay-state path that the service's user cannot read or write is refused before anything runs,
with one line and exit 3 (a bad input, docs/architecture.md); the bridge's key comes from systemd's credentials; a drop-in that no
longer matches the configuration is refused; `flock-launch drop-in` writes the serial port and
the key as flock@mavlink.service must hold them. Run as root, flock-launch runs as nobody, as a
service user would. usage: test_launch_paths.py FLOCK_LAUNCH WORKDIR"""
import grp
import os
import shutil
import subprocess
import sys

launch, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
AS_ROOT = os.geteuid() == 0
NOBODY = 65534
bad = []

shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
os.chmod(work, 0o755)
bindir = os.path.join(work, "bin")
os.makedirs(bindir)
argv_log = os.path.join(work, "log", "exec.argv")  # in a folder the service's user may write (below)
# stand-ins for the two programs: they record the command line they were started with
for prog in ("flock-follower", "flock-mavlink"):
    with open(os.path.join(bindir, prog), "w") as f:
        f.write('#!/bin/sh\nprintf "%%s\\n" "$0" "$@" > %s\n' % argv_log)
    os.chmod(os.path.join(bindir, prog), 0o755)


def service_dir(name):
    """a folder the service's user may write (as a StateDirectory is)"""
    d = os.path.join(work, name)
    os.makedirs(d)
    if AS_ROOT:
        os.chown(d, NOBODY, NOBODY)
    return d


service_dir("log")


def private_file(name, text="x\n"):
    """a file only its owner (root, or the user running this test with mode 0) may read"""
    p = os.path.join(work, name)
    with open(p, "w") as f:
        f.write(text)
    os.chmod(p, 0o600 if AS_ROOT else 0o000)
    return p


def readable_file(name, text="x\n"):
    p = os.path.join(work, name)
    with open(p, "w") as f:
        f.write(text)
    os.chmod(p, 0o644)
    return p


def run(cfg_text, what, env_extra=None, args=()):
    cfg = os.path.join(work, "flock.toml")
    with open(cfg, "w") as f:
        f.write(cfg_text)
    os.chmod(cfg, 0o644)
    if os.path.exists(argv_log):
        os.unlink(argv_log)
    env = {"PATH": "/usr/bin:/bin", "FLOCK_BINDIR": bindir}
    env.update(env_extra or {})
    cmd = [launch, what, "--config", cfg] + list(args)
    if AS_ROOT:  # the wrapper runs the system's python3, as under systemd
        cmd = ["setpriv", "--reuid=%d" % NOBODY, "--regid=%d" % NOBODY, "--clear-groups"] + cmd
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=30)
    ran = open(argv_log).read().split("\n")[:-1] if os.path.exists(argv_log) else None
    return p.returncode, p.stderr, ran


def refused(name, rc, err, ran, reason):
    lines = err.strip().splitlines()
    if rc != 3 or ran is not None or len(lines) != 1 or reason not in lines[0]:
        bad.append("%s: want exit 3 with one line naming %r and nothing started; got rc %d, started %r, stderr %r"
                   % (name, reason, rc, ran, err))


table = readable_file("policy.flkt")
pub = readable_file("aircraft1.pub")
BASE = """[aircraft]
id = 2
leader = 1
[flock]
origin = [46.5197, 6.6323, 380.0]
table = "%s"
lcm_url = "udpm://239.255.76.67:7667?ttl=0"
""" % table
state = service_dir("state")


def follower(replay, trust=pub):
    return BASE + '[follower]\ntrust = ["%s"]\nreplay_state = "%s"\n[mavlink]\nudp_listen = "127.0.0.1:14550"\n' % (trust, replay)


# the follower: its replay state's folder must be writable, or nothing starts
readonly = os.path.join(work, "readonly")
os.makedirs(readonly)
os.chmod(readonly, 0o755 if AS_ROOT else 0o555)
refused("replay state in a read-only folder", *run(follower(os.path.join(readonly, "f.replay")), "follower"),
        "follower.replay_state")
refused("replay state in a missing folder", *run(follower(os.path.join(work, "nope", "f.replay")), "follower"),
        "cannot be written")
locked = private_file("state-locked.replay", "flock-replay 1\n")
shutil.move(locked, os.path.join(state, "locked.replay"))
refused("replay state file the service may not replace", *run(follower(os.path.join(state, "locked.replay")), "follower"),
        "cannot be read and replaced")
refused("unreadable trusted key", *run(follower(os.path.join(state, "f.replay"), private_file("k1.pub")), "follower"),
        "follower.trust")
rc, err, ran = run(follower(os.path.join(state, "f.replay")).replace(table, os.path.join(work, "missing.flkt")), "follower")
refused("missing table", rc, err, ran, "flock.table")

rc, err, ran = run(follower(os.path.join(state, "f.replay")), "follower")
want = [os.path.join(bindir, "flock-follower"), "--id", "2", "--leader", "1", "--controller", "table", "--table", table,
        "--lcm-url", "udpm://239.255.76.67:7667?ttl=0", "--trust", pub, "--replay-state", os.path.join(state, "f.replay")]
if rc != 0 or ran != want:
    bad.append("usable paths: the follower starts with its command line; got rc %d, %r, %s" % (rc, ran, err))
if os.listdir(state) != ["locked.replay"]:
    bad.append("the write check leaves nothing behind in the state folder: %r" % os.listdir(state))

# the bridge: its secret key, from the file or from systemd's credentials
SIGNED = BASE + '[mavlink]\nudp_listen = "127.0.0.1:14550"\nkey = "%s"\n'
refused("unreadable secret key", *run(SIGNED % private_file("aircraft2.key"), "mavlink"), "mavlink.key")
creds = service_dir("credentials")
key_cred = os.path.join(creds, "mavlink.key")
with open(key_cred, "w") as f:
    f.write("flock-ed25519-secret 00\n")
os.chmod(key_cred, 0o400)
if AS_ROOT:
    os.chown(key_cred, NOBODY, NOBODY)
rc, err, ran = run(SIGNED % "/etc/flock/keys/aircraft2.key", "mavlink", {"CREDENTIALS_DIRECTORY": creds})
if rc != 0 or not ran or ran[ran.index("--key") + 1] != key_cred:
    bad.append("under systemd the key is the credential %s: rc %d, %r, %s" % (key_cred, rc, ran, err))
refused("credential missing", *run(SIGNED % "/etc/flock/keys/aircraft2.key", "mavlink",
                                   {"CREDENTIALS_DIRECTORY": os.path.join(work, "state")}), "mavlink.key")

# the drop-in: what it holds for a serial port and a key, and a stale one refused at start
units = os.path.join(work, "units")
port = readable_file("ttyFAKE0")
group = None
for name in ("dialout", "tty", "nogroup"):  # the port's group, as udev sets it
    try:
        gid = grp.getgrnam(name).gr_gid
        if AS_ROOT:
            os.chown(port, 0, gid)
            group = name
        elif gid in os.getgroups():
            os.chown(port, -1, gid)
            group = name
        break
    except (KeyError, PermissionError):
        continue
SERIAL = BASE + '[mavlink]\nserial = "%s"\nkey = "/etc/flock/keys/aircraft2.key"\n' % port
with open(os.path.join(work, "serial.toml"), "w") as f:
    f.write(SERIAL)
p = subprocess.run([launch, "drop-in", "--config", os.path.join(work, "serial.toml"), "--dir", units],
                   capture_output=True, text=True, timeout=30)
dropin = os.path.join(units, "flock@mavlink.service.d", "50-flock-launch.conf")
text = open(dropin).read() if os.path.exists(dropin) else ""
lines = text.splitlines()
for line in ("[Service]", "BindPaths=-%s" % port, "DeviceAllow=%s rw" % port,
             "LoadCredential=mavlink.key:/etc/flock/keys/aircraft2.key") + (("SupplementaryGroups=" + group,) if group else ()):
    if p.returncode != 0 or line not in lines:
        bad.append("drop-in for a serial port and a key has %r: rc %d %s\n%s" % (line, p.returncode, p.stderr, text))
stamp = [l.split("=", 2)[2] for l in lines if l.startswith("Environment=FLOCK_LAUNCH_DROPIN=")]
under_systemd = {"INVOCATION_ID": "0123", "CREDENTIALS_DIRECTORY": creds}
rc, err, ran = run(SERIAL, "mavlink", dict(under_systemd, FLOCK_LAUNCH_DROPIN=stamp[0] if stamp else "none"))
if rc != 0 or not ran or "--serial" not in ran:
    bad.append("a matching drop-in starts the bridge: rc %d %r %s" % (rc, ran, err))
refused("drop-in written for another port", *run(SERIAL.replace(port, "/dev/ttyOTHER"), "mavlink",
                                                  dict(under_systemd, FLOCK_LAUNCH_DROPIN=stamp[0] if stamp else "none")),
        "drop-in does not match")
refused("no drop-in for a serial port", *run(SERIAL, "mavlink", under_systemd), "drop-in does not match")
rc, err, ran = run(BASE + '[mavlink]\nudp_listen = "127.0.0.1:14550"\n', "mavlink", {"INVOCATION_ID": "0123"})
if rc != 0 or not ran:
    bad.append("UDP link, no key: no drop-in needed: rc %d %s" % (rc, err))
with open(os.path.join(work, "space.toml"), "w") as f:
    f.write(BASE + '[mavlink]\nserial = "/dev/tty S0"\n')
p = subprocess.run([launch, "drop-in", "--config", os.path.join(work, "space.toml"), "--dir", units],
                   capture_output=True, text=True, timeout=30)
if p.returncode != 3 or "cannot be named in a unit file" not in p.stderr:
    bad.append("a port name a unit file cannot hold is refused (exit 3): rc %d %s" % (p.returncode, p.stderr))

rofile = readable_file("drop-in-blocked")  # a file where the drop-in's folder would go
p = subprocess.run([launch, "drop-in", "--config", os.path.join(work, "serial.toml"), "--dir", rofile],
                   capture_output=True, text=True, timeout=30)
if p.returncode != 4 or len(p.stderr.strip().splitlines()) != 1 or "cannot write" not in p.stderr:
    bad.append("a drop-in that cannot be written: exit 4, one line: rc %d %r" % (p.returncode, p.stderr))

for args in ([], ["fly"], ["follower", "--dir", units], ["print", "--config"]):
    p = subprocess.run([launch] + args, capture_output=True, text=True, timeout=30)
    if p.returncode != 2 or not p.stderr:
        bad.append("bad usage %r: exit 2 with a message; got rc %d" % (args, p.returncode))

if bad:
    print("\n".join("FAILED: " + b for b in bad))
    sys.exit(1)
print("launch paths: all checks passed%s" % (" (as nobody)" if AS_ROOT else ""))

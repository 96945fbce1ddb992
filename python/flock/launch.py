"""flock-launch: starts flock-follower or flock-mavlink on a companion computer from the one TOML
file that configures both (docs/mavlink.md, "Running as a service"; example:
tools/mavlink/flock.example.toml). systemd runs it through flock@.service:

  flock-launch follower [--config FILE] [--lock-memory]
        check the paths it names, then exec flock-follower
  flock-launch mavlink  [--config FILE] [--lock-memory]
        check the key and the unit's drop-in, then exec flock-mavlink
        --lock-memory: the program locks its memory, faulted in whole (its --lock-memory; on in
        flock@.service, whose LimitMEMLOCK= allows it)
  flock-launch print    [--config FILE] [--lock-memory]   print both command lines (one per line) and exit
  flock-launch drop-in  [--config FILE] [--dir DIR]
        write DIR/flock@mavlink.service.d/50-flock-launch.conf (DIR: /etc/systemd/system), the
        serial port and the secret key of the file as flock@mavlink.service must hold them

The standard library of Python 3.11 (tomllib) and this package only: its wrapper runs it with the
system's python3, which the service's user can always run. Exit status (docs/architecture.md, "Exit
status"): 2 bad usage; 3 a bad configuration file, or a path it names that the process cannot
use where it runs (table, key, replay state), or a drop-in written for another port or key;
4 the program cannot be run, or the drop-in cannot be written. Each refusal is one line on stderr."""
import grp
import hashlib
import os
import shlex
import sys
import tempfile
import tomllib

from flock import files
from flock.cli import EXIT_BAD_INPUT, EXIT_IO, EXIT_OK, EXIT_USAGE

DEFAULT_CONFIG = "/etc/flock/flock.toml"
DEFAULT_UNIT_DIR = "/etc/systemd/system"
# the programs: FLOCK_BINDIR (flock@.service sets it to the installed bindir), else beside the
# flock-launch that was run (its wrapper names its folder: python/flock-tool.in)
BIN = os.environ.get("FLOCK_BINDIR") or os.environ.get("FLOCK_WRAPPER_DIR", "")
# flock@.service does not restart after EXIT_USAGE or EXIT_BAD_INPUT (RestartPreventExitStatus=)
KEY_CREDENTIAL = "mavlink.key"        # the secret key's name in flock@mavlink's LoadCredential=
DROPIN_NAME = "50-flock-launch.conf"
DROPIN_STAMP = "FLOCK_LAUNCH_DROPIN"  # set by the drop-in: which serial port and key it holds


class ConfigError(Exception):
    pass


class Unusable(Exception):
    """a path named by the configuration that this process cannot read or write where it runs"""


class NotWritten(Exception):
    """an output of flock-launch itself (the drop-in) that cannot be written"""


def _get(table, key, kind, where, default=None, required=False):
    if key not in table:
        if required:
            raise ConfigError("%s.%s is required" % (where, key))
        return default
    v = table[key]
    if kind is float and isinstance(v, int) and not isinstance(v, bool):
        v = float(v)
    if not isinstance(v, kind) or (kind is int and isinstance(v, bool)):
        raise ConfigError("%s.%s must be %s, got %r" % (where, key, kind.__name__, v))
    return v


def load(path):
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as e:
        raise ConfigError("cannot read %s: %s" % (path, e.strerror))
    except tomllib.TOMLDecodeError as e:
        raise ConfigError("%s: %s" % (path, e))


def _section(cfg, name, required=True):
    t = cfg.get(name, None)
    if t is None and not required:
        return {}
    if not isinstance(t, dict):
        raise ConfigError("[%s] section is required" % name)
    return t


def _strings(table, key, where):
    v = _get(table, key, list, where, [])
    if not all(isinstance(a, str) and a for a in v):
        raise ConfigError("%s.%s must be a list of non-empty strings" % (where, key))
    return v


def follower_argv(cfg):
    ac, fl, fo = _section(cfg, "aircraft"), _section(cfg, "flock"), _section(cfg, "follower", False)
    argv = [os.path.join(BIN, "flock-follower"),
            "--id", str(_get(ac, "id", int, "aircraft", required=True)),
            "--leader", str(_get(ac, "leader", int, "aircraft", required=True))]
    controller = _get(fo, "controller", str, "follower", "table")
    if controller not in ("table", "pursuit"):
        raise ConfigError("follower.controller must be table or pursuit, got %r" % controller)
    argv += ["--controller", controller]
    table = _get(fl, "table", str, "flock", required=controller == "table")
    if table:
        argv += ["--table", table]
    argv += ["--lcm-url", _get(fl, "lcm_url", str, "flock", required=True)]
    for key, opt in (("trust", "--trust"), ("own_trust", "--own-trust")):  # docs/security.md
        for path in _strings(fo, key, "follower"):
            argv += [opt, path]
    replay = _get(fo, "replay_state", str, "follower")
    if replay:
        argv += ["--replay-state", replay]
    for a in _get(fo, "extra_args", list, "follower", []):
        if not isinstance(a, str):
            raise ConfigError("follower.extra_args must be strings")
        argv.append(a)
    return argv


def mavlink_argv(cfg):
    ac, fl, mv = _section(cfg, "aircraft"), _section(cfg, "flock"), _section(cfg, "mavlink")
    origin = _get(fl, "origin", list, "flock", required=True)
    if len(origin) != 3 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin):
        raise ConfigError("flock.origin must be [lat, lon, alt]")
    if not (-90 <= origin[0] <= 90 and -180 <= origin[1] <= 180):
        raise ConfigError("flock.origin latitude/longitude out of range: %r" % (origin,))
    argv = [os.path.join(BIN, "flock-mavlink"), "--id", str(_get(ac, "id", int, "aircraft", required=True)),
            "--origin", ",".join(repr(float(v)) for v in origin), "--lcm-url", _get(fl, "lcm_url", str, "flock", required=True)]
    links = [k for k in ("serial", "udp_listen", "udp_connect") if k in mv]
    if len(links) != 1:
        raise ConfigError("[mavlink] needs exactly one of serial, udp_listen, udp_connect (has %s)" % (links or "none"))
    link = links[0]
    argv += ["--" + link.replace("_", "-"), _get(mv, link, str, "mavlink")]
    if link == "serial":
        argv += ["--baud", str(_get(mv, "baud", int, "mavlink", 57600))]
    for key, opt in (("sysid", "--sysid"), ("compid", "--compid"), ("ap_sysid", "--ap-sysid"), ("ap_compid", "--ap-compid"),
                     ("gcs_sysid", "--gcs-sysid")):
        v = _get(mv, key, int, "mavlink")
        if v is not None:
            if not 1 <= v <= 255:
                raise ConfigError("mavlink.%s must be 1..255, got %d" % (key, v))
            argv += [opt, str(v)]
    if _get(mv, "engage", bool, "mavlink", False):
        argv.append("--engage")
        modes = _get(mv, "engage_from", list, "mavlink", ["LOITER"])
        if not modes or "GUIDED" in modes or not all(isinstance(m, str) for m in modes):
            raise ConfigError("mavlink.engage_from must list the modes the pilot allows (not GUIDED)")
        argv += ["--engage-from", ",".join(modes)]
    for key, opt in (("cmd_timeout_s", "--cmd-timeout-s"), ("roll_limit_deg", "--roll-limit-deg")):
        v = _get(mv, key, float, "mavlink")
        if v is not None:
            argv += [opt, repr(v)]
    table = _get(fl, "table", str, "flock")
    if table:  # the pre-flight check's bar: the table's largest roll command (docs/mavlink.md)
        argv += ["--table", table]
    risks = _strings(mv, "accept_risk", "mavlink")
    if risks:  # each pre-flight finding the operator accepts, by name
        argv += ["--accept-risk", ",".join(risks)]
    key = _get(mv, "key", str, "mavlink")
    if key is not None:
        if not key:
            raise ConfigError("mavlink.key must name the aircraft's secret key file")
        argv += ["--key", key]
    return argv


def check_mavlink(cfg):
    table = _get(_section(cfg, "flock"), "table", str, "flock")
    if table:  # passed to the bridge whenever set
        _check_readable(table, "flock.table")


# ---- what the service can use where it runs (flock@.service: docs/mavlink.md, "Running as a service")

def _check_readable(path, what):
    try:
        with open(path, "rb"):
            pass
    except OSError as e:
        raise Unusable("%s %s cannot be read here: %s" % (what, path, e.strerror))


def _check_state_writable(path, what):
    """A replay state must survive a restart: refuse now rather than keep its counters in memory."""
    folder = os.path.dirname(os.path.abspath(path))
    try:
        fd, probe = tempfile.mkstemp(prefix=".flock-launch-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise Unusable("%s %s cannot be written here (%s: %s); under flock@.service it belongs in "
                       "/var/lib/flock (StateDirectory=flock)" % (what, path, folder, e.strerror))
    if os.path.exists(path) and not os.access(path, os.R_OK | os.W_OK):
        raise Unusable("%s %s exists but cannot be read and replaced here" % (what, path))


def check_follower(cfg):
    fl, fo = _section(cfg, "flock"), _section(cfg, "follower", False)
    table = _get(fl, "table", str, "flock")
    if table:  # passed to the follower whenever set
        _check_readable(table, "flock.table")
    for key in ("trust", "own_trust"):
        for path in _strings(fo, key, "follower"):
            _check_readable(path, "follower.%s" % key)
    replay = _get(fo, "replay_state", str, "follower")
    if replay:
        _check_state_writable(replay, "follower.replay_state")


def _unit_path(value, key):
    if not value.startswith("/") or any(c.isspace() or c in '%\\"\'' for c in value):
        raise ConfigError("mavlink.%s %r cannot be named in a unit file (an absolute path without "
                          "spaces, quotes, %% or \\)" % (key, value))
    return value


def dropin_stamp(cfg):
    """Names what flock@mavlink.service must hold for this file: the serial port and the key."""
    mv = _section(cfg, "mavlink")
    facts = "serial=%s\nkey=%s\n" % (_get(mv, "serial", str, "mavlink", ""), _get(mv, "key", str, "mavlink", ""))
    return hashlib.sha256(facts.encode()).hexdigest()[:16]


def _port_group(port):
    try:
        gid = os.stat(port).st_gid
    except OSError:
        return "dialout"  # Debian's group of serial ports, for a port not plugged in yet
    if gid == 0:
        raise ConfigError("mavlink.serial %s belongs to group root: give it its own group (udev rule "
                          "GROUP=\"dialout\") before handing it to the service" % port)
    try:
        return grp.getgrgid(gid).gr_name
    except KeyError:
        return str(gid)


def dropin_text(cfg, config):
    mv = _section(cfg, "mavlink")
    lines = ["# Written by flock-launch drop-in from %s: run it again after changing" % os.path.abspath(config),
             "# mavlink.serial or mavlink.key, then systemctl daemon-reload. docs/mavlink.md.",
             "[Service]",
             "Environment=%s=%s" % (DROPIN_STAMP, dropin_stamp(cfg))]
    serial = _get(mv, "serial", str, "mavlink")
    if serial:
        port = _unit_path(serial, "serial")
        lines += ["# the autopilot's serial port: the one device node in the private /dev (BindPaths=),",
                  "# the one the device controller lets it open (DeviceAllow=), and the port's group for",
                  "# its file permissions (no other device of that group exists in this /dev)",
                  "BindPaths=-%s" % port, "DeviceAllow=%s rw" % port, "SupplementaryGroups=%s" % _port_group(port),
                  "# a user namespace would leave that group unmapped, and the port unreadable",
                  "PrivateUsers=no"]
    key = _get(mv, "key", str, "mavlink")
    if key:
        lines += ["# the secret key: read by systemd, handed over in $CREDENTIALS_DIRECTORY, readable by",
                  "# this service only; flock-launch passes it as --key",
                  "LoadCredential=%s:%s" % (KEY_CREDENTIAL, _unit_path(key, "key"))]
    return "\n".join(lines) + "\n"


def write_dropin(cfg, config, unit_dir):
    folder = os.path.join(unit_dir, "flock@mavlink.service.d")
    path = os.path.join(folder, DROPIN_NAME)
    text = dropin_text(cfg, config)
    try:
        os.makedirs(folder, exist_ok=True)
        files.write_text(path, text)
    except OSError as e:
        raise NotWritten("cannot write %s: %s" % (path, e.strerror))
    print("flock-launch: wrote %s; now: systemctl daemon-reload && systemctl restart flock@mavlink" % path)


def mavlink_exec_argv(cfg, argv):
    """The bridge's command line as run here: the key from systemd's credentials where it ran us."""
    if os.environ.get("INVOCATION_ID") and os.environ.get(DROPIN_STAMP, dropin_stamp({"mavlink": {}})) != dropin_stamp(cfg):
        raise Unusable("flock@mavlink.service's drop-in does not match the configuration (mavlink.serial, "
                       "mavlink.key): run flock-launch drop-in, then systemctl daemon-reload")
    if "--key" in argv:
        i = argv.index("--key") + 1
        creds = os.environ.get("CREDENTIALS_DIRECTORY")
        if creds:
            argv[i] = os.path.join(creds, KEY_CREDENTIAL)
        _check_readable(argv[i], "mavlink.key")
    return argv


def _parse(argv):
    """-> (what, options) or None on bad usage."""
    if not argv:
        return None
    what, rest, opts = argv[0], argv[1:], {"--config": DEFAULT_CONFIG, "--dir": DEFAULT_UNIT_DIR}
    allowed = ("--config", "--dir") if what == "drop-in" else ("--config",)
    while rest:
        if rest[0] == "--lock-memory" and what != "drop-in":
            opts["--lock-memory"] = True
            rest = rest[1:]
            continue
        if len(rest) < 2 or rest[0] not in allowed:
            return None
        opts[rest[0]] = rest[1]
        rest = rest[2:]
    return what, opts


def main(argv=None):
    parsed = _parse(sys.argv[1:] if argv is None else argv)
    if parsed is None:
        print(__doc__, file=sys.stderr)
        return EXIT_USAGE
    what, opts = parsed
    if what not in ("follower", "mavlink", "print", "drop-in"):
        print("flock-launch: unknown process %r (follower | mavlink | print | drop-in)" % what, file=sys.stderr)
        return EXIT_USAGE
    try:
        cfg = load(opts["--config"])
        cmds = {"follower": follower_argv(cfg), "mavlink": mavlink_argv(cfg)}
        if opts.get("--lock-memory"):
            for k in cmds:
                cmds[k].insert(1, "--lock-memory")
        if what == "drop-in":
            write_dropin(cfg, opts["--config"], opts["--dir"])
            return EXIT_OK
        if what == "print":
            for k in ("follower", "mavlink"):
                print(shlex.join(cmds[k]))
            return EXIT_OK
        if what == "follower":
            check_follower(cfg)
        else:
            check_mavlink(cfg)
            cmds[what] = mavlink_exec_argv(cfg, cmds[what])
    except (ConfigError, Unusable) as e:
        print("flock-launch: %s" % e, file=sys.stderr)
        return EXIT_BAD_INPUT
    except NotWritten as e:
        print("flock-launch: %s" % e, file=sys.stderr)
        return EXIT_IO
    sys.stderr.write("flock-launch: %s\n" % shlex.join(cmds[what]))
    sys.stderr.flush()
    try:
        os.execv(cmds[what][0], cmds[what])
    except OSError as e:
        print("flock-launch: cannot run %s: %s" % (cmds[what][0], e.strerror), file=sys.stderr)
        return EXIT_IO


if __name__ == "__main__":
    sys.exit(main())

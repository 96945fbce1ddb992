"""What the soak (soak.py) and the chain soak (chain.py) share: the PASS/FAIL line, a process's
resources from /proc, the bench's follower processes, and the check that every forged or
replayed message was refused."""
import os
import re


def sanitized(build):
    """An AddressSanitizer build refuses --lock-memory (its shadow memory cannot be locked)."""
    try:
        return "-fsanitize=address" in open(os.path.join(build, "CMakeCache.txt")).read()
    except OSError:
        return False


def lock_memory_args(build):
    """--lock-memory, as flock@.service runs the follower and the bridge (every page resident from
    the start), but in a sanitizer build."""
    return [] if sanitized(build) else ["--lock-memory"]


def check(name, ok, figure, width=62):
    print("%s  %-*s %s" % ("PASS" if ok else "FAIL", width, name, figure))
    return ok


def proc_sample(pid):
    """RSS (kB), CPU (user + system s) and open fds of pid, or None if it is gone."""
    try:
        with open("/proc/%d/stat" % pid) as fp:
            f = fp.read().rsplit(")", 1)[1].split()
        with open("/proc/%d/status" % pid) as fp:
            rss = int(re.search(r"VmRSS:\s+(\d+)", fp.read()).group(1))
        return dict(pid=pid, cpu_s=(int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK"), rss_kb=rss,
                    fds=len(os.listdir("/proc/%d/fd" % pid)))
    except (OSError, AttributeError, IndexError, ValueError):
        return None


def children_named(parent, name):
    """{--id: pid} of parent's child processes whose program ends with name."""
    out = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open("/proc/%s/stat" % pid) as fp:
                if int(fp.read().rsplit(")", 1)[1].split()[1]) != parent:
                    continue
            with open("/proc/%s/cmdline" % pid, "rb") as fp:
                argv = fp.read().split(b"\0")
            if argv[0].endswith(name.encode()):
                out[int(argv[argv.index(b"--id") + 1])] = int(pid)
        except (OSError, ValueError, IndexError):
            continue
    return out


def check_auth(m, genuine_replays_max, what_restart, own_replays=None):
    """Every forgery of the bench's attacks refused with its reason, and every replay refused:
    the REJECT_REPLAY count is the replays sent (the bench's of the leader, own_replays[id] of
    the follower's own aircraft) plus at most genuine_replays_max genuine messages refused
    under the lease after the restarts (docs/security.md)."""
    ok = True
    att = m.get("attacks", {})
    for f in m["followers"]:
        r = f["auth"]["rejected_by_reason"]
        fid = f["id"]
        ok &= check("follower %d: spoofs refused as UNKNOWN_KEY" % fid, r[1] == att.get("spoof", 0),
                    "%d of %d" % (r[1], att.get("spoof", 0)))
        ok &= check("follower %d: tampered refused as BAD_SIGNATURE (+ flood)" % fid, r[2] >= att.get("tamper", 0),
                    "%d (tampered %d, the rest the flood's)" % (r[2], att.get("tamper", 0)))
        ok &= check("follower %d: unsigned refused" % fid, r[5] == att.get("unsigned", 0),
                    "%d of %d" % (r[5], att.get("unsigned", 0)))
        sent = att.get("replay", 0) + (own_replays or {}).get(fid, 0)
        extra = r[3] - sent
        ok &= check("follower %d: every replay refused (%s)" % (fid, what_restart),
                    0 <= extra <= genuine_replays_max,
                    "%d REJECT_REPLAY = %d replays + %d genuine under the lease after its restarts" % (
                        r[3], sent, extra))
    return ok


def rss_by_mapping(pid):
    """{mapping: RSS kB} of pid from /proc/PID/smaps: [heap], [stack], each file, and the
    anonymous mappings (malloc's large blocks, thread stacks, libraries' buffers) by their
    size, "[anon N kB]" (so that one buffer can be told from another)."""
    out, name = {}, None
    try:
        with open("/proc/%d/smaps" % pid) as fp:
            for line in fp:
                head = line.split(None, 5)
                if len(head) >= 5 and "-" in head[0] and not line.startswith(("Rss", "Pss")) and ":" not in head[0]:
                    lo, hi = (int(x, 16) for x in head[0].split("-"))
                    name = head[5].strip() if len(head) > 5 else "[anon %d kB]" % ((hi - lo) // 1024)
                elif line.startswith("Rss:") and name is not None:
                    out[name] = out.get(name, 0) + int(line.split()[1])
    except OSError:
        return {}
    return out


def udp_sockets(pid):
    """[(rx_queue bytes, drops)] of pid's UDP sockets (/proc/net/udp of its namespace)."""
    try:
        inodes = set()
        for fd in os.listdir("/proc/%d/fd" % pid):
            try:
                link = os.readlink("/proc/%d/fd/%s" % (pid, fd))
            except OSError:
                continue
            if link.startswith("socket:["):
                inodes.add(link[8:-1])
        out = []
        with open("/proc/%d/net/udp" % pid) as fp:
            for line in fp.readlines()[1:]:
                f = line.split()
                if len(f) >= 13 and f[9] in inodes:
                    out.append((int(f[4].split(":")[1], 16), int(f[12])))
        return out
    except OSError:
        return []

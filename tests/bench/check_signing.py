#!/usr/bin/python3
"""Checks the outputs of e2e_signing.sh. usage: check_signing.py WORKDIR

Reject reasons are the LCM constants of flock.security_status_t (lcm-gen --python; ctest puts
the package on PYTHONPATH). Lock-step runs are deterministic, so a run whose attack messages
were never acted on flies exactly like the clean signed run: same commands, same metrics."""
import os
import sys

from bench_checks import Checks
from flock.lcmtypes import security_status_t as S

work = sys.argv[1]
checks = Checks("check_signing", work)
need, load = checks.need, checks.metrics


def flight(m):
    """What the followers did: per follower everything but the authentication counters."""
    return [{k: v for k, v in f.items() if k != "auth"} for f in m["followers"]]


def timeseries(name):
    with open(os.path.join(work, name, "timeseries.csv")) as f:
        return f.read()


REASON = {"spoof": S.REJECT_UNKNOWN_KEY, "replay": S.REJECT_REPLAY, "tamper": S.REJECT_BAD_SIGNATURE,
          "unsigned": S.REJECT_UNSIGNED}
N = len(S().rejected)

clean, signed = load("clean"), load("signed")
need(flight(clean) == flight(signed), "signing changes nothing in the flight")
need(timeseries("clean") == timeseries("signed"), "signed run flies like the unsigned one")
for f in clean["followers"]:
    a = f["auth"]
    need(a["signing"] == 0 and a["signed_ok"] == 0 and a["unsigned_ok"] > 0,
         "follower %d unsigned run: the status says unsigned is accepted (%r)" % (f["id"], a))
for f in signed["followers"]:
    a = f["auth"]
    need(a["signing"] == 1 and a["unsigned_ok"] == 0 and a["rejected_by_reason"] == [0] * N,
         "follower %d signed run: nothing refused, nothing unsigned (%r)" % (f["id"], a))

for name, kinds in [("spoof", ["spoof"]), ("replay", ["replay"]), ("tamper", ["tamper"]),
                    ("unsigned", ["unsigned"]), ("all", ["spoof", "replay", "tamper", "unsigned"])]:
    m = load(name)
    sent = m.get("attacks", {})
    need(sorted(sent) == sorted(kinds) and all(sent[k] >= 5 for k in kinds),
         "%s: the attack messages were sent and logged (%r)" % (name, sent))
    want = [0] * N
    for k in kinds:
        want[REASON[k]] += sent.get(k, 0)
    for f, g in zip(m["followers"], signed["followers"]):
        a = f["auth"]
        need(a["rejected_by_reason"] == want,
             "%s: follower %d refused exactly what was injected, by reason (%r, want %r)"
             % (name, f["id"], a["rejected_by_reason"], want))
        need(a["signed_ok"] == g["auth"]["signed_ok"],
             "%s: follower %d accepted only the genuine messages (%d, clean %d)"
             % (name, f["id"], a["signed_ok"], g["auth"]["signed_ok"]))
    need(flight(m) == flight(signed), "%s: the followers flew exactly as without the attack" % name)
    need(timeseries(name) == timeseries("signed"), "%s: same time series as without the attack" % name)

# A replay after a restart: refused by the saved counter.
r, rc = load("restart"), load("clean_restart")
need(r["events"]["restarts"] == 1, "restart run: follower 1 restarted")
need(r.get("attacks", {}).get("replay") == 5, "restart run: 5 replays (%r)" % r.get("attacks"))
for f in r["followers"]:
    need(f["auth"]["rejected_by_reason"] == [0, 0, 0, 5, 0, 0],
         "restart run: follower %d refused the 5 replays as replays (%r)" % (f["id"], f["auth"]))
need(flight(r) == flight(rc), "restart run: the replays changed nothing")
nf = load("restart_nofile")
f1 = [f for f in nf["followers"] if f["id"] == 1][0]
need(f1["auth"]["rejected_by_reason"][S.REJECT_REPLAY] < 5 and f1["auth"]["signed_ok"] > r["followers"][0]["auth"]["signed_ok"],
     "control: without the state file, a replay after the restart is accepted (%r)" % f1["auth"])
with open(os.path.join(work, "follower1.replay")) as fp:
    lines = fp.read().splitlines()
need(lines[0] == "flock-replay 1" and len(lines) == 3, "the replay state file: header and two keys (%r)" % lines)

# The control: without --sign, forgeries that pass the plausibility filter are used, and the
# comparison above would have caught it.
o, oc = load("open"), load("open_clean")
need(flight(o) != flight(oc), "control: unsigned forgeries do change an unsigned flock's flight")
need(sum(f["auth"]["unsigned_ok"] for f in o["followers"]) > sum(f["auth"]["unsigned_ok"] for f in oc["followers"]),
     "control: the followers accepted some forgeries")

checks.finish()

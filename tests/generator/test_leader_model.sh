#!/usr/bin/env bash
# The per-command leader model (leader.command_transitions, docs/model.md "Leader command
# model"): bad rows fail with one clear line; without the key nothing changes (canonical
# config, no /leader in policy.h5); rows that equal command_weights give the same samples,
# F0 and V0; the rows are recorded in policy.h5 and covered by the config hash; policy.h5's
# /params and the table header name the model (leader_model, leader_model_hash), and pack
# from policy.h5 makes the same table as the solve.
#   test_leader_model.sh FLOCKGEN WORKDIR
set -u
FLOCKGEN=$1
WORK=$2/leader_$$
PY=/usr/bin/python3
mkdir -p "$WORK"
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }

expect_error() {
  local name=$1 code=$2 needle=$3; shift 3
  rm -rf "$WORK/out"; mkdir -p "$WORK/out"
  "$FLOCKGEN" "$@" -o "$WORK/out/policy.h5" >"$WORK/stdout" 2>"$WORK/stderr"
  local rc=$?
  local lines; lines=$(wc -l <"$WORK/stderr")
  [ "$rc" -eq "$code" ] || fail "$name: exit code $rc, expected $code"
  [ "$lines" -eq 1 ] || fail "$name: $lines stderr lines, expected 1: $(cat "$WORK/stderr")"
  grep -q -- "$needle" "$WORK/stderr" || fail "$name: message lacks '$needle': $(cat "$WORK/stderr")"
  [ -z "$(ls -A "$WORK/out")" ] || fail "$name: left files behind: $(ls "$WORK/out")"
  echo "ok   $name: $(cat "$WORK/stderr")"
}

U='[1.0,1.0,1.0]'
rows7="[$U,$U,$U,$U,$U,$U,$U]"
printf '[leader]\ncommand_weights = [1.0, 2.0, 1.0]\ncommand_transitions = %s\n' "$rows7" >"$WORK/both.toml"
expect_error both-set 3 "not both" --preset tiny -c "$WORK/both.toml"
expect_error row-count 2 "one row per command: 7 rows, got 6" --preset tiny --set "leader.command_transitions=[$U,$U,$U,$U,$U,$U]"
expect_error row-width 2 "row 3 (command 0.0 deg) needs 3 values" --preset tiny \
  --set "leader.command_transitions=[$U,$U,$U,[1.0,1.0],$U,$U,$U]"
expect_error row-negative 2 "row 1 (command -20.0 deg) must be finite and >= 0" --preset tiny \
  --set "leader.command_transitions=[$U,[1.0,-1.0,1.0],$U,$U,$U,$U,$U]"
expect_error row-nan 2 "row 5 (command 20.0 deg) must be finite" --preset tiny \
  --set "leader.command_transitions=[$U,$U,$U,$U,$U,[1.0,nan,1.0],$U]"
expect_error row-no-command-low 2 "row 0 (command -30.0 deg) leaves no available command" --preset tiny \
  --set "leader.command_transitions=[[5.0,0.0,0.0],$U,$U,$U,$U,$U,$U]"
expect_error row-no-command-high 2 "row 6 (command 30.0 deg) leaves no available command" --preset tiny \
  --set "leader.command_transitions=[$U,$U,$U,$U,$U,$U,[0.0,0.0,2.0]]"
expect_error row-all-zero 2 "row 2 (command -10.0 deg) leaves no available command" --preset tiny \
  --set "leader.command_transitions=[$U,$U,[0.0,0.0,0.0],$U,$U,$U,$U]"
expect_error not-rows 2 "must be an array of rows" --preset tiny --set 'leader.command_transitions=[1.0,1.0,1.0]'
expect_error empty-rows 2 "is empty" --preset tiny --set 'leader.command_transitions=[]'

# Without the key: the canonical config names command_weights only, policy.h5 has no /leader.
"$FLOCKGEN" --preset tiny --print-config >"$WORK/default.toml" || fail "print-config"
grep -q '^command_weights = \[1.0, 1.0, 1.0\]$' "$WORK/default.toml" || fail "default canonical config lacks command_weights"
grep -q command_transitions "$WORK/default.toml" && fail "default canonical config names command_transitions"
# With it: only command_transitions, and the text round-trips.
"$FLOCKGEN" --preset tiny --set "leader.command_transitions=$rows7" --print-config >"$WORK/rows.toml" || fail "print-config rows"
grep -q command_weights "$WORK/rows.toml" && fail "canonical config with rows still names command_weights"
"$FLOCKGEN" -c "$WORK/rows.toml" --print-config | cmp -s - "$WORK/rows.toml" && echo "ok   canonical config with rows round-trips" ||
  fail "canonical config with rows changes when re-read"

# One leader model per layer: a later layer's key replaces the model of the layers before it
# (the default preset flock has rows; a file or --set with command_weights replaces them).
"$FLOCKGEN" --preset flock --set 'leader.command_weights=[1.0,2.0,1.0]' --print-config >"$WORK/replaced.toml" ||
  fail "print-config: command_weights over the flock preset's rows"
grep -q '^command_weights = \[1.0, 2.0, 1.0\]$' "$WORK/replaced.toml" && ! grep -q command_transitions "$WORK/replaced.toml" &&
  echo "ok   command_weights over a preset with rows replaces them" || fail "command_weights did not replace the preset's rows"
"$FLOCKGEN" -c "$WORK/rows.toml" --set 'leader.command_weights=[1.0,2.0,1.0]' --print-config | grep -q command_transitions &&
  fail "--set command_weights left the file's rows" || true
"$FLOCKGEN" --preset tiny --set 'leader.command_weights=[1.0,2.0,1.0]' --set "leader.command_transitions=$rows7" --print-config |
  grep -q '^command_transitions' || fail "rows in a later --set did not replace command_weights"

# The same weights as one row for every command or as 7 rows: same samples, F0, V0; other hash.
W='[1.0,2.0,3.0]'
"$FLOCKGEN" --preset micro --seed 3 -q --no-table --set "leader.command_weights=$W" -o "$WORK/w.h5" >"$WORK/w.txt" || fail "solve weights"
"$FLOCKGEN" --preset micro --seed 3 -q --no-table --set "leader.command_transitions=[$W,$W,$W,$W,$W,$W,$W]" \
  -o "$WORK/r.h5" >"$WORK/r.txt" || fail "solve rows"
"$FLOCKGEN" --preset micro --seed 3 -q --no-table -c "$(dirname "$0")/leader_rows.toml" -o "$WORK/n.h5" || fail "solve non-uniform rows"
$PY - "$WORK" <<'PYEOF' || fail "policy.h5 leader model check"
import sys, h5py, numpy as np
w = sys.argv[1]
a, b, n = (h5py.File(w + "/" + x, "r") for x in ("w.h5", "r.h5", "n.h5"))
for d in ("F0", "V0", "stages/V1", "samples/leader_next", "samples/follower", "samples/leader"):
    assert np.array_equal(a[d][:], b[d][:]), d
assert "leader" not in a, "a policy without command_transitions has /leader"
pw, pb = a["params"].attrs, b["params"].attrs
assert pw["config_hash"] != pb["config_hash"], "the config hash ignores the rows"
t = b["leader/transitions"]
assert t.shape == (7, 3) and t.dtype == np.float64
want = np.tile([1 / 6, 2 / 6, 3 / 6], (7, 1))
want[0] = [0, 2 / 5, 3 / 5]
want[6] = [1 / 3, 2 / 3, 0]
assert np.allclose(t[:], want, rtol=0, atol=1e-15), t[:]
nt = n["leader/transitions"][:]
assert nt[2].tolist() == [0, 0, 1] and nt[4].tolist() == [1, 0, 0], nt
nx = n["samples/leader_next"][:]
assert (nx[:, 2] == 1).all() and (nx[:, 4] == -1).all() and (nx[:, 0] >= 0).all() and (nx[:, 6] <= 0).all()
assert not np.array_equal(nx, a["samples/leader_next"][:])
assert "command_transitions" in b["params"].attrs["config"].decode()
print("ok   rows equal to command_weights: same data, other config hash; /leader/transitions as documented")
PYEOF

# The model in /params (scope Z) and in the table header (docs/table-format.md, offsets 212, 240).
"$FLOCKGEN" --preset micro --seed 5 -q -c "$(dirname "$0")/leader_rows.toml" -o "$WORK/t.h5" || fail "solve rows with table"
"$FLOCKGEN" --preset micro --seed 5 -q -o "$WORK/u.h5" || fail "solve uniform with table"
"$FLOCKGEN" pack -q "$WORK/t.h5" -o "$WORK/t-packed.flkt" || fail "pack rows"
cmp -s "$WORK/t.flkt" "$WORK/t-packed.flkt" && echo "ok   pack from policy.h5 makes the solve's table" ||
  fail "pack from policy.h5 differs from the solve's table"
$PY - "$WORK" <<'PYEOF' || fail "leader model fields check"
import sys, struct, h5py, numpy as np
w = sys.argv[1]
def fnv(b):
    h = 14695981039346656037
    for x in b:
        h = ((h ^ x) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h
prm = {x: h5py.File(w + "/" + x + ".h5", "r")["params"].attrs for x in ("w", "r", "n", "t", "u")}
for x in ("w", "r", "n", "t"):
    assert prm[x]["leader_model_hash"].dtype == np.uint64 and prm[x]["leader_model"].dtype == np.uint32, x
assert int(prm["w"]["leader_model"]) == 1 and int(prm["r"]["leader_model"]) == 2 and int(prm["n"]["leader_model"]) == 2
# the same probabilities, given as one row or as 7 rows: the same hash; the documented bytes
rows = h5py.File(w + "/r.h5", "r")["leader/transitions"][:]
assert int(prm["r"]["leader_model_hash"]) == fnv(np.asarray(rows, "<f8").tobytes()) != 0
assert int(prm["w"]["leader_model_hash"]) == int(prm["r"]["leader_model_hash"])
assert int(prm["n"]["leader_model_hash"]) != int(prm["r"]["leader_model_hash"])
# the same rows, other seeds (3 and 5): the same hash
assert int(prm["t"]["leader_model_hash"]) == int(prm["n"]["leader_model_hash"])
assert "leader_model" not in prm["u"] and "leader_model_hash" not in prm["u"]
for name, kind, h in (("t", 2, int(prm["t"]["leader_model_hash"])), ("u", 0, 0)):
    b = open(w + "/" + name + ".flkt", "rb").read()
    assert struct.unpack_from("<I", b, 212)[0] == kind, name
    assert struct.unpack_from("<Q", b, 240)[0] == h, name
    assert b[248:256] == bytes(8), name
print("ok   leader_model and leader_model_hash in /params and the table header")
PYEOF
exit $fails

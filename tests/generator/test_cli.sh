#!/usr/bin/env bash
# flockgen as a process: bad configs fail with one clear line and leave no
# file behind; same seed => same bytes whatever the thread count; roll-model
# output is usable; the canonical config round-trips; h5py reads the output.
#   test_cli.sh FLOCKGEN WORKDIR
set -u
FLOCKGEN=$1
WORK=$2/cli_$$
PY=/usr/bin/python3
mkdir -p "$WORK"
trap 'rm -rf "$WORK"' EXIT
fails=0
fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }

# expect_error NAME CODE NEEDLE ARGS... : exit code CODE (docs/architecture.md: 1 the run
# failed, 2 usage, 3 a bad input file, 4 an output that cannot be written), exactly one
# stderr line containing NEEDLE, and no output or temporary file in WORK/out.
expect_error() {
  local name=$1 code=$2 needle=$3; shift 3
  rm -rf "$WORK/out"; mkdir -p "$WORK/out"
  "$FLOCKGEN" "$@" -o "${OUTPATH:-$WORK/out/policy.h5}" >"$WORK/stdout" 2>"$WORK/stderr"
  local rc=$?
  local lines; lines=$(wc -l <"$WORK/stderr")
  [ "$rc" -eq "$code" ] || fail "$name: exit code $rc, expected $code"
  [ "$lines" -eq 1 ] || fail "$name: $lines stderr lines, expected 1: $(cat "$WORK/stderr")"
  grep -q -- "$needle" "$WORK/stderr" || fail "$name: message lacks '$needle': $(cat "$WORK/stderr")"
  [ -z "$(ls -A "$WORK/out")" ] || fail "$name: left files behind: $(ls "$WORK/out")"
  echo "ok   $name: $(cat "$WORK/stderr")"
}

expect_error negative-count 2 "grid.z1.count" --preset tiny --set grid.z1.count=-5
expect_error zero-commands 2 "action set would be empty" --preset tiny --set grid.commands.count=0
expect_error empty-leader-set 2 "command set is empty" --preset tiny --set 'leader.command_weights=[0.0,0.0,0.0]'
expect_error no-zero-roll 2 "does not contain 0 deg" --preset tiny --set 'grid.commands={first_deg=-25.0,step_deg=10.0,count=6}'
expect_error heading-span 2 "360" --preset tiny --set grid.z3.count=10
expect_error negative-samples 2 "samples_np" --preset tiny --samples -3
expect_error tiny-step 2 "step_m must be in" --preset tiny --set grid.z2.step_m=1e-9
expect_error unknown-key 2 "unknown key" --preset tiny --set solver.colour=1
expect_error unknown-preset 2 "unknown preset" --preset enormous
expect_error roll-missing 3 "cannot open" --preset tiny --roll-data "$WORK/does-not-exist.h5"
echo "not hdf5" >"$WORK/text.h5"
expect_error roll-not-hdf5 3 "not an HDF5 file" --preset tiny --roll-data "$WORK/text.h5"
printf '[solver\nhorizon_k = 2\n' >"$WORK/bad.toml"
expect_error toml-syntax 3 "bad.toml:" --preset tiny -c "$WORK/bad.toml"
printf '[cost]\na_m = 70.0\nb_m = 65.0\n' >"$WORK/cost.toml"
expect_error cost-order 3 "a_m <= b_m" --preset tiny -c "$WORK/cost.toml"
expect_error slot-width 2 "slot_width_deg must be in \[0, 360\]" --preset tiny --set cost.slot_width_deg=400
expect_error slot-bearing 2 "slot_bearing_deg must be in" --preset tiny --set cost.slot_width_deg=40 \
  --set cost.slot_bearing_deg=-200
expect_error slot-no-width 2 "needs cost.slot_width_deg" --preset tiny --set cost.slot_bearing_deg=90
expect_error memory 1 "needs .* of memory" --preset tiny -q --memory-limit-gib 0.001
OUTPATH="$WORK/out/no/such/dir/policy.h5" expect_error no-directory 4 "cannot create" --preset tiny
expect_error config-missing 3 "cannot open for reading" --preset tiny -c "$WORK/no-such.toml"
head -c 600 /dev/urandom >"$WORK/garbage.toml"
expect_error config-garbage 3 "garbage.toml" --preset tiny -c "$WORK/garbage.toml"
# the file alone is valid, the --set makes it invalid: the command line's fault
printf '[cost]\na_m = 60.0\n' >"$WORK/a60.toml"
expect_error config-then-set 2 "a_m <= b_m" --preset tiny -c "$WORK/a60.toml" --set cost.b_m=50.0
expect_error horizon-and-horizons 2 "exclude each other" --preset tiny --horizon 2 --horizons 1,2

# The other subcommands' files: an output that cannot be written (4), a missing or bad sweep list (3).
expect_code() {  # expect_code NAME CODE NEEDLE ARGS... (the command line as given)
  local name=$1 code=$2 needle=$3; shift 3
  "$FLOCKGEN" "$@" >"$WORK/stdout" 2>"$WORK/stderr"
  local rc=$?
  [ "$rc" -eq "$code" ] || fail "$name: exit code $rc, expected $code: $(cat "$WORK/stderr")"
  [ "$(wc -l <"$WORK/stderr")" -eq 1 ] || fail "$name: stderr not one line: $(cat "$WORK/stderr")"
  grep -q -- "$needle" "$WORK/stderr" || fail "$name: message lacks '$needle': $(cat "$WORK/stderr")"
  echo "ok   $name: $(cat "$WORK/stderr")"
}
expect_code roll-model-unwritable 4 "no/such/dir" roll-model --preset tiny -o "$WORK/no/such/dir/roll.h5"
expect_code sweep-missing 3 "no-list.txt" sweep "$WORK/no-list.txt" -o "$WORK"
printf 'a preset=tiny grid.z1.count=0\n' >"$WORK/list.txt"
expect_code sweep-bad-entry 3 "list.txt line 1 (a)" sweep "$WORK/list.txt" -o "$WORK"

# Ill-shaped roll files, written with h5py (real HDF5 files).
"$FLOCKGEN" roll-model --preset tiny -o "$WORK/roll.h5" 2>/dev/null || fail "roll-model failed"
if $PY -c "import h5py" 2>/dev/null; then
  $PY - "$WORK" <<'PYEOF'
import sys, h5py, numpy as np
w = sys.argv[1]
src = h5py.File(w + "/roll.h5", "r")
def copy(name, mutate):
    with h5py.File(w + "/" + name, "w") as f:
        for k, v in src.attrs.items():
            f.attrs[k] = v
        for fam in ("decrease", "hold", "increase"):
            f[fam] = src[fam][:]
        mutate(f)
def rank1(f):
    del f["hold"]; f["hold"] = np.zeros(41)
def missing(f):
    del f["increase"]
def nan(f):
    d = f["decrease"][:]; d[3, 7] = np.nan; del f["decrease"]; f["decrease"] = d
def short(f):
    d = f["hold"][:, :21]; del f["hold"]; f["hold"] = d
copy("rank1.h5", rank1); copy("missing.h5", missing); copy("nan.h5", nan); copy("short.h5", short)
PYEOF
  expect_error roll-rank 3 "2-D" --preset tiny --roll-data "$WORK/rank1.h5"
  expect_error roll-missing-family 3 "/increase missing" --preset tiny --roll-data "$WORK/missing.h5"
  expect_error roll-nan 3 "non-finite value in /decrease at \[3\]\[7\]" --preset tiny --roll-data "$WORK/nan.h5"
  expect_error roll-samples 3 "samples per trajectory" --preset tiny --roll-data "$WORK/short.h5"
  head -c 3000 "$WORK/roll.h5" >"$WORK/truncated.h5"
  expect_error roll-truncated 3 "truncated.h5" --preset tiny --roll-data "$WORK/truncated.h5"
  # roll-data: the text form of roll-model's trajectories (written exactly, repr) gives the same bytes
  # but for the padding flag of the three string attributes: NUL-padded, as flock-rollid's files
  # always were (roll-model's stay NUL-terminated; docs/roll-data.md).
  $PY - "$WORK" <<'PYEOF'
import sys, h5py
w = sys.argv[1]
with h5py.File(w + "/roll.h5", "r") as f, open(w + "/roll.txt", "w") as o:
    o.write("# the trajectories of roll.h5\n\n")
    for fam in ("decrease", "hold", "increase"):
        for row in f[fam][:]:
            o.write(fam + " " + " ".join(repr(float(v)) for v in row) + "\n")
    print(f.attrs["source"].decode(), file=open(w + "/roll.source", "w"))
PYEOF
  "$FLOCKGEN" roll-data --dt 0.05 --source "$(cat "$WORK/roll.source")" -o "$WORK/roll2.h5" <"$WORK/roll.txt" 2>/dev/null &&
    [ "$(cmp -l "$WORK/roll.h5" "$WORK/roll2.h5" | wc -l)" = 3 ] &&
    [ "$(h5dump -H "$WORK/roll.h5" | grep -c 'STRPAD H5T_STR_NULLTERM;')" = 3 ] &&
    [ "$(h5dump -H "$WORK/roll2.h5" | grep -c 'STRPAD H5T_STR_NULLPAD;')" = 3 ] &&
    echo "ok   roll-data: roll-model's trajectories as text give its file byte for byte, strings NUL-padded" ||
    fail "roll-data from roll-model's text differs from roll-model's file in more than the strings' padding"
  printf 'hold 0.1 0.2\nsteady 0.1 0.2\n' >"$WORK/t-family.txt"
  printf 'decrease 0.1 0.2\nhold 0.1 0.2 0.3\nincrease 0 0\n' >"$WORK/t-ragged.txt"
  printf 'decrease 0.1 nan\nhold 0 0\nincrease 0 0\n' >"$WORK/t-nan.txt"
  printf 'decrease 0.1 0.2\nhold 0 0\n' >"$WORK/t-nofamily.txt"
  printf 'decrease 0.1 2.0\nhold 0 0\nincrease 0 0\n' >"$WORK/t-ninety.txt"
  expect_code roll-data-family 3 "t-family.txt' line 2: 'steady' is not a family" roll-data "$WORK/t-family.txt" --dt 1 -o "$WORK/r.h5"
  expect_code roll-data-ragged 3 "line 2: 3 values, the first line has 2" roll-data "$WORK/t-ragged.txt" --dt 1 -o "$WORK/r.h5"
  expect_code roll-data-nan 3 "line 1: value 1 'nan' is not a finite number" roll-data "$WORK/t-nan.txt" --dt 1 -o "$WORK/r.h5"
  expect_code roll-data-no-family 3 "family 'increase' has no trajectories" roll-data "$WORK/t-nofamily.txt" --dt 1 -o "$WORK/r.h5"
  expect_code roll-data-ninety 3 "|e| >= 90 deg" roll-data "$WORK/t-ninety.txt" --dt 1 -o "$WORK/r.h5"
  expect_code roll-data-missing 3 "cannot read" roll-data "$WORK/no-such.txt" --dt 1 -o "$WORK/r.h5"
  expect_code roll-data-unwritable 4 "no/such/dir" roll-data "$WORK/roll.txt" --dt 0.05 -o "$WORK/no/such/dir/r.h5"
  expect_code roll-data-dt 2 "--dt" roll-data "$WORK/roll.txt" --dt -1 -o "$WORK/r.h5"
  [ ! -e "$WORK/r.h5" ] || fail "a refused roll-data left $WORK/r.h5"
else
  fail "h5py not importable by $PY"
fi

# A failed run must not touch an existing output file.
echo "previous" >"$WORK/keep.h5"
"$FLOCKGEN" --preset tiny --set grid.z1.count=-1 -o "$WORK/keep.h5" 2>/dev/null
[ "$(cat "$WORK/keep.h5")" = "previous" ] || fail "a failed run changed the existing output"

# Determinism: same seed => same bytes for 1 and 2 threads; another seed differs.
"$FLOCKGEN" --preset micro --seed 5 -j 1 -q --no-table -o "$WORK/a.h5" || fail "solve -j1"
"$FLOCKGEN" --preset micro --seed 5 -j 2 -q --no-table -o "$WORK/b.h5" || fail "solve -j2"
"$FLOCKGEN" --preset micro --seed 6 -j 2 -q --no-table -o "$WORK/c.h5" || fail "solve seed 6"
cmp -s "$WORK/a.h5" "$WORK/b.h5" && echo "ok   same seed, 1 vs 2 threads: identical bytes" || fail "output depends on the thread count"
cmp -s "$WORK/a.h5" "$WORK/c.h5" && fail "different seeds gave identical files" || echo "ok   different seed: different file"
ls "$WORK" | grep -q "tmp-" && fail "temporary files left: $(ls "$WORK")"

# roll-model data used through --roll-data gives the same policy as the built-in model.
"$FLOCKGEN" --preset micro --seed 5 -q --no-table --roll-data "$WORK/roll.h5" -o "$WORK/d.h5" || fail "solve --roll-data"
if h5diff -q "$WORK/a.h5" "$WORK/d.h5" /F0 /F0 && h5diff -q "$WORK/a.h5" "$WORK/d.h5" /V0 /V0; then
  echo "ok   roll-model file reproduces the built-in synthetic data"
else
  fail "--roll-data with roll-model output differs from the built-in model"
fi

# --keep-stages stores every stage.
"$FLOCKGEN" --preset micro --horizon 2 --keep-stages -q --no-table -o "$WORK/k.h5" || fail "solve --keep-stages"
for d in /stages/V1 /stages/V2 /stages/F1; do
  h5dump -H -d "$d" "$WORK/k.h5" >/dev/null 2>&1 || fail "--keep-stages: $d missing"
done
h5dump -H -d /stages/F2 "$WORK/k.h5" >/dev/null 2>&1 && fail "--keep-stages: F_K must not exist (V_K = g)"
echo "ok   --keep-stages"

# Canonical config round trip.
"$FLOCKGEN" --preset quick --seed 9 --print-config >"$WORK/c1.toml" || fail "print-config"
"$FLOCKGEN" -c "$WORK/c1.toml" --print-config >"$WORK/c2.toml" || fail "print-config from file"
cmp -s "$WORK/c1.toml" "$WORK/c2.toml" && echo "ok   canonical config round trip" || fail "canonical config changes when re-read"

# Layout as documented, read by h5py.
$PY - "$WORK/a.h5" <<'PYEOF' || fail "policy.h5 layout check"
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
assert f.attrs["format"] == b"flock-policy", f.attrs["format"]
assert int(f.attrs["format_version"]) == 1
g = f["grid"].attrs
assert list(g["count"]) == [11, 11, 12, 7, 7, 7], g["count"]
assert g["units"] == b"m,m,rad,rad,rad,rad" and g["axes"] == b"z1,z2,z3,z4,z5,z6"
p = f["params"].attrs
assert int(p["horizon_k"]) == 3 and int(p["samples_np"]) == 40 and int(p["seed"]) == 5
assert p["config"].decode().startswith("# flockgen canonical configuration")
F0, V0 = f["F0"], f["V0"]
assert F0.shape == (7, 7, 7, 12, 11, 11) and F0.dtype == np.int8 and V0.dtype == np.float32
assert F0.chunks == (1, 1, 1, 1, 11, 11) and F0.compression == "gzip"
assert set(np.unique(F0[:])) <= {-1, 0, 1}
assert "V1" in f["stages"] and f["samples/follower"].shape == (40, 7, 3, 4)
# 100 m to the left of the leader (the grid's edge), same heading, wings level: turn right.
assert F0[3, 3, 3, 0, 10, 5] == 1 and F0[3, 3, 3, 0, 0, 5] == -1
print("ok   policy.h5 layout read by h5py")
PYEOF

# Interrupted mid-solve (SIGINT after the temporary file exists): nothing left behind.
rm -rf "$WORK/int"; mkdir -p "$WORK/int"
"$FLOCKGEN" --preset quick -q -o "$WORK/int/policy.h5" &
pid=$!
for _ in $(seq 100); do ls "$WORK/int" | grep -q tmp- && break; sleep 0.05; done
sleep 0.3
kill -INT $pid 2>/dev/null
wait $pid
rc=$?
[ "$rc" -ne 0 ] || fail "interrupted run exited 0"
[ -z "$(ls -A "$WORK/int")" ] && echo "ok   SIGINT mid-solve: nothing left behind (exit $rc)" || fail "SIGINT left: $(ls "$WORK/int")"

"$FLOCKGEN" --help >/dev/null || fail "--help"
exit $fails

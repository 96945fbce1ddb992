#!/bin/sh
# Strong and weak scaling of flockgen on MPI on this machine. Prints, per run: ranks, threads,
# wall time of the solve (flockgen's "wrote ... in"), rank 0's time computing and in collectives,
# the load imbalance, bytes exchanged per stage and node, peak RSS per rank, and whether policy.h5
# is byte-identical to the single-process one (strong scaling: same config).
#   strong: PRESET (default paper) at Np, K: 1 process x 1 thread, 2 ranks x 1 thread sharing
#           the arrays, 2 ranks x 1 thread each holding all (--mpi-private, the traffic of 2 nodes)
#   weak:   the paper grid with half the headings (z3 every 30 deg, half the slices) on 1 rank
#           (for PRESET paper; other presets get that z3 axis too),
#           against the full grid on 2 ranks (the strong run): the same work per rank
# On a loaded machine the wall times follow the load; the CPU time per rank (flockgen's MPI
# line, and "ref" by /proc) shows what distributing costs.
# usage: benchmarks/generator/mpi_scaling.sh [OUTDIR] [PRESET]
# Environment: FLOCKGEN (default build/dev/generator/flockgen), MPIEXEC (default mpirun),
#   NP_SAMPLES (default 200), HORIZON (default 4).
set -eu
cd "$(dirname "$0")/../.."
out=${1:-build/mpi-scaling}
preset=${2:-paper}
flockgen=${FLOCKGEN:-build/dev/generator/flockgen}
mpiexec=${MPIEXEC:-mpirun}
samples=${NP_SAMPLES:-200}
horizon=${HORIZON:-4}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$out"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'); load at start: $(cut -d' ' -f1-3 /proc/loadavg)"

# run NAME RANKS THREADS [flockgen options...] (under the launcher, also 1 rank: its MPI line)
run() {
  name=$1 ranks=$2 threads=$3
  shift 3
  rm -f "$out/$name".*
  "$mpiexec" -q -np "$ranks" "$flockgen" --preset "$preset" --samples "$samples" --horizon "$horizon" \
    -j "$threads" -o "$out/$name.h5" --no-table "$@" 2>"$out/$name.err"
  wall=$(sed -n 's/^flockgen: wrote .* in \([^ ]*\) .*/\1/p' "$out/$name.err")
  same=""
  [ -f "$out/ref.h5" ] && [ "$name" != ref ] && case $name in strong*) if cmp -s "$out/ref.h5" "$out/$name.h5"; then same=", policy.h5 identical to 1 process"; else same=", policy.h5 DIFFERS"; fi ;; esac
  mpi=$(sed -n 's/^flockgen: MPI: //p' "$out/$name.err")
  printf '%-22s ranks %s threads %s: solve %s%s\n' "$name" "$ranks" "$threads" "$wall" "$same"
  [ -n "$mpi" ] && echo "    $mpi"
  grep -o 'peak memory [^,]*' "$out/$name.err" | sed 's/^/    rank 0 /'
  return 0
}

run ref 1 1
run strong-2ranks-shared 2 1
run strong-2ranks-private 2 1 --mpi-private
run weak-1rank-half 1 1 --set "grid.z3={first_deg=0.0,step_deg=30.0,count=12}"
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg)"

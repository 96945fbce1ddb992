#!/bin/sh
# Test fixture (tests/CMakeLists.txt, fixture tiny_table): solves the tiny preset and packs it.
# usage: make_table.sh FLOCKGEN OUTDIR   -> OUTDIR/tiny.h5, OUTDIR/tiny.flkt
set -eu
flockgen=$1
out=$2
mkdir -p "$out"
"$flockgen" solve --preset tiny --seed 1 -q -j 1 -o "$out/tiny.h5"
"$flockgen" pack "$out/tiny.h5" -o "$out/tiny.flkt"
test -s "$out/tiny.flkt"

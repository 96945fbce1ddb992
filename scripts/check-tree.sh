#!/bin/sh
# The tree's house rules (docs/architecture.md), checked before anything is built: no C or C++
# function over 120 lines outside the flat tables of scripts/check-tree.allow (universal-ctags),
# and no block of 6 or more duplicated lines across tools/ (scripts/check_tree.py). Each finding
# names its place (FILE:LINE). Exit status 0 clean, 1 findings, 2 the check cannot run.
# Usage: scripts/check-tree.sh [ROOT]
set -eu
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
exec /usr/bin/python3 "$(dirname "$0")/check_tree.py" "$root"

#!/usr/bin/env python3
"""The tree's house rules, checked (docs/architecture.md; run by scripts/check-tree.sh):

  1. no C or C++ function over 120 lines (universal-ctags gives each function's first and
     last line) outside the flat tables listed in scripts/check-tree.allow;
  2. no block of 6 or more duplicated lines across tools/: every window of 6 consecutive
     normalised lines (blanks, comments and lone braces dropped, whitespace collapsed) that
     appears at two places, in one file or two, unless listed in scripts/check-tree.allow.

Each finding is one line naming the place (FILE:LINE). Exit status 0 clean, 1 findings,
2 the check cannot run (no ctags)."""
import os
import re
import shutil
import subprocess
import sys

MAX_LINES = 120
WINDOW = 6
CODE_DIRS = ["runtime", "policy-files", "host", "generator", "tools", "benchmarks"]
DUP_DIRS = ["tools"]
C_EXT = (".c", ".h", ".cpp", ".hpp")
DUP_EXT = C_EXT + (".py", ".sh")


def sources(root, dirs, exts):
    for d in dirs:
        for base, subdirs, files in os.walk(os.path.join(root, d)):
            subdirs[:] = sorted(s for s in subdirs if not s.startswith(".") and s != "__pycache__")
            for f in sorted(files):
                if f.endswith(exts):
                    yield os.path.relpath(os.path.join(base, f), root)


def read_allow(path):
    """'length FILE:FUNCTION reason' and 'duplicate FILE reason' lines."""
    allow = {"length": set(), "duplicate": set()}
    if os.path.exists(path):
        for n, line in enumerate(open(path, encoding="utf-8"), 1):
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            parts = line.split(None, 2)
            if len(parts) < 3 or parts[0] not in allow:
                sys.exit("check-tree: %s:%d: want 'length FILE:FUNCTION reason' or 'duplicate FILE reason'" % (path, n))
            allow[parts[0]].add(parts[1])
    return allow


def long_functions(root, allow):
    ctags = shutil.which("ctags")
    if ctags is None:
        print("check-tree: universal-ctags is not installed (scripts/setup.sh)")
        sys.exit(2)
    files = list(sources(root, CODE_DIRS, C_EXT))
    out = subprocess.run([ctags, "-f", "-", "--fields=+ne", "--c-kinds=f", "--c++-kinds=f", "--language-force=C++"]
                         + files, cwd=root, capture_output=True, text=True, check=True).stdout
    found = []
    for line in out.splitlines():
        cols = line.split("\t")
        fields = dict(c.split(":", 1) for c in cols[3:] if ":" in c)
        if "line" not in fields or "end" not in fields:
            continue
        first, last = int(fields["line"]), int(fields["end"])
        name, path = cols[0], cols[1]
        if last - first + 1 > MAX_LINES and "%s:%s" % (path, name) not in allow:
            found.append("%s:%d: function %s is %d lines (at most %d outside flat tables)"
                         % (path, first, name, last - first + 1, MAX_LINES))
    return found


# comments, and #include / import lines (a list of headers is not a copied helper)
COMMENT = re.compile(r"^(//|#(?!define|if|endif|else)|/\*|\*|\"\"\"|import |from \S+ import )")


def normalised(path):
    """(line number, text) of the lines that carry code."""
    keep = []
    for n, line in enumerate(open(path, encoding="utf-8", errors="replace"), 1):
        t = " ".join(line.split())
        if not t or COMMENT.match(t) or re.fullmatch(r"[{}();,\[\]]*", t):
            continue
        keep.append((n, t))
    return keep


def duplicates(root, allow):
    seen = {}
    found = []
    for path in sources(root, DUP_DIRS, DUP_EXT):
        if path in allow:
            continue
        lines = normalised(os.path.join(root, path))
        n = 0
        while n + WINDOW <= len(lines):
            key = "\n".join(t for _, t in lines[n:n + WINDOW])
            where = (path, lines[n][0])
            if key in seen and (seen[key][0] != path or lines[n][0] > seen[key][2]):
                first = seen[key]
                found.append("%s:%d: %d lines duplicated from %s:%d" % (path, lines[n][0], WINDOW, first[0], first[1]))
                n += WINDOW  # one finding per block
                continue
            if key not in seen:
                seen[key] = (path, lines[n][0], lines[n + WINDOW - 1][0])
            n += 1
    return found


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    allow = read_allow(os.path.join(root, "scripts", "check-tree.allow"))
    found = long_functions(root, allow["length"]) + duplicates(root, allow["duplicate"])
    for f in found:
        print(f)
    if found:
        print("check-tree: %d finding(s); fix them, or list a flat table in scripts/check-tree.allow with the reason"
              % len(found))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

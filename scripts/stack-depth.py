#!/usr/bin/python3
"""Worst-case stack depth of each public function from GCC -fcallgraph-info=su files.

Usage: stack-depth.py FILE.ci...   Prints, per entry point (non-static function), the deepest
call chain: sum of frame sizes along it. Calls to functions outside the given files
(libc/libm, e.g. sinf) are listed as external and not counted. Recursion is reported as an
error (the runtime must have none). Exit status 1 on recursion or a dynamic frame."""
import re
import sys

node_re = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"(.*)\}')
edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')

frames, edges, external, static_fn = {}, {}, set(), set()
for path in sys.argv[1:]:
    for line in open(path, encoding="utf-8"):
        m = node_re.match(line.strip())
        if m:
            title, label, rest = m.groups()
            sm = re.search(r'\\n(\d+) bytes \(([^)]*)\)', label)
            if sm:
                if sm.group(2) != "static":
                    print(f"dynamic frame: {title} ({sm.group(2)})")
                    sys.exit(1)
                frames[title] = int(sm.group(1))
                if ":" in title:
                    static_fn.add(title)
            elif title not in frames:
                external.add(title)
            continue
        m = edge_re.match(line.strip())
        if m:
            edges.setdefault(m.group(1), set()).add(m.group(2))

external -= set(frames)
memo = {}


def depth(fn, stack):
    if fn in stack:
        print("recursion: " + " -> ".join(stack + [fn]))
        sys.exit(1)
    if fn in memo:
        return memo[fn]
    best, chain = 0, []
    for callee in edges.get(fn, ()):
        if callee in frames:
            d, c = depth(callee, stack + [fn])
            if d > best:
                best, chain = d, c
    memo[fn] = (frames[fn] + best, [fn] + chain)
    return memo[fn]


public = sorted(f for f in frames if f not in static_fn)
rows = sorted(((depth(f, [])[0], f, depth(f, [])[1]) for f in public), reverse=True)
for d, f, chain in rows:
    short = " > ".join(c.split(":")[-1] for c in chain)
    print(f"  {d:6d}  {f:28s} {short}")
print(f"worst call chain: {rows[0][0]} bytes ({rows[0][1]}); external calls not counted: "
      + ", ".join(sorted(e for e in external if not e.startswith("__builtin"))))

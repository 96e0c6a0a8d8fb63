#!/usr/bin/env python3
"""The include graph of meshtie's rooms (folders of include/meshtie and source).

Prints, for every pair of rooms, how many includes point from one to the
other, and lists every include that points upward (from a room to one later
in the data path base < scene < ties < system < solvers < output < simulator).
An upward include of a header that only names a type would be a forward
declaration; there should be none. Exit status 1 if there is one, so the
house can be checked in CI.

  python3 scripts/include_graph.py [--dot] [--root DIR]
"""
import os
import re
import sys
from collections import defaultdict

ROOMS = ["base", "scene", "ties", "system", "solvers", "output", "simulator"]
top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def room_of(path):
    parts = path.split(os.sep)
    for r in ROOMS:
        if r in parts[:-1]:
            return r
    if parts[-1] == "main.cc":
        return "main"
    return None


def main():
    global top
    if "--root" in sys.argv:
        top = os.path.abspath(sys.argv[sys.argv.index("--root") + 1])
    edges = defaultdict(int)
    upward = []
    for base in ("include/meshtie", "source"):
        for dirpath, _, files in os.walk(os.path.join(top, base)):
            for f in sorted(files):
                if not f.endswith((".h", ".cc")):
                    continue
                path = os.path.relpath(os.path.join(dirpath, f), top)
                src = room_of(path)
                for line in open(os.path.join(top, path), encoding="utf-8"):
                    m = re.match(r'#include [<"](?:meshtie/)?([a-z_]+)/([a-z_]+\.h)[>"]', line)
                    if not m:
                        continue
                    dst = m.group(1)
                    if dst not in ROOMS or src is None or src == dst:
                        continue
                    edges[(src, dst)] += 1
                    if src != "main" and ROOMS.index(dst) > ROOMS.index(src):
                        upward.append(f"{path} -> {dst}/{m.group(2)}")
    if "--dot" in sys.argv:
        print("digraph rooms {")
        for (a, b), n in sorted(edges.items()):
            print(f'  {a} -> {b} [label="{n}"];')
        print("}")
        return 0
    print("includes between rooms (from -> to: count)")
    order = ROOMS + ["main"]
    for (a, b), n in sorted(edges.items(), key=lambda e: (order.index(e[0][0]), order.index(e[0][1]))):
        print(f"  {a:9s} -> {b:9s} {n:3d}")
    print(f"upward includes: {len(upward)}")
    for u in upward:
        print("  " + u)
    return 1 if upward else 0


if __name__ == "__main__":
    sys.exit(main())

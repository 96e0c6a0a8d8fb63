#!/usr/bin/env python3
"""One CalculiX/Abaqus deck, two solvers: meshtie and CalculiX side by side.

    python3 scripts/compare_calculix.py build/meshtie                  # both shipped decks
    python3 scripts/compare_calculix.py build/meshtie DECK.inp X,Y,Z ...  # a deck, probe nodes

Runs CalculiX (`ccx`, Debian package calculix-ccx; skipped with a note when it is
missing) and meshtie on the same deck, meshtie at the deck's order and with
the order raised (`--set "Body defaults/Polynomial degree=P"`), and prints the
displacement at probe points that are nodes of the deck and the frequencies
of a *FREQUENCY step. A benchmark, not a test: it prints figures, it never
fails on them.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
MESHES = os.path.join(HERE, "..", "tests", "meshes")
DECKS = [("split_cantilever.inp", [(10, 0, 0), (10, 1, 1)]),
         ("stiffened_plate.inp", [(5, 3, 0), (4, 2.75, 2.5)])]
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def nodes_of(deck_text):
    """Node number -> coordinates of every *NODE block."""
    nodes, inside = {}, False
    for line in deck_text.splitlines():
        s = line.strip()
        if s.startswith("**") or not s:
            continue
        if s.startswith("*"):
            inside = s.upper().replace(" ", "").startswith("*NODE") and not s.upper().replace(" ", "").startswith(("*NODEFILE", "*NODEPRINT", "*NODEOUTPUT"))
            continue
        if inside:
            f = [v for v in s.split(",") if v.strip()]
            nodes[int(f[0])] = tuple(float(v.replace("D", "e").replace("d", "e")) for v in f[1:4])
    return nodes


def calculix(deck, probes, work):
    ccx = shutil.which("ccx")
    if not ccx:
        return None
    text = open(deck).read()
    nodes = nodes_of(text)
    ids = []
    for p in probes:
        best = min(nodes, key=lambda n: sum((a - b) ** 2 for a, b in zip(nodes[n], p)))
        ids.append(best)
    request = "*NSET, NSET=MTPROBE\n" + ", ".join(str(i) for i in ids) + "\n"
    # the probe set before the first step, a print request in every step
    first = re.search(r"^\*STEP", text, flags=re.I | re.M).start()
    text = text[:first] + request + text[first:]
    text = re.sub(r"^\*END STEP", "*NODE PRINT, NSET=MTPROBE\nU\n*END STEP", text, flags=re.I | re.M)
    for f in os.listdir(os.path.dirname(deck)):
        if f.endswith((".inc", ".inp")):
            shutil.copy(os.path.join(os.path.dirname(deck), f), work)
    open(os.path.join(work, "ccxjob.inp"), "w").write(text)
    t = time.time()
    subprocess.run([ccx, "-i", "ccxjob"], cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=dict(ENV, OMP_NUM_THREADS="1"), timeout=3600)
    wall = time.time() - t
    dat = open(os.path.join(work, "ccxjob.dat")).read()
    disp = {}
    block = dat.split("displacements")[1] if "displacements" in dat else ""
    for line in block.splitlines()[1:]:
        f = line.split()
        if len(f) == 4 and f[0].isdigit():
            disp[int(f[0])] = tuple(float(v) for v in f[1:])
        elif f and not f[0].isdigit() and disp:
            break
    freqs = []
    if "E I G E N V A L U E   O U T P U T" in dat:
        table = dat.split("E I G E N V A L U E   O U T P U T")[1]
        for line in table.splitlines():
            f = line.split()
            if len(f) == 5 and f[0].isdigit():
                freqs.append(float(f[3]))
            elif freqs and f and not f[0].isdigit():
                break
    return [disp.get(i) for i in ids], freqs, wall, [nodes[i] for i in ids]


def meshtie_run(meshtie, deck, probes, degree, work):
    out = os.path.join(work, f"meshtie-p{degree}")
    args = [meshtie, deck, "--set", f"Output/Directory={out}", "--set",
            "Output/Probe points=" + "; ".join(", ".join(f"{c:g}" for c in p) for p in probes)]
    if degree:
        args += ["--set", f"Body defaults/Polynomial degree={degree}"]
    t = time.time()
    r = subprocess.run(args, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    wall = time.time() - t
    if r.returncode != 0:
        print(r.stdout[-2000:], r.stderr[-2000:])
        raise SystemExit(f"meshtie failed on {deck}")
    c = json.load(open(os.path.join(out, "summary.json")))["cycles"][0]
    dofs = c.get("dofs") or c.get("n_dofs") or ""
    return ([p["displacement"] for p in c["results"]["probes"]] if "results" in c else [],
            [m["frequency_hz"] for m in c.get("modes", [])], wall, dofs)


def show(deck, probes, meshtie, degrees):
    print(f"\n=== {os.path.basename(deck)}")
    with tempfile.TemporaryDirectory() as work:
        rows = []
        ccx = calculix(deck, probes, work)
        if ccx is None:
            print("(ccx not found: apt-get install calculix-ccx for the CalculiX column)")
        for d in degrees:
            rows.append((f"meshtie p={d or 'deck'}",) + meshtie_run(meshtie, deck, probes, d, work))
        for i, p in enumerate(probes):
            print(f"u at {p}:")
            if ccx:
                print(f"  {'CalculiX':14s} {' '.join(f'{v:13.6e}' for v in ccx[0][i])}   (node at {ccx[3][i]})")
            for r in rows:
                print(f"  {r[0]:14s} {' '.join(f'{v:13.6e}' for v in r[1][i])}")
        if rows[0][2]:
            print("frequencies [Hz]:")
            if ccx:
                print(f"  {'CalculiX':14s} " + " ".join(f"{f:10.5g}" for f in ccx[1]))
            for r in rows:
                print(f"  {r[0]:14s} " + " ".join(f"{f:10.5g}" for f in r[2]))
        print("wall time [s]: " + (f"CalculiX {ccx[2]:.2f}; " if ccx else "") +
              "; ".join(f"{r[0]} {r[3]:.2f}" for r in rows))


def main():
    meshtie = os.path.abspath(sys.argv[1])
    if len(sys.argv) > 2:
        deck = os.path.abspath(sys.argv[2])
        probes = [tuple(float(c) for c in a.split(",")) for a in sys.argv[3:]]
        show(deck, probes, meshtie, [0, 4])
        return
    for name, probes in DECKS:
        show(os.path.join(MESHES, name), probes, meshtie, [0, 3, 4])


if __name__ == "__main__":
    main()

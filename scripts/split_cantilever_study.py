#!/usr/bin/env python3
"""Accuracy against time on the split cantilever of issue #11 (a benchmark, not a test).

The beam [0,10] x [0,1]^2 (E = 1e5, nu = 0.3) is two bodies tied by mortar at
x = 4.3, their cells in the ratio 1.37 (the right body coarser), clamped at x = 0,
a shear traction (0, 0, -1) on x = 10. For each order p, mesh and grading the
script runs meshtie and prints the whole-process wall time (start-up included),
the DoFs, the solver's iterations and the relative error of the tip deflection
u_z(10, 0.5, 0.5) against a reference (--reference; the default is extrapolated
from p = 4, 5, 6 on strongly graded meshes and trusted to about 2e-7). Results:
doc/split-cantilever.txt.

Grading: the left body's cells shrink toward the clamp along x ('x0: r') and,
with --edges, toward the four clamped edges across (y0, y1, z0, z1), where the
3D solution is singular.

    python3 scripts/split_cantilever_study.py                   # the default table
    python3 scripts/split_cantilever_study.py --cases "8,8,4,0.1,0.3,automatic"
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from meshtie_run import DEFAULT_MESHTIE, run  # noqa: E402

SCENE = """set Bodies = left, right
set Materials = m
set Test mode = true
subsection Material m
  set Young's modulus = 1e5
  set Poisson's ratio = 0.3
end
subsection Body left
  set Material = m
  set Polynomial degree = {p}
  set Boundary conditions = clamp
  subsection Mesh
    set Source = box
    set Lower corner = 0, 0, 0
    set Upper corner = 4.3, 1, 1
    set Subdivisions = {nl}, {ml}, {ml}
{grading}  end
  subsection Boundary condition clamp
    set Type = fixed
    set Boundary ids = x0
  end
end
subsection Body right
  set Material = m
  set Polynomial degree = {p}
  set Boundary conditions = tip
  subsection Mesh
    set Source = box
    set Lower corner = 4.3, 0, 0
    set Upper corner = 10, 1, 1
    set Subdivisions = {nr}, {mr}, {mr}
  end
  subsection Boundary condition tip
    set Type = traction
    set Boundary ids = x1
    set Traction = 0; 0; -1
  end
end
subsection Contact
  set Tie method = mortar
end
subsection Solver
  set Type = {solver}
  set Tolerance = {tolerance}
end
subsection Output
  set Graphics = none
  set Directory = {out}
  set Probe points = 10, 0.5, 0.5
end
"""


def timed_run(meshtie, scene, np=1):
    """Whole-process wall time (start-up included), summary, output on failure."""
    start = time.perf_counter()
    summary, out, err = run(meshtie, scene, np)
    return time.perf_counter() - start, summary, out + err


def scene(p, nl, ml, ratio, edges, solver, tolerance=1e-10, local=0, nr=0):
    # right body: cells 1.37 x the left body's (uniform) size across; along x
    # the same unless nr is given
    h = 4.3 / nl
    nr = nr if nr > 0 else max(1, round(5.7 / (1.37 * h)))
    mr = max(1, round(ml / 1.37))
    grading = ""
    if ratio < 1:
        g = f"x0: {ratio}"
        if edges < 1:
            g += f"; y0: {edges}; y1: {edges}; z0: {edges}; z1: {edges}"
        grading = f"    set Grading = {g}\n"
    if local > 0:
        grading += f"    set Local refinement = x0: {local}\n"
    return SCENE.format(p=p, nl=nl, ml=ml, nr=nr, mr=mr, grading=grading, solver=solver,
                        tolerance=tolerance, out="{out}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--reference", type=float, default=-0.04004002,
                    help="exact tip deflection u_z (default: the p = 4, 5, 6 sequence on 10 x "
                         "8 x 8 left cells graded x0: 0.001, edges 0.01, extrapolated in p "
                         "(-0.0400400138), plus the grading floor estimated from the 8 x 6 x 6 "
                         "sequence; trusted to about 2e-7, see doc/split-cantilever.txt)")
    ap.add_argument("--cases", default="2,4,2,1,1,direct;3,4,2,1,1,direct;3,4,2,0.1,1,direct;"
                    "4,4,2,0.1,1,direct;3,6,4,1,1,matrix-free;3,6,4,0.05,0.3,matrix-free;"
                    "4,6,4,1,1,matrix-free;4,6,4,0.05,0.3,matrix-free;"
                    "6,6,4,0.05,0.3,automatic;7,6,4,0.05,0.3,automatic;"
                    "4,8,6,0.005,0.02,matrix-free;4,10,8,0.001,0.01,matrix-free;"
                    "4,10,8,0.001,0.01,direct;4,12,8,0.0002,0.01,matrix-free;"
                    "6,8,6,0.005,0.02,matrix-free",
                    help="p,cells along x (left),cells across (left),x0 ratio,edge ratio,"
                         "solver (subsection Solver, 'Type')[,levels of local refinement "
                         "toward the clamp[,cells along x of the right body (0: as the "
                         "left body's uniform size, times 1.37)]]; ...")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks of every run")
    ap.add_argument("--tolerance", type=float, default=1e-10,
                    help="subsection Solver, 'Tolerance' (meshtie's default 1e-10)")
    a = ap.parse_args()
    rows = []
    for case in a.cases.split(";"):
        fields = case.split(",")
        p, nl, ml, ratio, edges, solver = fields[:6]
        local = int(fields[6]) if len(fields) > 6 else 0
        nr = int(fields[7]) if len(fields) > 7 else 0
        p, nl, ml, ratio, edges = int(p), int(nl), int(ml), float(ratio), float(edges)
        wall, s, err = timed_run(a.meshtie,
                                 scene(p, nl, ml, ratio, edges, solver, a.tolerance, local, nr),
                                 a.np)
        if s is None:
            print(f"# p={p} {nl}x{ml}: meshtie failed: {err[-400:]}", file=sys.stderr)
            continue
        c = s["cycles"][-1]
        uz = c["results"]["probes"][0]["displacement"][2]
        its = c["solver"].get("iterations", 0)
        rows.append((p, nl, ml, ratio, edges, local, c["dofs"], wall, its,
                     c["solver"]["method"].split(" (")[0], uz))
        print(f"# done p={p} {nl}x{ml} x0:{ratio} edges:{edges} local:{local} {c['dofs']} DoFs"
              f" {wall:.2f} s {its} its u_z {uz:.13g}", file=sys.stderr, flush=True)
    ref = a.reference
    print(f"# split cantilever, tied by mortar at x = 4.3 (cells 1.37 x coarser on the right),"
          f" tip deflection reference {ref:.12g}, solver tolerance {a.tolerance:g}")
    print("#  p  cells(left)  x0-ratio edge-ratio local     DoFs  wall[s]  its  solver"
          "        u_z(tip)          rel. error")
    for p, nl, ml, ratio, edges, local, dofs, wall, its, method, uz in rows:
        e = abs(uz - ref) / abs(ref)
        print(f"{p:4d}  {nl:3d}x{ml}x{ml}     {ratio:8.3g} {edges:8.3g} {local:5d} {dofs:9d} {wall:8.2f}"
              f" {its:4d}  {method:12s} {uz:.12g}  {e:.2e}")


if __name__ == "__main__":
    main()

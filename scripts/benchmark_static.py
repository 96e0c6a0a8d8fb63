#!/usr/bin/env python3
"""Static AMG-CG benchmark on a clamped cube (prints figures; never fails on time).

For p = 1..4 and three mesh sizes (about 1.3e4, 1e5 and 3.4e5 DoFs) it runs
meshtie on a unit cube clamped at z = 0 and loaded by a traction on z = 1, and
prints DoFs, phase times, AMG-CG iterations, the cost of one CG iteration in
matrix-vector products and the peak memory.

    python3 scripts/benchmark_static.py [--meshtie build/meshtie] [--np 1]
                                        [--degrees 1,2,3,4] [--sizes 16,32,48]

--sizes are the numbers of nodes per edge (p * cells + 1), which fix the DoFs.
"""
import argparse, sys

from meshtie_run import DEFAULT_MESHTIE, cost, run

PRM = """set Bodies = cube
set Materials = m
subsection Material m
  set Young's modulus = 1
  set Poisson's ratio = 0.3
end
subsection Body cube
  set Material = m
  set Polynomial degree = {p}
  set Boundary conditions = clamp, load
  subsection Mesh
    set Source = box
    set Subdivisions = {n}, {n}, {n}
  end
  subsection Boundary condition clamp
    set Type = fixed
    set Boundary ids = 4
  end
  subsection Boundary condition load
    set Type = traction
    set Boundary ids = 5
    set Traction = 0.01; 0; -0.01
  end
end
subsection Solver
  set Tolerance = 1e-8
  set Preconditioner = {pre}
end
subsection Output
  set Graphics = none
  set Directory = {out}
end
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--degrees", default="1,2,3,4")
    ap.add_argument("--sizes", default="16,32,48")
    ap.add_argument("--preconditioners", default="stiffness matrix,low-order refined",
                    help="what ML's AMG is built on (subsection Solver, 'Preconditioner')")
    a = ap.parse_args()
    print(f"# clamped unit cube, AMG-CG to 1e-8, {a.np} MPI rank(s)")
    print("# AMG on: K = the stiffness matrix, LOR = its low-order refined version")
    print("# p AMG      DoFs   setup_s  assembly_s  amg_setup_s  cg_s  iters  cg_it/spmv  peak_MB  B/DoF")
    for p in map(int, a.degrees.split(",")):
      for nodes in map(int, a.sizes.split(",")):
        for pre in a.preconditioners.split(","):
            n = max(1, round((nodes - 1) / p))
            s, out, err = run(a.meshtie, PRM.format(p=p, n=n, pre=pre, out="{out}"), a.np)
            if s is None:
                print(f"# p={p} n={n}: meshtie failed:\n{out}\n{err}", file=sys.stderr)
                continue
            c = s["cycles"][-1]
            setup, asm, peak = cost(c)
            sol = c["solver"]
            tag = "LOR" if pre.startswith("low") else "K"
            print(f"{p:3d} {tag:3s} {c['dofs']:8d} {setup:9.2f} {asm:11.2f}"
                  f" {sol['setup_time_s']:12.2f} {sol['solve_time_s']:5.2f} {sol['iterations']:6d}"
                  f" {sol.get('cg_iteration_in_spmv', 0):11.2f} {peak:8.0f}"
                  f" {peak * 2**20 * a.np / c['dofs']:6.0f}", flush=True)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Cost of building the ties on a large interface (prints figures; never fails on time).

Two thin layers [0, 0.02] x [0, 1]^2 (slave, n x n cells on the interface) and
[0.02, 0.04] x [0, 1]^2 (master, coarser), tied on x = 0.02, clamped at x = 0 and
pressed on x = 0.04. Reports slave nodes, tie time (detection + projection +
constraint lines), constraint merge time and their share of the whole static run.

    python3 scripts/benchmark_ties.py [--meshtie build/meshtie] [--n 316] [--np 1] [--degree 1]
        [--method node-to-face|mortar]
"""
import argparse

from meshtie_run import DEFAULT_MESHTIE, run

PRM = """set Bodies = slave, master
set Materials = m
subsection Material m
  set Young's modulus = 1
  set Poisson's ratio = 0.3
end
subsection Body slave
  set Material = m
  set Polynomial degree = {p}
  set Boundary conditions = clamp
  subsection Mesh
    set Source = box
    set Upper corner = 0.02, 1, 1
    set Subdivisions = 2, {n}, {n}
  end
  subsection Boundary condition clamp
    set Type = fixed
    set Boundary ids = 0
  end
end
subsection Body master
  set Material = m
  set Polynomial degree = {p}
  set Boundary conditions = press
  subsection Mesh
    set Source = box
    set Lower corner = 0.02, 0, 0
    set Upper corner = 0.04, 1, 1
    set Subdivisions = 2, {m}, {m}
  end
  subsection Boundary condition press
    set Type = pressure
    set Boundary ids = 1
    set Pressure = 0.01
  end
end
subsection Solver
  set Tolerance = 1e-8
end
subsection Contact
  set Tie method = {method}
end
subsection Output
  set Graphics = none
  set Directory = {out}
end
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--n", type=int, default=316)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--degree", type=int, default=1)
    ap.add_argument("--method", default="node-to-face")
    a = ap.parse_args()
    s, out, err = run(a.meshtie, PRM.format(p=a.degree, n=a.n, m=int(a.n * 0.63), method=a.method,
                                            out="{out}"), a.np)
    print(out)
    if s is None:
        print(err)
        return
    c = s["cycles"][-1]
    ph = {x["phase"]: x["wall_time_s"] for x in c["phases"]}
    total = sum(ph.values())
    t = c["ties"][0]
    tie = ph["Build ties"] + ph["Merge constraints"]
    print(f"slave contact nodes {t['contact_nodes']}, tied {t['tied_nodes']}, DoFs {c['dofs']}")
    print(f"build ties {ph['Build ties']:.2f} s, merge constraints {ph['Merge constraints']:.2f} s, "
          f"total run {total:.2f} s: ties are {100 * tie / total:.1f} % of the run")
    print(f"per slave node: {1e6 * ph['Build ties'] / max(1, t['contact_nodes']):.1f} us")
    sol = c.get("solver", {})
    print(f"solver {sol.get('method')}: {sol.get('iterations')} iterations, setup {sol.get('setup_time_s', 0):.2f} s, "
          f"solve {sol.get('solve_time_s', 0):.2f} s, matrix nonzeros {c.get('matrix_nonzeros')}")


if __name__ == "__main__":
    main()

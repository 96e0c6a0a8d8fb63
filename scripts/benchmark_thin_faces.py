#!/usr/bin/env python3
"""Tie detection cost against the aspect ratio of the master faces (prints figures; never fails on time).

A master block [0, 1]^3 whose faces on the joint x = 1 are 1/a x 1 (a = aspect ratio:
subdivisions 2 x a x 1), tied to a regular slave block [1, 2] x [0, 1]^2 of n^3 cells of
order 2. The cost per slave node of 'Build ties' should not depend on a (issue #9: it
was 270 times the regular joint's at a = 100 before the oriented-box pre-test).

    python3 scripts/benchmark_thin_faces.py [--meshtie build/meshtie] [--n 18] [--aspects 1,10,100]
"""
import argparse

from meshtie_run import DEFAULT_MESHTIE, run

PRM = """set Bodies = a, b
set Materials = m
subsection Material m
  set Young's modulus = 1000
  set Poisson's ratio = 0.3
end
subsection Body a
  set Material = m
  set Polynomial degree = 1
  set Boundary conditions = clamp
  subsection Mesh
    set Source = box
    set Upper corner = 1, 1, 1
    set Subdivisions = 2, {ny}, {nz}
  end
  subsection Boundary condition clamp
    set Type = fixed
    set Boundary ids = 0
  end
end
subsection Body b
  set Material = m
  set Polynomial degree = 2
  set Boundary conditions = pull
  subsection Mesh
    set Source = box
    set Lower corner = 1, 0, 0
    set Upper corner = 2, 1, 1
    set Subdivisions = 2, {n}, {n}
  end
  subsection Boundary condition pull
    set Type = traction
    set Boundary ids = 1
    set Traction = 1; 0; 0
  end
end
subsection Solver
  set Type = direct
end
subsection Output
  set Graphics = none
  set Directory = {out}
end
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--n", type=int, default=18)
    ap.add_argument("--aspects", default="1,10,100")
    a = ap.parse_args()
    print("aspect  master faces  slave nodes  build ties [s]  per slave node [us]")
    for aspect in [int(x) for x in a.aspects.split(",")]:
        # aspect 1: a regular joint with as many master faces as the thin one has
        ny, nz = (aspect, 1) if aspect > 1 else (10, 10)
        s, out, err = run(a.meshtie, PRM.format(ny=ny, nz=nz, n=a.n, out="{out}"), 1)
        if s is None:
            print(err)
            return
        c = s["cycles"][-1]
        ph = {x["phase"]: x["wall_time_s"] for x in c["phases"]}
        t = c["ties"][0]
        print(f"{aspect:6d}  {ny * nz:12d}  {t['contact_nodes']:11d}  {ph['Build ties']:14.4f}  "
              f"{1e6 * ph['Build ties'] / max(1, t['contact_nodes']):19.1f}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""h-convergence of a tied smooth problem (prints a table; never fails on time).

The manufactured solution of tests/static/manufactured_p*.prm on the unit cube,
split at x = 0.5 into two independently meshed bodies (cells of 1/4 and 1/6 before
refinement) tied by node-to-face constraints. For each p it runs meshtie with
several refinement cycles and prints the relative L2 and energy errors and rates.

    python3 scripts/tied_convergence.py [--meshtie build/meshtie] [--degrees 1,2,3] [--cycles 3]
"""
import argparse, os, re

from meshtie_run import DEFAULT_MESHTIE, run

here = os.path.dirname(os.path.abspath(__file__))


def scene(p, cycles, single):
    src = open(os.path.join(here, "..", "tests", "static", "manufactured_p1.prm")).read()
    get = lambda key: re.search(r"set " + key + r" = (.*)", src).group(1)
    u, f = get("Exact displacement"), get("Body force")
    t = re.findall(r"set Traction = (.*)", src)
    def body(name, lo, hi, sub, bcs):
        s = f"""subsection Body {name}
  set Material = unit
  set Polynomial degree = {p}
  set Body force = {f}
  set Boundary conditions = {", ".join(b[0] for b in bcs)}
  subsection Mesh
    set Source = box
    set Lower corner = {lo}
    set Upper corner = {hi}
    set Subdivisions = {sub}
  end
"""
        for name_, typ, ids, val in bcs:
            key = "Displacement" if typ == "displacement" else "Traction"
            s += f"  subsection Boundary condition {name_}\n    set Type = {typ}\n    set Boundary ids = {ids}\n    set {key} = {val}\n  end\n"
        return s + "end\n"
    sup = ("support", "displacement", "0, 2, 4", u)
    common = [("ty", "traction", "3", t[1]), ("tz", "traction", "5", t[2])]
    if single:
        bodies = "set Bodies = cube\n" + body("cube", "0, 0, 0", "1, 1, 1", "4, 4, 4",
                                               [sup, ("tx", "traction", "1", t[0])] + common)
    else:
        bodies = ("set Bodies = left, right\n" +
                  body("left", "0, 0, 0", "0.5, 1, 1", "2, 4, 4", [sup] + common) +
                  body("right", "0.5, 0, 0", "1, 1, 1", "3, 6, 6",
                       [("support", "displacement", "2, 4", u), ("tx", "traction", "1", t[0])] + common))
    return (bodies + "set Materials = unit\nsubsection Material unit\n  set Young's modulus = 1\n"
            "  set Poisson's ratio = 0.3\nend\nsubsection Solver\n  set Tolerance = 1e-12\nend\n"
            "subsection Output\n  set Graphics = none\n  set Directory = {out}\nend\n"
            f"subsection Verification\n  set Exact displacement = {u}\n  set Refinement cycles = {cycles}\nend\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--degrees", default="1,2,3")
    ap.add_argument("--cycles", type=int, default=3)
    a = ap.parse_args()
    print("# tied (x = 0.5, cells 1/4 | 1/6) vs one body (cells 1/4), manufactured solution")
    print("# p  mesh    cycle     DoFs        h   L2 error  rate  energy error  rate")
    for p in map(int, a.degrees.split(",")):
        for single in (False, True):
            s, out, err = run(a.meshtie, scene(p, a.cycles, single))
            if s is None:
                print(out, err)
                continue
            for i, c in enumerate(s["convergence"]):
                print(f"{p:3d}  {'one' if single else 'tied':5s} {i:6d} {c['dofs']:8d} {c['h']:8.4f}"
                      f" {c['relative_l2']:10.3e} {c.get('l2_rate', float('nan')):5.2f}"
                      f" {c['relative_energy']:12.3e} {c.get('energy_rate', float('nan')):5.2f}", flush=True)


if __name__ == "__main__":
    main()

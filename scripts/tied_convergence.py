#!/usr/bin/env python3
"""h-convergence of a tied smooth problem (prints a table; never fails on time).

The manufactured solution of tests/static/manufactured_p*.prm on the unit cube,
split at x = 0.5 into two independently meshed bodies (cells of 1/4 and 1/6 before
refinement) tied by node-to-face or dual mortar constraints, against the same cube
as one body (cells of 1/4). For each p it runs meshtie with several refinement
cycles and prints the relative L2 and energy errors and rates; --csv and --plot
write the table and a log-log plot of the errors against the DoFs.

    python3 scripts/tied_convergence.py [--meshtie build/meshtie] [--degrees 1,2,3]
        [--cycles 3] [--cycles-high 2] [--methods node-to-face,mortar] [--local 'z1: 1|y0: 1']
        [--csv doc/tied-convergence.csv] [--plot doc/tied-convergence.png]
"""
import argparse, os, re

from meshtie_run import DEFAULT_MESHTIE, run

here = os.path.dirname(os.path.abspath(__file__))


def scene(p, cycles, single, method="node-to-face", right=6, left=4, local=("", "")):
    src = open(os.path.join(here, "..", "tests", "static", "manufactured_p1.prm")).read()
    get = lambda key: re.search(r"set " + key + r" = (.*)", src).group(1)
    u, f = get("Exact displacement"), get("Body force")
    t = re.findall(r"set Traction = (.*)", src)
    def body(name, lo, hi, sub, bcs, refine=""):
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
""" + (f"    set Local refinement = {refine}\n" if refine else "") + """  end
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
                  body("left", "0, 0, 0", "0.5, 1, 1", f"{left // 2}, {left}, {left}", [sup] + common,
                       local[0]) +
                  body("right", "0.5, 0, 0", "1, 1, 1", f"{right // 2}, {right}, {right}",
                       [("support", "displacement", "2, 4", u), ("tx", "traction", "1", t[0])] + common,
                       local[1]))
    return (bodies + "set Materials = unit\nsubsection Material unit\n  set Young's modulus = 1\n"
            "  set Poisson's ratio = 0.3\nend\nsubsection Solver\n  set Tolerance = 1e-12\nend\n"
            "subsection Output\n  set Graphics = none\n  set Directory = {out}\nend\n"
            f"subsection Contact\n  set Tie method = {method}\nend\n"
            f"subsection Verification\n  set Exact displacement = {u}\n  set Refinement cycles = {cycles}\nend\n")


def at_dofs(one, dofs, col):
    """The one-body error at @p dofs: log-log interpolation between the two one-body
    meshes around it (extrapolation with the nearest pair's slope outside them)."""
    import math
    pts = sorted((r[3], r[col]) for r in one)
    if len(pts) < 2:
        return float("nan")
    k = 0
    while k < len(pts) - 2 and pts[k + 1][0] < dofs:
        k += 1
    (n0, e0), (n1, e1) = pts[k], pts[k + 1]
    slope = math.log(e1 / e0) / math.log(n1 / n0)
    return e0 * (dofs / n0) ** slope


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--degrees", default="1,2,3")
    ap.add_argument("--cycles", type=int, default=3)
    ap.add_argument("--cycles-high", type=int, default=2,
                    help="refinement cycles for p >= 3 (the finest mesh grows fast)")
    ap.add_argument("--methods", default="node-to-face,mortar")
    ap.add_argument("--right-cells", type=int, default=6,
                    help="cells across the right body (1/4 on the left): 6 is graded, 5 nearly balanced")
    ap.add_argument("--same-meshes", action="store_true",
                    help="also solve the conformal scenes 1/4 | 1/4 and 1/N | 1/N (ties of matching "
                         "meshes are exact) and compare the tied error with the error the same two "
                         "meshes give without a joint: sqrt(e_left(1/4)^2 + e_right(1/N)^2)")
    ap.add_argument("--local", default="",
                    help="'Local refinement' of the left and the right body, ';'-separated pairs "
                         "joined by '|', e.g. 'z1: 1|y0: 1': refinement that ends on the tied face "
                         "(hanging nodes on both sides of the joint)")
    ap.add_argument("--csv", default="")
    ap.add_argument("--plot", default="")
    a = ap.parse_args()
    rc = a.right_cells
    local = tuple((a.local.split("|") + ["", ""])[:2]) if a.local else ("", "")
    print(f"# tied (x = 0.5, cells 1/4 | 1/{rc}) vs one body (cells 1/4), manufactured solution"
          + (f"; local refinement left '{local[0]}', right '{local[1]}'" if a.local else ""))
    print("# p  mesh          cycle     DoFs        h   L2 error  rate  energy error  rate"
          "  L2 / one body  energy / one body (at equal DoFs)")
    rows = []
    same = []
    for p in map(int, a.degrees.split(",")):
        cycles = a.cycles if p <= 2 else a.cycles_high
        if a.same_meshes:
            ref = {}
            for key, lc in (("left", 4), ("right", rc)):
                sr, out, err = run(a.meshtie, scene(p, cycles, False, "mortar", lc, lc))
                if sr is None:
                    print(out, err)
                    continue
                ref[key] = [c["errors"]["per_body"][key] for c in sr["cycles"]]
        for method in ["one body"] + a.methods.split(","):
            single = method == "one body"
            s, out, err = run(a.meshtie, scene(p, cycles, single, "node-to-face" if single else method, rc,
                                               local=("", "") if single else local))
            if s is None:
                print(out, err)
                continue
            for i, c in enumerate(s["convergence"]):
                rows.append((p, method, i, c["dofs"], c["h"], c["relative_l2"], c.get("l2_rate", float("nan")),
                             c["relative_energy"], c.get("energy_rate", float("nan"))))
                ratio = ""
                if not single:
                    one = [r for r in rows if r[0] == p and r[1] == "one body"]
                    ratio = (f" {c['relative_l2'] / at_dofs(one, c['dofs'], 5):14.3f}"
                             f" {c['relative_energy'] / at_dofs(one, c['dofs'], 7):17.3f}")
                if a.same_meshes and not single and len(ref) == 2:
                    import math
                    e = {k: math.hypot(ref["left"][i][k], ref["right"][i][k])
                         for k in ("relative_l2", "relative_energy")}
                    ratio += (f"   same meshes, no joint: L2 {e['relative_l2']:.3e} (x {c['relative_l2'] / e['relative_l2']:.3f}),"
                              f" energy {e['relative_energy']:.3e} (x {c['relative_energy'] / e['relative_energy']:.3f})")
                    same.append((p, method, i, c["relative_l2"] / e["relative_l2"],
                                 c["relative_energy"] / e["relative_energy"]))
                print(f"{p:3d}  {method:12s} {i:6d} {c['dofs']:8d} {c['h']:8.4f}"
                      f" {c['relative_l2']:10.3e} {rows[-1][6]:5.2f}"
                      f" {c['relative_energy']:12.3e} {rows[-1][8]:5.2f}" + ratio, flush=True)
    if a.csv:
        with open(a.csv, "w") as f:
            f.write("p,method,cycle,dofs,h,relative_l2,l2_rate,relative_energy,energy_rate\n")
            for r in rows:
                f.write(",".join(str(x) for x in r) + "\n")
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
        styles = {"node-to-face": "s--", "mortar": "o-", "one body": "^:"}
        for ax, col, name in ((axes[0], 5, "relative L2 error"), (axes[1], 7, "relative energy error")):
            for p in sorted(set(r[0] for r in rows)):
                for method in a.methods.split(",") + ["one body"]:
                    pts = [(r[3], r[col]) for r in rows if r[0] == p and r[1] == method]
                    if pts:
                        st = styles.get(method, "x-")
                        ax.loglog([x for x, _ in pts], [y for _, y in pts], st,
                                  label=f"p = {p}, {method}", alpha=0.85)
            ax.set_xlabel("DoFs")
            ax.set_ylabel(name)
            ax.grid(True, which="both", alpha=0.3)
        axes[1].legend(fontsize=7, ncol=2)
        fig.suptitle(f"Tied manufactured solution (x = 0.5, cells 1/4 | 1/{rc}): node-to-face vs dual mortar vs one body")
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)


if __name__ == "__main__":
    main()

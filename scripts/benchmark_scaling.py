#!/usr/bin/env python3
"""Time and memory against DoFs, per polynomial degree and per solver (prints
figures, writes CSV and a PNG; never fails on time).

The clamped unit cube of scripts/benchmark_static.py (clamped at z = 0, traction on
z = 1, E = 1, nu = 0.3), solved to 1e-8 by AMG-CG with ML's AMG on the stiffness
matrix K, AMG-CG with AMG on the low-order refined matrix (LOR), CG on the
matrix-free operator with p-multigrid (MF: Chebyshev smoothing, AMG on the
trilinear level; the smoother chosen automatically, or MF-J / MF-CB: point Jacobi /
cell blocks) or with AMG on the LOR matrix (MF-LOR), and the direct
solver (MUMPS, up to --direct-max-dofs). For each run: DoFs, set-up time (meshes,
DoFs, constraints, matrix layout), assembly, preconditioner or factorization time,
solve time, iterations, peak memory and bytes per DoF.

    python3 scripts/benchmark_scaling.py [--meshtie build/meshtie] [--np 1]
        [--degrees 1,2,4] [--sizes 13,25,37] [--solvers K,LOR,MF,MF-J,MF-CB,MF-LOR,direct]
        [--direct-max-dofs 150000] [--csv doc/scaling.csv] [--plot doc/scaling.png]

--sizes are nodes per edge (p * cells + 1): equal sizes give equal DoFs for every p.
"""
import argparse, sys

from meshtie_run import DEFAULT_MESHTIE, cost, run
from benchmark_static import PRM

SOLVERS = {
    "K": ("AMG-CG", "stiffness matrix"),
    "LOR": ("AMG-CG", "low-order refined"),
    "MF": ("matrix-free", "p-multigrid"),
    "MF-J": ("matrix-free", "p-multigrid", "point Jacobi"),
    "MF-CB": ("matrix-free", "p-multigrid", "cell blocks"),
    "MF-LOR": ("matrix-free", "low-order refined"),
    "direct": ("direct", "automatic"),
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--degrees", default="1,2,4")
    ap.add_argument("--sizes", default="13,25,37")
    ap.add_argument("--solvers", default="K,LOR,MF,direct")
    ap.add_argument("--direct-max-dofs", type=int, default=150000)
    ap.add_argument("--csv", default="")
    ap.add_argument("--plot", default="")
    a = ap.parse_args()
    print(f"# clamped unit cube, tolerance 1e-8, {a.np} MPI rank(s); AMG on K or on its "
          "low-order refined matrix (LOR), matrix-free CG with p-multigrid (MF) or AMG on LOR (MF-LOR), or MUMPS")
    print("# p solver     DoFs  setup_s  assembly_s  precond_s  solve_s  total_s  iters  peak_MB  B/DoF")
    rows = []
    for p in map(int, a.degrees.split(",")):
        for nodes in map(int, a.sizes.split(",")):
            n = max(1, round((nodes - 1) / p))
            dofs = 3 * (n * p + 1) ** 3
            for name in a.solvers.split(","):
                solver_type, pre = SOLVERS[name][:2]
                smoother = SOLVERS[name][2] if len(SOLVERS[name]) > 2 else ""
                if name == "direct" and dofs > a.direct_max_dofs:
                    continue
                prm = PRM.format(p=p, n=n, pre=pre, out="{out}").replace(
                    "  set Tolerance = 1e-8", f"  set Tolerance = 1e-8\n  set Type = {solver_type}" +
                    (f"\n  set Multigrid smoother = {smoother}" if smoother else ""))
                s, out, err = run(a.meshtie, prm, a.np)
                if s is None:
                    print(f"# p={p} n={n} {name}: meshtie failed:\n{out[-500:]}\n{err[-500:]}",
                          file=sys.stderr)
                    continue
                c = s["cycles"][-1]
                setup, asm, peak = cost(c)
                sol = c["solver"]
                total = setup + asm + sol["setup_time_s"] + sol["solve_time_s"]
                row = dict(p=p, solver=name, dofs=c["dofs"], setup_s=setup, assembly_s=asm,
                           precond_s=sol["setup_time_s"], solve_s=sol["solve_time_s"],
                           total_s=total, iterations=sol.get("iterations", 0), peak_mb=peak,
                           bytes_per_dof=peak * 2**20 * a.np / c["dofs"])
                rows.append(row)
                print(f"{p:3d} {name:6s} {row['dofs']:8d} {setup:8.2f} {asm:11.2f}"
                      f" {row['precond_s']:10.2f} {row['solve_s']:8.2f} {total:8.2f}"
                      f" {row['iterations']:6d} {peak:8.0f} {row['bytes_per_dof']:6.0f}", flush=True)
    if a.csv:
        keys = list(rows[0].keys()) if rows else []
        with open(a.csv, "w") as f:
            f.write(",".join(keys) + "\n")
            for r in rows:
                f.write(",".join(str(r[k]) for k in keys) + "\n")
    if a.plot and rows:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
        marks = {"K": "s--", "LOR": "o-", "MF": "D-", "MF-J": "d-", "MF-CB": "P-", "MF-LOR": "v-",
                 "direct": "^:"}
        for p in sorted(set(r["p"] for r in rows)):
            for name in a.solvers.split(","):
                pts = sorted((r["dofs"], r["total_s"], r["peak_mb"]) for r in rows
                             if r["p"] == p and r["solver"] == name)
                if not pts:
                    continue
                label = f"p = {p}, {name}"
                axes[0].loglog([x[0] for x in pts], [x[1] for x in pts], marks.get(name, "x-"),
                               label=label, alpha=0.85)
                axes[1].loglog([x[0] for x in pts], [x[2] for x in pts], marks.get(name, "x-"),
                               label=label, alpha=0.85)
        axes[0].set_ylabel("set-up + assembly + solve [s]")
        axes[1].set_ylabel("peak memory [MB per rank]")
        for ax in axes:
            ax.set_xlabel("DoFs")
            ax.grid(True, which="both", alpha=0.3)
        axes[1].legend(fontsize=7, ncol=2)
        fig.suptitle(f"Clamped cube, static, tolerance 1e-8, {a.np} rank(s): AMG on K, AMG on LOR, matrix-free (p-MG, LOR), MUMPS")
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Modal benchmark: 20 modes of a tied free-free assembly (prints figures; never fails on time).

The split free-free steel cube of tests/modes/free_cube_split.prm (left half order p,
right half order p1, default p + 1, non-matching) at a chosen refinement: DoFs, time of
the set-up (assembly or matrix-free operator), of the factorization or preconditioner and
of the Krylov-Schur iteration, iterations, operator applications (one inner solve each),
inner CG iterations, peak memory, rigid-body modes found. With --compare, the same scene
again with another inner solver, and the largest relative difference of the elastic
eigenvalues.

    python3 scripts/benchmark_modes.py [--meshtie build/meshtie] [--np 1] [--n 10] [--p 2]
        [--p1 3] [--modes 20] [--mass consistent|spectral] [--inner auto|direct|AMG-CG|matrix-free]
        [--compare direct]
"""
import argparse

from meshtie_run import DEFAULT_MESHTIE, run

PRM = """set Analysis = modal
set Bodies = left, right
set Materials = steel
subsection Material steel
  set Young's modulus = 2.1e11
  set Poisson's ratio = 0.3
  set Density = 7800
end
subsection Body left
  set Material = steel
  set Polynomial degree = {p}
  subsection Mesh
    set Source = box
    set Upper corner = 0.5, 1, 1
    set Subdivisions = {n}, {n2}, {n2}
  end
end
subsection Body right
  set Material = steel
  set Polynomial degree = {p1}
  subsection Mesh
    set Source = box
    set Lower corner = 0.5, 0, 0
    set Subdivisions = {m}, {m2}, {m2}
  end
end
subsection Modal analysis
  set Number of modes = {modes}
  set Mass matrix = {mass}
  set Inner solver = {inner}
end
subsection Output
  set Graphics = none
  set Directory = {out}
end
"""


def measure(a, inner):
    m = max(1, int(a.n * 0.8))
    p1 = a.p1 if a.p1 > 0 else a.p + 1
    s, out, err = run(a.meshtie, PRM.format(p=a.p, p1=p1, n=a.n, n2=2 * a.n, m=m, m2=2 * m,
                                            modes=a.modes, mass=a.mass, inner=inner,
                                            out="{out}"), a.np)
    if s is None:
        print(out, err)
        return None
    c = s["cycles"][-1]
    e = c["eigen_solver"]
    setup = sum(x["wall_time_s"] for x in c["phases"]
                if x["phase"] in ("Setup matrix", "Assemble stiffness", "Assemble mass",
                                  "Matrix-free operator and loads", "Matrix-free operator"))
    total = sum(x["wall_time_s"] for x in c["phases"])
    peak = max(x["peak_memory_mb_max_rank"] for x in c["phases"])
    print(f"DoFs {c['dofs']}, p = {a.p} | {p1}, {a.modes} modes, {a.mass} mass, {a.np} rank(s), "
          f"inner solver {e['inner_solver'].split(' (')[0]}")
    print(f"  set-up (K, M or the operator) {setup:.1f} s, factorization / preconditioner "
          f"{e['factorization_time_s']:.1f} s, {e.get('method', 'Krylov-Schur')} {e['eigen_time_s']:.1f} s "
          f"({e['restarts']} iterations, {e['operator_applications']} solves, "
          f"{e['inner_cg_iterations']} inner CG iterations), total {total:.1f} s, "
          f"peak {peak:.0f} MB/rank, {peak * a.np * 1048576 / c['dofs']:.0f} bytes/DoF")
    print(f"  rigid-body modes {e['rigid_body_modes']} (expected "
          f"{e['expected_rigid_body_modes']}, deflated {e.get('deflated_rigid_modes', 0)}); "
          f"f7..f{a.modes}: " + ", ".join(f"{x['frequency_hz']:.2f}" for x in c["modes"][6:]))
    return [x["eigenvalue"] for x in c["modes"]]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--meshtie", default=DEFAULT_MESHTIE)
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--p", type=int, default=2)
    ap.add_argument("--p1", type=int, default=0, help="order of the right half (default p + 1)")
    ap.add_argument("--modes", type=int, default=20)
    ap.add_argument("--mass", default="consistent")
    ap.add_argument("--inner", default="auto")
    ap.add_argument("--compare", default="", help="a second inner solver to compare with")
    a = ap.parse_args()
    first = measure(a, a.inner)
    if first is None or not a.compare:
        return
    second = measure(a, a.compare)
    if second is None:
        return
    top = max(abs(x) for x in first)
    diff = max(abs(x - y) / abs(x) for x, y in zip(first, second) if abs(x) > 1e-8 * top)
    print(f"largest relative difference of the elastic eigenvalues: {diff:.2e}")


if __name__ == "__main__":
    main()

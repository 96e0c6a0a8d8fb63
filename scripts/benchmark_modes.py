#!/usr/bin/env python3
"""Modal benchmark: 20 modes of a tied free-free assembly (prints figures; never fails on time).

The split free-free steel cube of tests/modes/free_cube_split.prm (left half order p,
right half order p + 1, non-matching) at a chosen refinement: DoFs, time of the mass
assembly, of the factorization and of the Krylov-Schur iteration, iterations, operator
applications (one direct solve each), peak memory, rigid-body modes found.

    python3 scripts/benchmark_modes.py [--meshtie build/meshtie] [--np 1] [--n 10] [--p 2] [--modes 20]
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
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--p", type=int, default=2)
    ap.add_argument("--modes", type=int, default=20)
    ap.add_argument("--mass", default="consistent")
    a = ap.parse_args()
    m = max(1, int(a.n * 0.8))
    s, out, err = run(a.meshtie, PRM.format(p=a.p, p1=a.p + 1, n=a.n, n2=2 * a.n, m=m, m2=2 * m,
                                            modes=a.modes, mass=a.mass, out="{out}"), a.np)
    if s is None:
        print(out, err)
        return
    c = s["cycles"][-1]
    ph = {x["phase"]: x for x in c["phases"]}
    e = c["eigen_solver"]
    total = sum(x["wall_time_s"] for x in c["phases"])
    peak = max(x["peak_memory_mb_max_rank"] for x in c["phases"])
    print(f"DoFs {c['dofs']}, {a.modes} modes, {a.mass} mass, {a.np} rank(s)")
    print(f"assemble K {ph['Assemble stiffness']['wall_time_s']:.1f} s, assemble M "
          f"{ph['Assemble mass']['wall_time_s']:.1f} s, factorization {e['factorization_time_s']:.1f} s,"
          f" Krylov-Schur {e['eigen_time_s']:.1f} s ({e['restarts']} iterations, "
          f"{e['operator_applications']} solves), total {total:.1f} s, peak {peak:.0f} MB/rank")
    print(f"rigid-body modes {e['rigid_body_modes']} (expected {e['expected_rigid_body_modes']}); "
          f"f7..f{a.modes}: " + ", ".join(f"{x['frequency_hz']:.2f}" for x in c["modes"][6:]))


if __name__ == "__main__":
    main()

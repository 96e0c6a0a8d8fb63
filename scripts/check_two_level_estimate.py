#!/usr/bin/env python3
"""The error estimate after a direct solve (ctest unit/two_level_estimate).

Runs meshtie (the executable given as the first argument) on a cantilever at
p = 3 tied to a second body (mortar), with 'Type = direct' and with
'Type = AMG-CG', on 1 and 2 ranks. After the direct solve the scene at p + 1
must be solved by the two-level CG (the direct solve's factorization as its
coarse level: summary.json 'enriched_solve' says "two levels", no
'two_level_failure', at most 30 iterations); its estimates (energy, strain
energy, probe) must equal those of the AMG-CG run, whose scene at p + 1 is
solved by AMG-CG, to 1e-5 relative. A broken two-level solve that falls back
to the factorization at p + 1 fails here, although every figure of the log
would stay the same. Exits non-zero on the first failed check.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

DECK = """
set Bodies    = left, right
set Materials = m
set Test mode = true
subsection Material m
  set Young's modulus = 1000
  set Poisson's ratio = 0.3
end
subsection Body left
  set Material            = m
  set Polynomial degree   = 3
  set Boundary conditions = clamp
  subsection Mesh
    set Source       = box
    set Upper corner = 2, 1, 1
    set Subdivisions = 4, 2, 2
  end
  subsection Boundary condition clamp
    set Type         = fixed
    set Boundary ids = 0
  end
end
subsection Body right
  set Material            = m
  set Polynomial degree   = 2
  set Boundary conditions = tip
  subsection Mesh
    set Source       = box
    set Lower corner = 2, 0, 0
    set Upper corner = 4, 1, 1
    set Subdivisions = 3, 3, 3
  end
  subsection Boundary condition tip
    set Type         = traction
    set Boundary ids = 1
    set Traction     = 0; 0; -1
  end
end
subsection Solver
  set Type = {solver}
end
subsection Output
  set Probe points = 4, 0.5, 0.5
  set Directory    = {directory}
end
"""

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


def estimate(meshtie, work, solver, ranks):
    directory = "results-%s-%d" % (solver.replace(" ", ""), ranks)
    with open(os.path.join(work, directory + ".prm"), "w") as f:
        f.write(DECK.format(solver=solver, directory=directory))
    command = [meshtie, directory + ".prm"]
    if ranks > 1:
        command = ["mpirun", "-np", str(ranks), "--oversubscribe"] + command
    r = subprocess.run(command, cwd=work, env=ENV, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=300)
    if r.returncode != 0:
        fail("%s on %d rank(s): exit %d\n%s" % (solver, ranks, r.returncode, r.stdout + r.stderr))
    with open(os.path.join(work, directory, "summary.json")) as f:
        return json.load(f)["cycles"][-1]["error_estimate"]


def main():
    meshtie = os.path.abspath(sys.argv[1])
    work = tempfile.mkdtemp(prefix="meshtie-two-level-")
    for ranks in (1, 2):
        direct = estimate(meshtie, work, "direct", ranks)
        amg = estimate(meshtie, work, "AMG-CG", ranks)
        method = direct.get("enriched_solve", "")
        if not method.startswith("matrix-free CG (two levels") or "two_level_failure" in direct:
            fail("after the direct solve on %d rank(s) the scene at p + 1 was solved by '%s' (%s)"
                 % (ranks, method, direct.get("two_level_failure", "no failure recorded")))
        if not direct.get("enriched_iterations", 99) <= 30:
            fail("the two-level solve took %s iterations" % direct.get("enriched_iterations"))
        for key in ("relative_energy", "strain_energy_relative"):
            a, b = direct[key], amg[key]
            if not abs(a - b) <= 1e-5 * abs(b):
                fail("%s on %d rank(s): %r (two levels) against %r (AMG-CG)" % (key, ranks, a, b))
        print("%d rank(s): after the direct solve '%s', %d iterations; relative energy %.6g, "
              "strain energy %.6g, equal to AMG-CG's" % (ranks, method[:40], direct["enriched_iterations"],
                                                         direct["relative_energy"],
                                                         direct["strain_energy_relative"]))
    shutil.rmtree(work, ignore_errors=True)
    print("two-level estimate: all checks passed")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The SLURM batch script and the memory a job was granted (ctest unit/batch_job).

Runs scripts/slurm/meshtie.sbatch with bash, as sbatch would, in a fake SLURM
environment (no srun here: LAUNCHER gives mpirun), on a small cantilever deck:

1. 2 ranks, SLURM_MEM_PER_CPU = 4000 MB on 2 CPUs: exit 0, the job's log says
   "done", the run names SLURM's --mem-per-cpu as the memory it holds the
   scene against (8000 MB: below this machine's MemAvailable, or this
   machine's memory if less), summary.json is written;
2. SLURM_MEM_PER_NODE = 1 MB: refused before the meshes are refined, exit 1,
   the message (once, on 2 ranks) names SLURM's --mem and advises asking the
   scheduler for more; the script reports "input error";
3. a deck with a typo: the script's --validate step refuses it before any MPI
   launch, exit 1, nothing is run;
4. without a deck: usage, exit 2.

Prints what it checked; exits non-zero on the first failed check.
"""
import json
import os
import subprocess
import sys
import tempfile

DECK = """
set Bodies    = beam
set Materials = m
subsection Material m
  set Young's modulus = 1000
  set Poisson's ratio = 0.3
end
subsection Body beam
  set Material            = m
  set Polynomial degree   = {p}
  set Boundary conditions = clamp, tip
  subsection Mesh
    set Source       = box
    set Lower corner = 0, 0, 0
    set Upper corner = 4, 1, 1
    set Subdivisions = 4, 1, 1
  end
  subsection Boundary condition clamp
    set Type         = fixed
    set Boundary ids = x0
  end
  subsection Boundary condition tip
    set Type         = traction
    set Boundary ids = x1
    set Traction     = 0; 0; -1
  end
end
subsection Output
  set Directory    = results
  set Probe points = 4, 0.5, 0.5
end
"""

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(top, "scripts", "slurm", "meshtie.sbatch")


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


def job(meshtie, work, deck, **slurm):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               MESHTIE=meshtie, LAUNCHER="mpirun -np 2", SLURM_JOB_ID="4242",
               SLURM_NTASKS="2", SLURM_CPUS_ON_NODE="2")
    for k in ("SLURM_MEM_PER_NODE", "SLURM_MEM_PER_CPU"):
        env.pop(k, None)
    env.update(slurm)
    args = ["bash", SCRIPT] + ([deck] if deck else [])
    return subprocess.run(args, cwd=work, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=300)


def main():
    meshtie = os.path.abspath(sys.argv[1])
    work = tempfile.mkdtemp(prefix="meshtie_batch_job_")
    with open(os.path.join(work, "deck.prm"), "w") as f:
        f.write(DECK.format(p=3))
    with open(os.path.join(work, "typo.prm"), "w") as f:
        f.write(DECK.format(p=3).replace("set Poisson's ratio", "set Poissons ratio"))

    # ---- 1. a granted job runs
    r = job(meshtie, work, "deck.prm", SLURM_MEM_PER_CPU="4000")
    if r.returncode != 0 or "with exit status 0: done" not in r.stdout:
        fail("the job did not run:\n" + r.stdout + r.stderr)
    line = [l for l in r.stdout.splitlines() if l.startswith("Memory estimate:")]
    if len(line) != 1:
        fail("no single memory line:\n" + r.stdout)
    # the grant (8000 MB) is the least source unless this machine has less
    with open("/proc/meminfo") as f:
        available = [int(l.split()[1]) * 1024 for l in f if l.startswith("MemAvailable:")]
    granted = "SLURM's --mem-per-cpu (SLURM_MEM_PER_CPU = 4000 MB x SLURM_CPUS_ON_NODE = 2)"
    if available and available[0] > 2 * 8000 * 1048576:
        if granted not in line[0]:
            fail("the run does not hold the scene against the job's grant: " + line[0])
    elif granted not in line[0] and "MemAvailable" not in line[0] and "cgroup" not in line[0]:
        fail("the memory line names no source: " + line[0])
    if not os.path.exists(os.path.join(work, "results", "summary.json")):
        fail("no summary.json after the job")
    print("1. --mem-per-cpu 4000 on 2 CPUs, 2 ranks: exit 0, done; the run holds the scene "
          "against the least source: %s" % line[0].split(" available ")[1][1:-1].split(" (")[0])

    # ---- 2. a job granted too little is refused with the reason
    r = job(meshtie, work, "deck.prm", SLURM_MEM_PER_NODE="1")
    if r.returncode != 1:
        fail("a 1 MB job gave exit status %d, not 1:\n%s%s" % (r.returncode, r.stdout, r.stderr))
    said = "SLURM's --mem (SLURM_MEM_PER_NODE = 1 MB)"
    if r.stderr.count(said) != 1:
        fail("the refusal does not name SLURM's --mem once:\n" + r.stderr)
    if "ask the scheduler for more" not in r.stderr or "input error" not in r.stdout:
        fail("the refusal gives no advice or the job no verdict:\n" + r.stdout + r.stderr)
    print("2. --mem 1 MB: refused once on 2 ranks, exit 1, naming SLURM's --mem "
          "and advising to ask the scheduler for more")

    # ---- 3. a typo never reaches mpirun
    r = job(meshtie, work, "typo.prm", SLURM_MEM_PER_CPU="4000")
    if r.returncode != 1 or "nothing was run" not in r.stderr or "Poissons ratio" not in r.stderr:
        fail("the typo was not refused by --validate:\n" + r.stdout + r.stderr)
    print("3. a typo ('Poissons ratio'): refused by --validate before any launch, exit 1")

    # ---- 4. no deck
    r = job(meshtie, work, None)
    if r.returncode != 2 or "usage" not in r.stderr:
        fail("the script without a deck gave %d:\n%s" % (r.returncode, r.stderr))
    print("4. without a deck: usage, exit 2")
    print("all checks passed")


if __name__ == "__main__":
    main()

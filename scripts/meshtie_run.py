"""Shared helper of the benchmark and study scripts: run meshtie on a scene text.

run(meshtie, scene, np=1) writes `scene` (in which "{out}" stands for the output
directory) to a temporary parameter file, runs meshtie on `np` MPI ranks with one
BLAS thread per rank, and returns (summary, stdout, stderr); summary is the parsed
summary.json, or None if meshtie failed.

cost(cycle) sums a cycle's phases of summary.json into the figures the benchmarks
print: set-up (meshes, DoFs, constraints, support check, matrix layout), assembly
and the peak memory over the phases.
"""
import json
import os
import subprocess
import tempfile

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")

DEFAULT_MESHTIE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "meshtie")


def run(meshtie, scene, np=1):
    with tempfile.TemporaryDirectory() as tmp:
        prm = os.path.join(tmp, "scene.prm")
        with open(prm, "w") as f:
            f.write(scene.replace("{out}", tmp))
        cmd = [meshtie, prm]
        if np > 1:
            cmd = ["mpirun", "-np", str(np), "--oversubscribe"] + cmd
        r = subprocess.run(cmd, env=ENV, capture_output=True, text=True)
        if r.returncode != 0:
            return None, r.stdout, r.stderr
        with open(os.path.join(tmp, "summary.json")) as f:
            return json.load(f), r.stdout, r.stderr


SETUP_PHASES = ("Build meshes", "Distribute DoFs", "Build constraints", "Check supports",
                "Setup matrix")


def cost(cycle):
    """(set-up seconds, assembly seconds, peak MB of the largest rank) of one cycle."""
    ph = {x["phase"]: x for x in cycle["phases"]}
    setup = sum(ph[k]["wall_time_s"] for k in SETUP_PHASES if k in ph)
    # the assembled matrix, or the matrix-free operator's set-up and the loads
    assembly = ph.get("Assemble stiffness", ph.get("Matrix-free operator and loads"))
    return (setup, assembly["wall_time_s"],
            max(x["peak_memory_mb_max_rank"] for x in cycle["phases"]))

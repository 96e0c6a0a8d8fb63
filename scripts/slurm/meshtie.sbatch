#!/bin/bash
# meshtie as a SLURM batch job (README, "Batch jobs on a cluster").
#
#   sbatch scripts/slurm/meshtie.sbatch DECK.prm [--set "Subsection/Entry=value" ...]
#   sbatch --ntasks=64 --mem-per-cpu=3G --time=02:00:00 scripts/slurm/meshtie.sbatch DECK.prm
#
# The #SBATCH lines are defaults that the sbatch command line overrides. Memory:
# meshtie holds the scene against what the job was granted (SLURM_MEM_PER_NODE or
# SLURM_MEM_PER_CPU x SLURM_CPUS_ON_NODE, and the job's cgroup limit) before it
# builds the fine meshes, and refuses with exit status 1 and an estimate when it
# cannot fit; `meshtie --dry-run DECK.prm` under the same allocation prints the DoFs
# and tie rows per rank and the peak memory without solving.
#
# The job ends with meshtie's exit status, so that `sbatch --dependency=afterok:JOB`
# runs the next job only after a complete run whose verification (if asked for)
# passed. The statuses (README, "Exit status"): 0 done, 1 input error, 2 command
# line, 3 internal error, 4 out of memory, 5 failed computation (unconverged,
# singular, a failed check, a target accuracy missed), 6 failed verification,
# 128 + N killed by signal N (SLURM's time limit sends SIGTERM: 143, then SIGKILL:
# 137; so does the kernel's out-of-memory killer).
#
# Set MESHTIE to the executable if it is not on PATH; LAUNCHER="mpirun -np N" to
# launch without srun (also outside SLURM, where SLURM_NTASKS gives N, default 1).
#SBATCH --job-name=meshtie
#SBATCH --ntasks=4
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=4G
#SBATCH --time=01:00:00
#SBATCH --output=meshtie-%j.log

set -u
if [ $# -lt 1 ]; then
  echo "usage: sbatch meshtie.sbatch DECK.prm [meshtie options such as --set ...]" >&2
  exit 2
fi
deck=$1
shift
meshtie=${MESHTIE:-meshtie}
# one thread per rank: the ranks fill the cores SLURM gave the job
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}

echo "== meshtie job ${SLURM_JOB_ID:-(no SLURM job)} on ${SLURM_JOB_NODELIST:-$(hostname)}:" \
  "${SLURM_NTASKS:-1} ranks, deck $deck, started $(date -u +%FT%TZ)"

# the deck first, without MPI and in a second: a typo must not wait in the
# queue for the whole allocation to fail
"$meshtie" --validate "$deck" "$@"
status=$?
if [ $status -ne 0 ]; then
  echo "== the deck is not valid (exit status $status): nothing was run" >&2
  exit $status
fi

if [ -n "${LAUNCHER:-}" ]; then
  launch=($LAUNCHER)
elif command -v srun > /dev/null 2>&1 && [ -n "${SLURM_JOB_ID:-}" ]; then
  # one rank fails: the whole step ends at once, not after the time limit
  launch=(srun --kill-on-bad-exit=1)
else
  launch=(mpirun -np "${SLURM_NTASKS:-1}")
fi
"${launch[@]}" "$meshtie" "$deck" "$@"
status=$?

case $status in
  0) what="done" ;;
  1) what="input error: the message above says what was found and expected" ;;
  2) what="command-line usage: meshtie --help" ;;
  3) what="internal error of meshtie or a library: please report the scene" ;;
  4) what="a rank ran out of memory: more ranks or nodes, --mem-per-cpu, or a smaller scene" ;;
  5) what="failed computation: an unconverged or singular solve, a failed check or a missed target accuracy" ;;
  6) what="failed verification: the results miss the answer of subsection Verification" ;;
  137) what="killed (SIGKILL): the time limit, or the kernel's out-of-memory killer (sacct -j ${SLURM_JOB_ID:-JOB} -o State,MaxRSS)" ;;
  143) what="terminated (SIGTERM): the time limit or scancel" ;;
  *) what="exit status $status (see the log above)" ;;
esac
echo "== meshtie ended $(date -u +%FT%TZ) with exit status $status: $what"
exit $status

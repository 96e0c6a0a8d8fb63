#!/usr/bin/env bash
# Run the whole test suite under several OpenBLAS kernels and thread counts,
# forcing every test to rerun, to show that the references do not depend on
# the processor (tests/README.md). Prints one line per setting; exits
# non-zero if any setting fails.
#
#   bash scripts/test_kernels.sh                  # Haswell and Sandybridge, 1 and 2 threads
#   bash scripts/test_kernels.sh Zen:1 Haswell:2  # chosen settings (kernel:threads)
set -uo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${MESHTIE_BUILD_DIR:-$top/build}
settings=("$@")
[ ${#settings[@]} -eq 0 ] && settings=(Haswell:1 Sandybridge:1 Haswell:2 Sandybridge:2)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cd "$build" || exit 1
status=0
for s in "${settings[@]}"; do
  kernel=${s%%:*} threads=${s##*:}
  # the harness reruns a test only when its output is missing
  find tests -path '*.release/*' \( -name output -o -name diff \) -delete
  start=$(date +%s)
  OPENBLAS_CORETYPE=$kernel OPENBLAS_NUM_THREADS=$threads \
    ctest -j "$(nproc)" -E mpirun > "kernels-$kernel-$threads.log" 2>&1
  a=$?
  OPENBLAS_CORETYPE=$kernel OPENBLAS_NUM_THREADS=$threads \
    ctest -j 1 -R mpirun >> "kernels-$kernel-$threads.log" 2>&1
  b=$?
  summary=$(grep -E '^[0-9]+% tests passed' "kernels-$kernel-$threads.log" | tr '\n' ' ')
  echo "OPENBLAS_CORETYPE=$kernel OPENBLAS_NUM_THREADS=$threads: $summary($(( $(date +%s) - start )) s)"
  if [ $a -ne 0 ] || [ $b -ne 0 ]; then
    status=1
    grep -E '^[[:space:]]+[0-9]+ - ' "kernels-$kernel-$threads.log"
  fi
done
exit $status

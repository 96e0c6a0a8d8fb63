#!/usr/bin/env bash
# Set up meshtie on Debian 12 (as root): install the missing Debian packages,
# configure and build (Release), then either run the built-in example or the
# whole test suite.
#
#   bash scripts/setup.sh run    # build, then run prm/cantilever.prm on 2 ranks
#   bash scripts/setup.sh test   # build, then run every ctest test
#   bash scripts/setup.sh build  # build only
set -euo pipefail

mode=${1:-run}
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${MESHTIE_BUILD_DIR:-$top/build}
jobs=$(nproc)

packages=(libdeal.ii-dev libgmsh-dev nlohmann-json3-dev openmpi-bin libopenmpi-dev gmsh
          numdiff libopenblas0-pthread ccache cmake make g++ perl python3)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Open MPI refuses root without these; one BLAS thread per MPI rank unless
# the caller says otherwise.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1} OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

echo "== configuring and building in $build"
mkdir -p "$build"
cmake -S "$top" -B "$build" -DCMAKE_BUILD_TYPE=Release > "$build/cmake.log" 2>&1 ||
  { cat "$build/cmake.log"; exit 1; }
cmake --build "$build" -j "$jobs"

case "$mode" in
  build) ;;
  run)
    cd "$build"
    mpirun -np 2 ./meshtie "$top/prm/cantilever.prm"
    ;;
  test)
    cd "$build"
    # serial tests first, then the MPI ones (each uses 2 or 3 ranks); both
    # groups always run, and one summary lists every failure
    status=0
    ctest -j "$jobs" -E 'mpirun' --output-on-failure 2>&1 | tee ctest-serial.log || status=1
    ctest -j 1 -R 'mpirun' --output-on-failure 2>&1 | tee ctest-mpi.log || status=1
    echo "== summary"
    grep -h -E '^[0-9]+% tests passed' ctest-serial.log ctest-mpi.log | sed 's/^/   /'
    if [ $status -ne 0 ]; then
      echo "== FAILED:"
      sed -n '/The following tests FAILED:/,$p' ctest-serial.log ctest-mpi.log |
        grep -E '^[[:space:]]+[0-9]+ - ' || echo "   (ctest itself failed; see above)"
      exit 1
    fi
    echo "== all tests passed"
    ;;
  *)
    echo "usage: $0 [run|test|build]" >&2
    exit 2
    ;;
esac

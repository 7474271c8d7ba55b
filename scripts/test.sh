#!/usr/bin/env bash
# Builds wvs and runs the whole test suite (ctest). Installs what is missing first: the main job's
# packages and the tests', ViSP (WVS_WITH_VISP=0 leaves it out), MPI and Python.
#   scripts/test.sh [build-dir] [extra cmake arguments...]
# The benchmark programs are not tests: they are built only with -DWVS_BUILD_BENCHMARKS=ON (.ci/run
# passes it) or by scripts/bench.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
shift || true
# WVS_SETUP_SETS: the sets of scripts/setup.sh to install (.ci/run's sanitizer stage names its own).
read -r -a sets <<< "${WVS_SETUP_SETS:-main tests visp mpi python}"
bash "$root/scripts/setup.sh" "${sets[@]}"
jobs="$(nproc)"
# The folder may have been configured by scripts/run.sh (the wvs program alone): turn the tests and
# proofs on, and let python/CMakeLists.txt decide again whether the module can be built (-U). A new
# folder gets Ninja and clang-14 unless CC and CXX say otherwise (scripts/build-folder.sh).
source "$root/scripts/build-folder.sh"
wvs_new_folder "$build"
wvs_visp_option
cmake -S "$root" -B "$build" "${new_folder[@]}" -DCMAKE_BUILD_TYPE=Release -DWVS_BUILD_TESTS=ON -DWVS_BUILD_PROOFS=ON \
  -DWVS_BUILD_BENCHMARKS=OFF -UWVS_BUILD_PYTHON "${visp[@]}" "$@"
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 900

#!/usr/bin/env bash
# Checks that ccache hits do not depend on where the checkout is: builds the same objects of the
# sanitizer stage's configuration (.ci/run stage 2: clang-14, -O1 -gline-tables-only, ASan + UBSan)
# from two clones of HEAD in different folders, with one cache that starts empty, and prints each
# clone's hits and misses (the second should be all hits). Uses its own CCACHE_DIR, never yours.
#   scripts/ccache-clones.sh [WORK-DIR]     (default: /var/tmp/wvs-ccache-clones)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="${1:-/var/tmp/wvs-ccache-clones}"
rm -rf "$work" && mkdir -p "$work"
export CCACHE_DIR="$work/ccache"
for clone in "$work/clone-a" "$work/another-folder/clone-b"; do
  git clone -q "$repo" "$clone"
  cd "$clone"
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" -DWVS_SANITIZE=ON -DWVS_FUZZ=ON \
    -DWVS_BUILD_BENCHMARKS=OFF -DWVS_WITH_VISP=OFF -DWVS_WITH_MPI=OFF -DWVS_BUILD_PYTHON=OFF > configure.log
  ccache -z > /dev/null
  # Two unity batches (cmake/WvsHelpers.cmake) of the core library, then one of the core tests
  # (wvs_add_test_group), of tests that read WVS_SOURCE_DIR (io) and of the no_malloc tests.
  # Ninja, as .ci/run's new build folders (scripts/build-folder.sh): it compiles from the build
  # folder, where the Makefile generator compiled from each target's own.
  objects=(core/CMakeFiles/wvs_core.dir/wvs_core_unity_0.cpp.o core/CMakeFiles/wvs_core.dir/wvs_core_unity_2.cpp.o)
  for group in core io no_malloc; do objects+=(tests/CMakeFiles/${group}_tests.dir/${group}_tests_unity_0.cpp.o); done
  ninja -C build-asan "${objects[@]}" > /dev/null
  echo "$clone: $(ccache -s | grep -E '^ *(Hits|Misses):' | tr -s ' ' | tr '\n' ';')"
done

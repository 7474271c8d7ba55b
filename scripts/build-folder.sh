# Sourced by scripts/run.sh, test.sh, bench.sh and fuzz.sh: what a build folder they configure
# for the first time gets. `wvs_new_folder BUILD-DIR [CC CXX]` fills the array `new_folder` with the
# arguments of that first `cmake -S -B` and exports CC and CXX (the environment's if set, else the
# ones given, else clang-14); a folder already configured keeps the generator and compiler it has
# (CMake cannot change either in place), and `new_folder` stays empty.
# - The Ninja generator: it compiles a target's objects while the libraries the target links are
#   still being compiled, where the Makefile generator waits for them, so both cores stay busy.
# - clang-14 for run.sh and test.sh: on this code it takes a third to two fifths less CPU than
#   GCC 12 at -O3 (docs/build.md). .ci/run's first stage builds with GCC 12 and -Werror, and the
#   benchmarks' published figures are GCC 12's, so both compilers are built and tested.
wvs_new_folder() {
  new_folder=()
  if [[ -f "$1/CMakeCache.txt" ]]; then return; fi
  new_folder=(-G Ninja)
  export CC="${CC:-${2:-clang-14}}" CXX="${CXX:-${3:-clang++-14}}"
}

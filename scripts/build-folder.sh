# Sourced by scripts/run.sh, test.sh, bench.sh and fuzz.sh: how they configure a build folder.
# (ccache's CCACHE_BASEDIR needs nothing here: the compiler launcher of CMakeLists.txt sets it.)
# `wvs_new_folder BUILD-DIR [CC CXX]` fills the array `new_folder` with the arguments of a folder's
# first `cmake -S -B` and exports CC and CXX (the environment's if set, else the ones given, else
# clang-14); a folder already configured keeps the generator and compiler it has (CMake cannot
# change either in place), and `new_folder` stays empty. What a new folder gets:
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

# `wvs_visp_option` fills the array `visp` with -DWVS_WITH_VISP=ON where Debian's libvisp-dev is
# installed (scripts/setup.sh visp), else OFF: the classic law is then also checked against vpServo
# itself and timed beside it; nothing else needs ViSP.
wvs_visp_option() {
  visp=(-DWVS_WITH_VISP=OFF)
  if dpkg-query -W -f='${Status}' libvisp-dev 2> /dev/null | grep -q "install ok installed"; then visp=(-DWVS_WITH_VISP=ON); fi
}

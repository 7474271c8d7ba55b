#!/usr/bin/env bash
# Installs the Debian packages of the chosen purposes, skipping those already present. Run as root
# (or with sudo).
#   scripts/setup.sh [SET...]      (no SET: all of them)
# The sets, one per purpose:
#   main      the wvs program (scripts/run.sh): compilers (GCC 12, and clang-14, which run.sh and
#             test.sh build with: scripts/build-folder.sh), CMake, Ninja, ccache and the libraries the
#             `wvs` target links (Eigen, Ceres, NLopt, yaml-cpp, nlohmann-json, CLI11, gnuplot-iostream)
#   tests     the test suite's additions (Boost.Test) and the benchmarks' (Google Benchmark)
#   visp      ViSP's vpServo: the agreement test and the benchmark peer (nothing else needs it;
#             WVS_WITH_VISP=0 leaves it out whatever the sets)
#   sanitize  clang-14's ASan/UBSan and libFuzzer runtimes (.ci/run's stages 2 and 3, scripts/fuzz.sh)
#   mpi       OpenMPI: sweeps, margins and basin tuning under mpirun
#   python    `import wvs` (pybind11) and its pytest suite
#   measure   debootstrap, for scripts/measure-fresh.sh (not among "all")
#   search    jq, for scripts/vision_search.sh's table (not among "all")
set -euo pipefail

declare -A sets
sets[main]="build-essential clang-14 cmake ninja-build ccache
  libeigen3-dev
  libceres-dev
  libnlopt-cxx-dev
  libboost-iostreams-dev libboost-filesystem-dev libboost-system-dev libgnuplot-iostream-dev gnuplot-nox
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev"
sets[tests]="libboost-test-dev libbenchmark-dev"
# libomp-14-dev: ViSP's CMake config compiles and links each program that finds it with -fopenmp
# (the ported tutorials); under clang-14 that is LLVM's OpenMP runtime, which ViSP does not bring.
sets[visp]="libvisp-dev libomp-14-dev"
sets[sanitize]="clang-14 libclang-rt-14-dev libfuzzer-14-dev"
sets[mpi]="libopenmpi-dev openmpi-bin"
sets[python]="pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib"
sets[measure]="debootstrap"
sets[search]="jq"
all=(main tests visp sanitize mpi python)

chosen=("$@")
if ((${#chosen[@]} == 0)); then chosen=("${all[@]}"); fi
packages=()
for set in "${chosen[@]}"; do
  if [[ -z "${sets[$set]+x}" ]]; then
    echo "setup: unknown set \"$set\" (expected one of: ${all[*]} measure search)" >&2
    exit 2
  fi
  if [[ "$set" == visp && "${WVS_WITH_VISP:-1}" != 1 ]]; then
    echo "setup: visp left out (WVS_WITH_VISP=${WVS_WITH_VISP})"
    continue
  fi
  read -r -a listed <<< "$(echo ${sets[$set]})"
  packages+=("${listed[@]}")
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then missing+=("$p"); fi
done
if ((${#missing[@]} == 0)); then
  echo "setup: ${chosen[*]}: all ${#packages[@]} packages present"
  exit 0
fi
echo "setup: ${chosen[*]}: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
# --force-unsafe-io: dpkg skips its fsync after each file, as Debian's container images do (a
# build machine does not need a half-installed package to survive a power cut).
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
  -o Dpkg::Options::=--force-unsafe-io "${missing[@]}" > /dev/null
echo "setup: done"

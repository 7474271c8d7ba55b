#!/usr/bin/env bash
# Installs the Debian packages wvs needs, skipping those already present. Run as root.
set -euo pipefail

packages=(
  build-essential cmake ccache
  libeigen3-dev            # core/
  libceres-dev             # depth estimation
  libnlopt-cxx-dev         # tuning of n, m
  libboost-test-dev libboost-iostreams-dev libboost-filesystem-dev libboost-system-dev
  libgnuplot-iostream-dev gnuplot-nox
  libbenchmark-dev
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev
  clang-14 libclang-rt-14-dev libfuzzer-14-dev  # the sanitizer and fuzzing stages of .ci/run (ASan, UBSan, libFuzzer runtimes)
  libopenmpi-dev openmpi-bin                     # sweeps, margins and basin tuning under mpirun
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib  # python/ (import wvs)
)
# ViSP's vpServo: the agreement tests and the benchmark peer. WVS_WITH_VISP=0 skips it.
if [[ "${WVS_WITH_VISP:-1}" == 1 ]]; then packages+=(libvisp-dev); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then missing+=("$p"); fi
done
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" > /dev/null
echo "setup: done"

#!/usr/bin/env bash
# Builds wvs and runs the whole test suite (ctest). Installs what is missing first.
#   scripts/test.sh [build-dir] [extra cmake arguments...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
shift || true
bash "$root/scripts/setup.sh"
jobs="$(nproc)"
# ccache hits do not depend on where the checkout is (see CMakeLists.txt, WVS_CCACHE).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
# Where ViSP is installed (WVS_WITH_VISP=1 scripts/setup.sh), the classic law is also checked
# against vpServo itself; nothing else needs it.
visp=()
if dpkg-query -W -f='${Status}' libvisp-dev 2>/dev/null | grep -q "install ok installed"; then visp=(-DWVS_WITH_VISP=ON); fi
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "${visp[@]}" "$@"
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure -j"$jobs" --timeout 900

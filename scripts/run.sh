#!/usr/bin/env bash
# The main job: installs what the wvs program needs (scripts/setup.sh main: no ViSP, no test,
# sanitizer, MPI or Python packages), builds that one program and runs the paper's scenario.
# Extra arguments go to `wvs simulate`. The last line says where the output went.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
bash "$root/scripts/setup.sh" main
# A first configure finds only what the wvs program needs: the tests, benchmarks, proofs and the
# Python module are scripts/test.sh's, which reconfigures this same folder and reuses the objects
# built here (but for those whose code holds the arena's laws once ViSP is found: the program, io,
# verification, simulation, tuning). A folder already configured (by test.sh) is left as it is:
# only `wvs` is built.
source "$root/scripts/build-folder.sh"
wvs_new_folder "$build"
if ((${#new_folder[@]} > 0)); then
  cmake -S "$root" -B "$build" "${new_folder[@]}" -DCMAKE_BUILD_TYPE=Release -DWVS_BUILD_TESTS=OFF \
    -DWVS_BUILD_BENCHMARKS=OFF -DWVS_BUILD_PROOFS=OFF -DWVS_BUILD_PYTHON=OFF -DWVS_WITH_VISP=OFF > /dev/null
fi
cmake --build "$build" -j"$(nproc)" --target wvs
cd "$root"
"$build/analysis/wvs" simulate "$root/scenarios/paper-zoom.yaml" "$@"
# The folder `wvs simulate` wrote to: --out's, else wvs-output/<scenario name> (docs/simulate.md).
out="wvs-output/paper-zoom"
previous=""
for argument in "$@"; do
  if [[ "$previous" == --out ]]; then out="$argument"; fi
  if [[ "$argument" == --out=* ]]; then out="${argument#--out=}"; fi
  previous="$argument"
done
echo "run.sh: the plots, CSVs, metrics.json and report.md are in $(realpath "$out")"

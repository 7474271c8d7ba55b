#!/usr/bin/env bash
# Fuzzes the parsers of wvs with libFuzzer (clang-14): the `wvs step` JSON request, the scenario
# YAML and the `wvs tune` arguments, each for a bounded time under ASan + UBSan.
#   scripts/fuzz.sh [seconds-per-target] [build-dir] [targets]
#     (defaults: 60, build-fuzz/, "step scenario tune_arguments"; targets: a space-separated subset)
# The build folder is configured with clang-14 and -DWVS_FUZZ=ON if it is not already (.ci/run
# passes its sanitizer build). New corpus entries go to <build>/fuzz-corpus/<target>, never into the
# repository; a crash leaves its input in <build>/fuzz-findings/ and fails the script: copy it into
# tests/fuzz/regressions/<target>/ once fixed. Longer: scripts/fuzz.sh 3600. Each target mutates
# with its dictionary, tests/fuzz/<target>.dict (YAML and JSON syntax, the keys of the inputs).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
build="${2:-$root/build-fuzz}"
source "$root/scripts/build-folder.sh"
wvs_new_folder "$build" clang-14 clang++-14
if ((${#new_folder[@]} > 0)); then
  bash "$root/scripts/setup.sh" main tests sanitize
  cmake -S "$root" -B "$build" "${new_folder[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" -DWVS_SANITIZE=ON -DWVS_FUZZ=ON \
    -DWVS_BUILD_BENCHMARKS=OFF -DWVS_BUILD_PROOFS=OFF -DWVS_WITH_VISP=OFF -DWVS_BUILD_PYTHON=OFF > /dev/null
fi
read -r -a targets <<< "${3:-step scenario tune_arguments}"
cmake --build "$build" -j"$(nproc)" --target "${targets[@]/%/_fuzz}"
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
mkdir -p "$build/fuzz-findings"
for target in "${targets[@]}"; do
  corpus="$build/fuzz-corpus/$target"
  mkdir -p "$corpus"
  echo "== fuzz $target for $seconds s"
  # -timeout: an input that runs 10 s is a run that could never finish, a finding like a crash.
  rc=0
  "$build/tests/fuzz/${target}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -dict="$root/tests/fuzz/$target.dict" \
    -print_final_stats=1 -artifact_prefix="$build/fuzz-findings/$target-" \
    "$corpus" "$root/tests/fuzz/corpus/$target" "$root/tests/fuzz/regressions/$target" \
    > "$build/fuzz-$target.log" 2>&1 || rc=$?
  grep -E '^(#[0-9]+ +(INITED|DONE)|stat::number_of_executed_units|stat::peak_rss_mb|==[0-9]+==ERROR|SUMMARY|ParseDictionaryFile)' \
    "$build/fuzz-$target.log" || true
  if ((rc != 0)) || compgen -G "$build/fuzz-findings/$target-*" > /dev/null; then
    tail -n 40 "$build/fuzz-$target.log" >&2
    echo "fuzz $target: FINDING (exit $rc; inputs in $build/fuzz-findings/, log $build/fuzz-$target.log)" >&2
    exit 1
  fi
done
echo "fuzz: ${#targets[@]} targets, $seconds s each, no finding"

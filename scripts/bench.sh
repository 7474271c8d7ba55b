#!/usr/bin/env bash
# Times the control laws (benches/*_benchmark.cpp, Google Benchmark) and, when Debian's
# libvisp-dev is installed, ViSP's vpServo on the same inputs in the same program; writes the
# JSON of each program and a markdown table (ratios to vpServo, exponent of the cost in n).
#   scripts/bench.sh [out-dir]         (default: bench-results/; about 3 to 5 minutes on 2 cores)
# Environment: WVS_BENCH_BUILD (build folder, default build-bench/; only the benchmark programs are
# built; a new folder gets GCC 12, the compiler of docs/bench.md's figures, unless CC and CXX say
# otherwise, and the table names the compiler), WVS_BENCH_REPETITIONS (5),
# WVS_BENCH_MIN_TIME (seconds per repetition, 0.1), WVS_BENCH_FILTER (a --benchmark_filter regex).
# The repetitions of a program's benchmarks run interleaved in random order, so that a change in the
# machine's speed during the run (these machines are shared) moves every benchmark's median alike
# and the ratios between benchmarks of one program stay comparable.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$(mkdir -p "${1:-$root/bench-results}" && cd "${1:-$root/bench-results}" && pwd)"
build="${WVS_BENCH_BUILD:-$root/build-bench}"
repetitions="${WVS_BENCH_REPETITIONS:-5}"
min_time="${WVS_BENCH_MIN_TIME:-0.1}"
filter="${WVS_BENCH_FILTER:-.}"

source "$root/scripts/build-folder.sh"
wvs_new_folder "$build" gcc g++
wvs_visp_option
cmake -S "$root" -B "$build" "${new_folder[@]}" -DCMAKE_BUILD_TYPE=Release -DWVS_BUILD_BENCHMARKS=ON "${visp[@]}" > "$out/configure.log"
programs=()
for source in "$root"/benches/*_benchmark.cpp; do programs+=("$(basename "$source" .cpp)"); done
cmake --build "$build" -j"$(nproc)" --target "${programs[@]}" bench_table

compiler="$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")"
machine="$(lscpu | sed -n 's/^Model name: *//p' | head -n1), $(nproc) cores, $("$compiler" --version | head -n1)"
jsons=()
for program in "${programs[@]}"; do
  echo "== $program" >&2
  "$build/benches/$program" --benchmark_filter="$filter" --benchmark_min_time="$min_time" \
    --benchmark_repetitions="$repetitions" --benchmark_enable_random_interleaving=true \
    --benchmark_report_aggregates_only=true \
    --benchmark_out="$out/$program.json" --benchmark_out_format=json
  jsons+=("$out/$program.json")
done
"$build/benches/bench_table" --machine "$machine" "${jsons[@]}" > "$out/benchmarks.md"
echo "results: $out/benchmarks.md (JSON: ${jsons[*]})" >&2

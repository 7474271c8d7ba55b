#!/usr/bin/env bash
# The paper's robot question (Fig. 6 against Fig. 7) asked again with rendered images (docs/vision.md):
# scenarios/paper-robot-constant-L-rendered.yaml with its push scaled by AMP, lambda, the latency and
# the image noise varied; each setting one `wvs simulate --no-plots` of the given laws. Prints one
# line per setting and law: completed, peak position deviation (mm), final position error (mm),
# lost and re-acquired events.
# Usage: bash scripts/vision_search.sh [WVS] [LAWS]   (defaults: build/analysis/wvs, invariant,weighted-invariant)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
wvs="${1:-$root/build/analysis/wvs}"
laws="${2:-invariant,weighted-invariant}"
bash "$root/scripts/setup.sh" search > /dev/null  # jq, for the table
base="$root/scenarios/paper-robot-constant-L-rendered.yaml"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
printf "lambda latency amp noise law completed peak_mm final_mm lost reacquired\n"
for lambda in ${LAMBDAS:-1 2 4}; do
  for latency in ${LATENCIES:-2 4 6}; do
    for amp in ${AMPS:-1 1.5 2 2.5}; do
      for noise in ${NOISES:-0 4}; do
        name="l${lambda}-d${latency}-a${amp}-n${noise}"
        wy=$(python3 -c "print(-0.2 * $amp)"); wz=$(python3 -c "print(0.1 * $amp)")
        sed -e "s/^  lambda: 1.0/  lambda: $lambda/" -e "s/^  latency_frames: 2 .*/  latency_frames: $latency/" \
            -e "s/^    twist: \[0, 0, 0, 0, -0.2, 0.1\].*/    twist: [0, 0, 0, 0, $wy, $wz]/" \
            -e "s/^  image_noise: 4 .*/  image_noise: $noise/" -e "s/^  save_frames: true/  save_frames: false/" \
            "$base" > "$work/$name.yaml"
        "$wvs" simulate "$work/$name.yaml" --laws "$laws" --no-plots --quiet --out "$work/$name" > /dev/null
        jq -r --arg s "$lambda $latency $amp $noise" '.laws | to_entries[] | "\($s) \(.key) \(.value.completed) \(.value.peak_position_deviation * 1000 | . * 100 | round / 100) \(.value.final_position_error * 1000 | . * 100 | round / 100) \(.value.vision.lost_events) \(.value.vision.reacquired_events)"' \
          "$work/$name/metrics.json"
      done
    done
  done
done

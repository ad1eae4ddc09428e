#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The demo (README): part 1 renders the simulator's default walk and runs the whole aid on it (fast
# stereo engine -> ground -> obstacle map -> motors and speech), writing the annotated video (seed
# 001, Figure 5: reference image above the obstacle map, regions green/red, the centre distance),
# the per-frame JSON event log, the spoken messages as WAV files and the evaluation against the
# simulator's truth. Part 2 (a second): the stereo pipeline alone on the shipped Middlebury Teddy
# pair.
set -euo pipefail
build="${1:-build}"
out="${2:-out/demo}"
mkdir -p "$out"
rm -rf "$out/speech" && mkdir -p "$out/speech"

"$build/bin/glasses" sim evaluate --scenario sim/scenarios/default_walk.yaml --engine fast \
  --threads 1 --video "$out/walk.avi" --log "$out/walk-events.jsonl" --audio "wav:$out/speech" \
  --json "$out/walk-evaluation.json" | tee "$out/walk-evaluation.txt"
echo "demo: wrote $out/walk.avi (annotated video), $out/walk-events.jsonl (one JSON line per" \
  "frame), $out/speech/*.wav ($(ls "$out/speech" | wc -l) messages) and $out/walk-evaluation.{txt,json}"

data="tests/data/middlebury/teddy"
"$build/bin/glasses" stereo --left "$data/imL.png" --right "$data/imR.png" \
  --disparities 64 --engine fast --threads "$(nproc)" \
  --out "$out/teddy-disparity.png" --color "$out/teddy-color.png"
echo "demo: wrote $out/teddy-disparity.png (16-bit, value = 8 x disparity) and $out/teddy-color.png"

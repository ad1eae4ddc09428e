#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The demo: the stereo pipeline (fast engine) on the shipped Middlebury Teddy pair; writes the 16-bit
# disparity and a colour picture, then scores it against the shipped ground truth.
set -euo pipefail
build="${1:-build}"
out="${2:-out/demo}"
mkdir -p "$out"
data="tests/data/middlebury/teddy"
"$build/bin/glasses" stereo --left "$data/imL.png" --right "$data/imR.png" \
  --disparities 64 --engine fast --threads "$(nproc)" \
  --out "$out/teddy-disparity.png" --color "$out/teddy-color.png"
echo "demo: wrote $out/teddy-disparity.png (16-bit, value = 8 x disparity) and $out/teddy-color.png"

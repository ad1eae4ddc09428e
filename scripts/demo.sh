#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The demo (README): part 1 renders the simulator's default walk and runs the whole aid on it (fast
# stereo engine -> ground -> obstacle map -> motors and speech), writing the annotated video (seed
# 001, Figure 5: reference image above the obstacle map, regions green/red, the centre distance),
# the per-frame JSON event log, the spoken messages as WAV files and the evaluation against the
# simulator's truth. Part 2 (a second): the stereo pipeline alone on the shipped Middlebury Teddy
# pair.
# Before that, what the demo needs and nothing else: the packages of `scripts/deps.sh demo`, and
# the development `glasses` alone (no tests, benchmarks or Verilated RTL) in its own build folder.
set -euo pipefail
build="${1:-build/demo}"
out="${2:-out/demo}"
root="$(cd "$(dirname "$0")/.." && pwd)"
start=$(date +%s)
mkdir -p "$(dirname "$build")"
say() { echo "demo: $* ($(($(date +%s) - start)) s)"; }
# cpu = CPU seconds (user + sys) of this script's finished child processes so far, as bash's
# `times` counts them (called in this shell, never in $(...): a subshell's count starts at zero).
cpu_now() {
  times >"$build.times"
  cpu=$(awk 'NR == 2 { t = 0; for (i = 1; i <= 2; i++) { split($i, p, /[ms]/); t += p[1] * 60 + p[2] }
    printf "%.0f", t }' "$build.times")
  rm -f "$build.times"
}

say "checking the Debian packages the demo needs (scripts/deps.sh demo)"
bash "$root/scripts/deps.sh" demo
if [ ! -f "$build/CMakeCache.txt" ]; then
  # OpenCV: the demo tier installs the module -dev packages without libopencv-dev, which alone
  # has OpenCV's CMake configuration; cmake/cross/OpenCV describes the same targets over them.
  # The fast engine's kernels for this machine's best Highway target and SCALAR only.
  opencv=()
  dpkg-query -W -f='${db:Status-Status}' libopencv-dev 2>/dev/null | grep -qx installed ||
    opencv=(-DOpenCV_DIR="$root/cmake/cross/OpenCV")
  say "configuring the development build in $build (no tests, no RTL, Highway: this machine's best target and SCALAR)"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGLASSES_TESTS=OFF \
    -DGLASSES_RTL=OFF -DGLASSES_HWY_NATIVE_ONLY=ON "${opencv[@]}" >"$build.configure.log" 2>&1 ||
    { tail -20 "$build.configure.log"; echo "demo: configuring failed (log: $build.configure.log)" >&2; exit 1; }
fi
say "building the development program glasses with $(nproc) jobs (each step is shown)"
cpu_now
cpu_before=$cpu
# Ninja's progress, one line per step: "[12/140] compiling host/stereo/src/fast_kernels.cpp".
set +e
cmake --build "$build" -j "$(nproc)" --target glasses 2>&1 |
  sed -u -e 's#^\[\([0-9]*/[0-9]*\)\] Building C\(XX\)\{0,1\} object \(.*\)/CMakeFiles/[^/]*\.dir/\(.*\)\.o$#  [\1] compiling \3/\4#' \
    -e 's#^\[\([0-9]*/[0-9]*\)\] Linking CXX \(static library\|executable\) \(.*\)$#  [\1] linking \3#'
status=${PIPESTATUS[0]}
set -e
[ "$status" -eq 0 ] || { echo "demo: the build failed" >&2; exit 1; }
cpu_now
say "built $build/bin/glasses (CPU time of the build: $((cpu - cpu_before)) s); running the demo"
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
say "done"

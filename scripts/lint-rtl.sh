#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Lint of rtl/: verilator --lint-only -Wall (zero warnings; waivers with reasons in rtl/stereo.vlt)
# for each Verilated parameter set, then an iverilog -g2012 elaboration of stereo_top, then the
# yosys equivalence of every Verilator-only form (scripts/rtl_equiv.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rtl="$root/rtl"
files=(stereo_pkg.sv stereo_delay.sv stereo_rectify.sv stereo_min_tree.sv stereo_sgm_step.sv stereo_census.sv
       stereo_costs.sv stereo_aggregate.sv stereo_select.sv stereo_subpixel.sv stereo_median.sv
       stereo_output.sv stereo_top.sv)
srcs=()
for f in "${files[@]}"; do srcs+=("$rtl/$f"); done

status=0
for params in "-GD=32 -GCWIN=5 -GCHIN=5" "-GD=64 -GCWIN=9 -GCHIN=7" "-GD=128 -GCWIN=9 -GCHIN=7" \
              "-GD=64 -GCWIN=7 -GCHIN=7 -GMAX_W=752 -GMAX_H=480" "-GD=32 -GCWIN=5 -GCHIN=5 -GF=2" \
              "-GD=64 -GCWIN=9 -GCHIN=7 -GF=4" "-GD=128 -GCWIN=9 -GCHIN=7 -GF=8"; do
  echo "verilator --lint-only -Wall $params"
  # shellcheck disable=SC2086
  if ! verilator --lint-only -Wall -I"$rtl" --top-module stereo_top $params "$rtl/stereo.vlt" "${srcs[@]}"; then
    status=1
  fi
done

echo "iverilog -g2012 (elaboration)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if ! iverilog -g2012 -DSYNTHESIS -I"$rtl" -s stereo_top -o "$tmp/stereo_top.vvp" "${srcs[@]}"; then
  status=1
fi
# Verilator-only forms (`ifdef VERILATOR) equal the synthesised ones (yosys), and the check fails
# on a copy whose forms are changed by one bit.
if ! bash "$root/scripts/rtl_equiv.sh"; then status=1; fi
if ! bash "$root/scripts/rtl_equiv.sh" --self-test; then status=1; fi
if ! bash "$root/hw/glasses/lint.sh"; then status=1; fi
if [ "$status" -eq 0 ]; then echo "lint-rtl: clean"; else echo "lint-rtl: FAILED"; fi
exit "$status"

#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# scripts/synth_timing.py against a probe of Spartan-6 primitives whose logic levels are known
# (timing_probe.sv): the registered variant has 2 LUT levels, the unregistered one 3 (a MUXF7 and the
# CARRY4 chain beside them are not levels; the quasi-static cfg_q's 4-level cone counts only among
# "all" paths). Each expectation is checked on both variants, so a count that ignored the
# middle register (or counted carry cells as levels) fails.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$here/../.."
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail=0
for reg in 1 0; do
  yosys -q -p "read_verilog -lib +/xilinx/cells_sim.v; read_verilog -sv $here/timing_probe.sv;
               chparam -set REG_MID $reg timing_probe; hierarchy -top timing_probe; proc; flatten;
               opt_clean; write_json $work/p$reg.json" \
    > "$work/yosys$reg.log" 2>&1 || { cat "$work/yosys$reg.log"; exit 1; }
  python3 "$root/scripts/synth_timing.py" "$work/p$reg.json" --top timing_probe \
    --json "$work/t$reg.json" > "$work/out$reg.txt"
  cat "$work/out$reg.txt"
  levels=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['dynamic']['logic_levels'])" "$work/t$reg.json")
  want=$([ "$reg" = 1 ] && echo 2 || echo 3)
  if [ "$levels" != "$want" ]; then
    echo "FAIL: REG_MID=$reg: $levels logic levels, expected $want"; fail=1
  fi
done
# The two variants against each other: the unregistered AND is the slower path, the estimate's range
# is ordered, and the slowest path never has more LUTs than the deepest one.
python3 - "$work/t1.json" "$work/t0.json" <<'PY' || fail=1
import json, sys
t1, t0 = (json.load(open(p)) for p in sys.argv[1:3])
d1, d0 = t1["dynamic"], t0["dynamic"]
assert d0["critical_ns_high"] > d1["critical_ns_high"], "the unregistered variant must be slower"
assert d1["fmax_mhz_low"] <= d1["fmax_mhz_high"], "the routing range must order the estimate"
for t in (t1, t0):
    for r in (t["dynamic"], t["all"]):
        assert r["critical_luts"] <= r["logic_levels"], "the slowest path has more LUTs than the deepest"
# The static register's 3-level cone counts only among all paths.
assert t1["all"]["logic_levels"] == 4, f"all paths: {t1['all']['logic_levels']} levels, expected 4"
assert t1["all"]["critical_from"] == "cfg_q", t1["all"]["critical_from"]
PY
exit $fail

#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Spartan-6 resource estimate of rtl/stereo_top with yosys synth_xilinx -family xc6s, for the
# image sizes of the glasses. Writes build/synth/summary.json (one object per config: lut, ff,
# ramb16, ramb8, dsp, logic_levels, ...) and prints a table. Logs: build/synth/<config>.log.
# Usage: scripts/synth.sh [config ...]   configs: WxH_D<d>[_<window>][_F<f>], e.g. 640x480_D64_F4
#        SYNTH_SUMMARY_ONLY=1 scripts/synth.sh [config ...]   rebuild the summary from earlier runs
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rtl="$root/rtl"
out="${SYNTH_OUT:-$root/build/synth}"
source "$root/scripts/synth_config.sh"
mkdir -p "$out"
files="stereo_pkg.sv stereo_delay.sv stereo_rectify.sv stereo_min_tree.sv stereo_sgm_step.sv stereo_census.sv
       stereo_costs.sv stereo_aggregate.sv stereo_select.sv stereo_subpixel.sv stereo_median.sv
       stereo_output.sv stereo_top.sv"
srcs=""
for f in $files; do srcs="$srcs $rtl/$f"; done

configs=("$@")
if [ "${#configs[@]}" -eq 0 ]; then
  # The folded configurations the glasses can run (F = 2, 4), and 640x480 D64 unfolded to compare.
  configs=(320x240_D64_F4 640x480_D64_F2 640x480_D64_F4 752x480_D64_F4 320x240_D128_F4 640x480_D64)
fi

for cfg in "${configs[@]}"; do
  [ "${SYNTH_SUMMARY_ONLY:-0}" = 1 ] && break
  synth_parse_config synth.sh "$cfg"   # w h d win cw ch fold rr (scripts/synth_config.sh)
  log="$out/$cfg.log"
  echo "synth $cfg (MAX_W=$w MAX_H=$h D=$d window $win F=$fold RROWS=$rr) -> $log"
  start=$(date +%s)
  if ! yosys -l "$log" -q -p "
      read_verilog -sv -DSYNTHESIS -I$rtl $srcs;
      chparam -set MAX_W $w -set MAX_H $h -set D $d -set CWIN $cw -set CHIN $ch -set RROWS $rr -set MIN_GS 4 -set F $fold stereo_top;
      synth_xilinx -family xc6s -top stereo_top -flatten;
      tee -o $out/$cfg.stat stat;
      tee -o $out/$cfg.ltp ltp t:FD* t:RAMB* t:SRL* t:DSP* t:BUFG t:IBUF t:OBUF %u %u %u %u %u %u %n;
      write_json $out/$cfg.json" \
      > /dev/null; then
    echo "  yosys failed (see $log)"
  fi
  # Logic levels (LUTs per register-to-register path) and the estimated clock:
  # scripts/synth_timing.py, rtl/README.md "Clock and rate table".
  if [ -f "$out/$cfg.json" ]; then
    python3 "$root/scripts/synth_timing.py" "$out/$cfg.json" --json "$out/$cfg.timing.json" | sed 's/^/  /' || true
    gzip -f "$out/$cfg.json"
  fi
  echo "  $(( $(date +%s) - start )) s"
  echo "$(( $(date +%s) - start ))" > "$out/$cfg.seconds"
done

python3 - "$out" "${configs[@]}" <<'PY'
import json, os, re, sys
out, cfgs = sys.argv[1], sys.argv[2:]
summary_path = os.path.join(out, "summary.json")
summary = {}
if os.path.exists(summary_path):
    try:
        summary = {c["config"]: c for c in json.load(open(summary_path))}
    except Exception:
        summary = {}
device = {"lut": 46648, "ff": 93296, "ramb16": 172, "dsp": 132}
for cfg in cfgs:
    stat_p, ltp_p = os.path.join(out, cfg + ".stat"), os.path.join(out, cfg + ".ltp")
    if not os.path.exists(stat_p):
        summary[cfg] = {"config": cfg, "error": "synthesis did not finish"}
        continue
    cells = {}
    for line in open(stat_p):
        m = re.match(r"\s+(\S+)\s+(\d+)\s*$", line)
        if m:
            cells[m.group(1)] = cells.get(m.group(1), 0) + int(m.group(2))
    lut = sum(v for k, v in cells.items() if re.fullmatch(r"LUT\d", k))
    srl = sum(v for k, v in cells.items() if k.startswith("SRL"))
    ff = sum(v for k, v in cells.items() if k.startswith("FD"))
    r16, r8 = cells.get("RAMB16BWER", 0), cells.get("RAMB8BWER", 0)
    dsp = cells.get("DSP48A1", 0)
    ltp_steps = None
    if os.path.exists(ltp_p):
        m = re.search(r"length=(\d+)", open(ltp_p).read())
        ltp_steps = int(m.group(1)) if m else None
    timing = {}
    tp = os.path.join(out, cfg + ".timing.json")
    if os.path.exists(tp):
        timing = json.load(open(tp))
    levels = timing.get("logic_levels")
    secs = None
    sp = os.path.join(out, cfg + ".seconds")
    if os.path.exists(sp):
        secs = int(open(sp).read().strip())
    ram16_eq = r16 + r8 / 2
    summary[cfg] = {"config": cfg, "lut": lut + srl, "lut_logic": lut, "srl": srl, "ff": ff,
                    "ramb16": r16, "ramb8": r8, "dsp": dsp, "carry4": cells.get("CARRY4", 0),
                    "logic_levels": levels, "ltp_steps": ltp_steps,
                    "critical_ns": [timing.get("critical_ns_low"), timing.get("critical_ns_high")],
                    "fmax_mhz": [timing.get("fmax_mhz_low"), timing.get("fmax_mhz_high")],
                    "seconds": secs,
                    "lut_pct": round(100.0 * (lut + srl) / device["lut"], 1),
                    "bram_pct": round(100.0 * ram16_eq / device["ramb16"], 1),
                    "fits_xc6slx75": (lut + srl) <= device["lut"] and ff <= device["ff"]
                                     and ram16_eq <= device["ramb16"] and dsp <= device["dsp"]}
rows = sorted(summary.values(), key=lambda c: c["config"])
json.dump(rows, open(summary_path, "w"), indent=2)
print("%-16s %7s %6s %7s %6s %7s %5s %4s %6s %4s %11s %6s %5s" % ("config", "LUT", "LUT%", "FF",
      "RAMB16", "RAMB8", "BRAM%", "DSP", "levels", "ltp", "est. MHz", "fits", "s"))
for c in rows:
    if "error" in c:
        print("%-16s %s" % (c["config"], c["error"]))
        continue
    fm = c.get("fmax_mhz") or [None, None]
    mhz = "%s-%s" % (fm[0], fm[1]) if fm[0] is not None else "-"
    print("%-16s %7d %6.1f %7d %6d %7d %5.1f %4d %6s %4s %11s %6s %5s" % (c["config"], c["lut"],
          c["lut_pct"], c["ff"], c["ramb16"], c["ramb8"], c["bram_pct"], c["dsp"],
          c.get("logic_levels"), c.get("ltp_steps"), mhz, "yes" if c["fits_xc6slx75"] else "NO",
          c["seconds"]))
print("written:", summary_path)
PY
# Which sensor modes each configuration sustains at its estimated clock (rtl/README.md, "Clock and
# rate table").
python3 "$root/scripts/rate_table.py" "$out/summary.json" | tee "$out/rate_table.md"

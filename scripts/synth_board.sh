#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Spartan-6 resource estimate of the glasses board (hw/glasses/top/glasses_board_top.sv: the
# board logic of hw/glasses/rtl around rtl/stereo_top) with yosys synth_xilinx -family xc6s, the
# approach of scripts/synth.sh. Writes build/synth-board/summary.json (one object per config: lut,
# ff, ramb16, ramb8, dsp, logic_levels, seconds, ...) and prints a table. Logs:
# build/synth-board/<config>.log.
# Usage: scripts/synth_board.sh [config ...]   configs: WxH_D<d>[_<window>][_F<f>], e.g. 752x480_D64_F2,
#                                              or a board module alone: module:<name>
#        SYNTH_SUMMARY_ONLY=1 scripts/synth_board.sh [config ...]   rebuild the summary only
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rtl="$root/rtl"
brd="$root/hw/glasses/rtl"
top_dir="$root/hw/glasses/top"
out="${SYNTH_OUT:-$root/build/synth-board}"
source "$root/scripts/synth_config.sh"
mkdir -p "$out"
stereo_files="stereo_pkg.sv stereo_delay.sv stereo_rectify.sv stereo_min_tree.sv stereo_sgm_step.sv
              stereo_census.sv stereo_costs.sv stereo_aggregate.sv stereo_select.sv stereo_subpixel.sv
              stereo_median.sv stereo_output.sv stereo_top.sv"
board_files="glasses_sync.sv glasses_reset_sync.sv glasses_clocks.sv glasses_cdc_fifo.sv glasses_fifo_sync.sv
             glasses_sensor_rx.sv glasses_pair_align.sv glasses_sensor_trigger.sv glasses_i2c_master.sv
             glasses_sensor_init.sv glasses_i2c_slave.sv glasses_regs.sv glasses_framer.sv
             glasses_fx2_writer.sv glasses_flash_spi.sv glasses_flash_ctrl.sv glasses_icap_seq.sv
             glasses_icap_if.sv glasses_flash.sv glasses_board.sv"
srcs=""
for f in $stereo_files; do srcs="$srcs $rtl/$f"; done
for f in $board_files; do srcs="$srcs $brd/$f"; done
srcs="$srcs $top_dir/glasses_board_top.sv"

configs=("$@")
if [ "${#configs[@]}" -eq 0 ]; then
  # F = 2 at the native size: the unfolded 752x480 D64 pipeline does not fit the XC6SLX75.
  configs=(320x240_D64 752x480_D64_F2)
fi

for cfg in "${configs[@]}"; do
  [ "${SYNTH_SUMMARY_ONLY:-0}" = 1 ] && break
  log="$out/$cfg.log"
  if [[ "$cfg" == module:* ]]; then
    top="${cfg#module:}"
    chparam=""
    echo "synth $cfg -> $log"
  else
    top=glasses_board_top
    synth_parse_config synth_board.sh "$cfg"   # w h d win cw ch fold rr (scripts/synth_config.sh)
    chparam="chparam -set MAX_W $w -set MAX_H $h -set D $d -set CWIN $cw -set CHIN $ch -set RROWS $rr -set F $fold $top;"
    echo "synth $cfg (MAX_W=$w MAX_H=$h D=$d window $win RROWS=$rr F=$fold) -> $log"
  fi
  start=$(date +%s)
  if ! yosys -l "$log" -q -p "
      read_verilog -sv -DSYNTHESIS -I$rtl -I$brd $srcs;
      $chparam
      synth_xilinx -family xc6s -top $top -flatten;
      tee -o $out/$cfg.stat stat;
      tee -o $out/$cfg.ltp ltp t:FD* t:RAMB* t:SRL* t:DSP* t:BUFG t:IBUF t:OBUF t:IOBUF t:PLL* t:DCM* t:ODDR* %u %u %u %u %u %u %u %u %u %u %n" \
      > /dev/null; then
    echo "  yosys failed (see $log)"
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
    lutram = sum(v for k, v in cells.items() if k.startswith("RAM") and not k.startswith("RAMB"))
    srl = sum(v for k, v in cells.items() if k.startswith("SRL"))
    ff = sum(v for k, v in cells.items() if k.startswith("FD"))
    r16, r8 = cells.get("RAMB16BWER", 0), cells.get("RAMB8BWER", 0)
    dsp = cells.get("DSP48A1", 0)
    levels = None
    if os.path.exists(ltp_p):
        m = re.search(r"length=(\d+)", open(ltp_p).read())
        levels = int(m.group(1)) if m else None
    secs = None
    sp = os.path.join(out, cfg + ".seconds")
    if os.path.exists(sp):
        secs = int(open(sp).read().strip())
    ram16_eq = r16 + r8 / 2
    summary[cfg] = {"config": cfg, "lut": lut + srl + lutram, "lut_logic": lut, "srl": srl,
                    "lutram": lutram, "ff": ff, "ramb16": r16, "ramb8": r8, "dsp": dsp,
                    "carry4": cells.get("CARRY4", 0), "logic_levels": levels, "seconds": secs,
                    "lut_pct": round(100.0 * (lut + srl + lutram) / device["lut"], 1),
                    "bram_pct": round(100.0 * ram16_eq / device["ramb16"], 1),
                    "fits_xc6slx75": (lut + srl + lutram) <= device["lut"] and ff <= device["ff"]
                                     and ram16_eq <= device["ramb16"] and dsp <= device["dsp"]}
rows = sorted(summary.values(), key=lambda c: c["config"])
json.dump(rows, open(summary_path, "w"), indent=2)
print("%-24s %7s %6s %7s %6s %7s %5s %4s %6s %6s %5s" % ("config", "LUT", "LUT%", "FF", "RAMB16",
      "RAMB8", "BRAM%", "DSP", "levels", "fits", "s"))
for c in rows:
    if "error" in c:
        print("%-24s %s" % (c["config"], c["error"]))
        continue
    print("%-24s %7d %6.1f %7d %6d %7d %5.1f %4d %6s %6s %5s" % (c["config"], c["lut"], c["lut_pct"],
          c["ff"], c["ramb16"], c["ramb8"], c["bram_pct"], c["dsp"], c["logic_levels"],
          "yes" if c["fits_xc6slx75"] else "NO", c["seconds"]))
print("written:", summary_path)
PY

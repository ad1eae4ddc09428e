#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Resources of each stage of rtl/stereo_top against the folding factor F (issue 14 item 1: the
# lanes must really be D/F). Synthesises stereo_top with yosys synth_xilinx -family xc6s WITHOUT
# -flatten, so that every stage instance keeps its own module, and sums each stage's cells with
# those of the modules inside it (min trees, SGM steps, delays).
# Usage: scripts/synth_stages.sh [WxH_D<d>[_<cw>x<ch>]] [F ...]   default: 640x480_D64 1 2 4
#        SYNTH_SUMMARY_ONLY=1 scripts/synth_stages.sh ...   the table from earlier runs
# Writes build/synth-stages/<config>_F<f>.stat and prints a markdown table (also in
# build/synth-stages/<config>.md). Hierarchical synthesis does not optimise across module
# boundaries, so its totals are a little above the flattened ones of scripts/synth.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
rtl="$root/rtl"
out="${SYNTH_OUT:-$root/build/synth-stages}"
mkdir -p "$out"
cfg="${1:-640x480_D64}"
shift || true
folds=("$@")
[ "${#folds[@]}" -eq 0 ] && folds=(1 2 4)

source "$root/scripts/synth_config.sh"
synth_parse_config synth_stages.sh "$cfg"   # w h d win cw ch rr (F comes from the arguments)
files="stereo_pkg.sv stereo_delay.sv stereo_rectify.sv stereo_min_tree.sv stereo_sgm_step.sv stereo_census.sv
       stereo_costs.sv stereo_aggregate.sv stereo_select.sv stereo_subpixel.sv stereo_median.sv
       stereo_output.sv stereo_top.sv"
srcs=""
for f in $files; do srcs="$srcs $rtl/$f"; done

for f in "${folds[@]}"; do
  [ "${SYNTH_SUMMARY_ONLY:-0}" = 1 ] && break
  if [ "$d" -lt "$f" ] || [ $((d % f)) -ne 0 ]; then
    echo "synth_stages.sh: F=$f does not divide D=$d" >&2; exit 2
  fi
  stat="$out/${cfg}_F$f.stat"
  echo "synth ${cfg} F=$f (hierarchical) -> $out/${cfg}_F$f.log"
  start=$(date +%s)
  yosys -l "$out/${cfg}_F$f.log" -q -p "
      read_verilog -sv -DSYNTHESIS -I$rtl $srcs;
      chparam -set MAX_W $w -set MAX_H $h -set D $d -set CWIN $cw -set CHIN $ch -set RROWS $rr -set MIN_GS 4 -set F $f stereo_top;
      synth_xilinx -family xc6s -top stereo_top;
      tee -o $stat stat" > /dev/null || { echo "  yosys failed (see $out/${cfg}_F$f.log)" >&2; exit 1; }
  echo "  $(( $(date +%s) - start )) s"
done

python3 - "$out" "$cfg" "$d" "${folds[@]}" <<'PY'
import os, re, sys
out, cfg, d, folds = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]

def parse(path):
    """Module name -> {cell type: count} from yosys' `stat` text of a hierarchical design."""
    mods, cur, in_cells = {}, None, False
    for line in open(path):
        m = re.match(r"^=== (\S+) ===", line)
        if m:
            cur, in_cells = m.group(1), False
            mods[cur] = {}
            continue
        if cur is None:
            continue
        if "Number of cells:" in line:
            in_cells = True
            continue
        if line.startswith("=== design hierarchy"):
            cur = None
            continue
        m = re.match(r"^\s{5,}(\S+)\s+(\d+)\s*$", line)
        if in_cells and m:
            mods[cur][m.group(1)] = int(m.group(2))
        elif in_cells and line.strip() == "":
            in_cells = False
    return mods

KINDS = {"LUT": lambda k: re.fullmatch(r"LUT\d", k) or k.startswith("SRL"),
         "FF": lambda k: k.startswith("FD"), "CARRY4": lambda k: k == "CARRY4",
         "RAMB16": lambda k: k == "RAMB16BWER", "RAMB8": lambda k: k == "RAMB8BWER",
         "DSP": lambda k: k == "DSP48A1"}

def totals(mods, name, memo):
    """Cells of module `name` including every module instantiated inside it."""
    if name in memo:
        return memo[name]
    t = {k: 0 for k in KINDS}
    for cell, n in mods.get(name, {}).items():
        if cell in mods:
            sub = totals(mods, cell, memo)
            for k in t:
                t[k] += n * sub[k]
        else:
            for k, pred in KINDS.items():
                if pred(cell):
                    t[k] += n
    memo[name] = t
    return t

def stage_of(module):
    """stereo_top's stage modules: yosys names them $paramod$<hash>\\stereo_<stage> or stereo_<stage>."""
    m = re.search(r"(?:^|\\)stereo_([a-z_]+)", module)
    return m.group(1) if m else module

rows, order = {}, []
tot = {}
for f in folds:
    mods = parse(os.path.join(out, "%s_F%s.stat" % (cfg, f)))
    top = next(n for n in mods if n.endswith("stereo_top"))
    memo = {}
    tot[f] = totals(mods, top, memo)
    own_top = {k: 0 for k in KINDS}
    for cell, n in mods[top].items():
        if cell in mods:
            st = stage_of(cell)
            if st not in order:
                order.append(st)
            r = rows.setdefault(st, {}).setdefault(f, {k: 0 for k in KINDS})
            for k, v in totals(mods, cell, memo).items():
                r[k] += n * v
            # The lanes inside a stage: its SGM steps and minimum trees, as rows of their own.
            for sub, m in mods[cell].items():
                if sub in mods and stage_of(sub) in ("sgm_step", "min_tree"):
                    key = "%s: %s" % (st, stage_of(sub))
                    if key not in order:
                        order.append(key)
                    r2 = rows.setdefault(key, {}).setdefault(f, {k: 0 for k in KINDS})
                    for k, v in totals(mods, sub, memo).items():
                        r2[k] += n * m * v
        else:
            for k, pred in KINDS.items():
                if pred(cell):
                    own_top[k] += n
    rows.setdefault("top (glue, registers)", {})[f] = own_top
if "top (glue, registers)" not in order:
    order.append("top (glue, registers)")

lines = ["Per stage of stereo_top, %s (D = %d), yosys 0.23 synth_xilinx -family xc6s without "
         "-flatten (`scripts/synth_stages.sh %s %s`); LUT includes SRL, L = D/F lanes." %
         (cfg, d, cfg, " ".join(folds)), ""]
hdr = "| stage | " + " | ".join("F=%s (L=%d) LUT / FF / CARRY4 / RAMB16+RAMB8" % (f, d // int(f)) for f in folds) + " |"
lines += [hdr, "|---|" + "---|" * len(folds)]
for st in order + ["total"]:
    cells = []
    for f in folds:
        r = tot[f] if st == "total" else rows.get(st, {}).get(f)
        cells.append("-" if r is None else "%d / %d / %d / %d+%d" % (r["LUT"], r["FF"], r["CARRY4"], r["RAMB16"], r["RAMB8"]))
    lines.append("| %s | %s |" % (st if st != "total" else "**total**", " | ".join(cells)))
text = "\n".join(lines) + "\n"
open(os.path.join(out, cfg + ".md"), "w").write(text)
print(text)
PY

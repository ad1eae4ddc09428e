#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Clock and rate table (rtl/README.md, "Clock and rate table"): which sensor modes each
synthesised configuration sustains, from the estimated clock of scripts/synth_timing.py.

For a configuration WxH_D<d>[_<window>][_F<f>] and a sensor mode (width, height, frames/s):
- the sensors (MT9V034 pair, PIXCLK = SYSCLK = 26.667 MHz on the board) send a row of W pixels in
  W pixel clocks and then blank for HB clocks; the sensor FIFOs (1,024 beats, more than a row)
  carry a row into the next blanking, so the pipeline must take on average
  r_row = W * PIXCLK / (W + HB) pixels per second;
- after a frame's last pixel stereo_top flushes LAT steps (in_ready low), which the vertical
  blanking must cover: r_flush = LAT / T_vblank, LAT = (RY + 1 + K) * W + RX + D + 15 + ceil(6/F)
  steps (rtl/README.md, "Latency"), K the rectification lag of the mode's calibration;
- a step takes F clocks, so the pipeline clock must be at least F * max(r_row, r_flush).
Two sensor timings per mode: "fast rows" (HB = 94, the sensor's default, what 60 frames/s needs)
and "spread rows" (HB as large as the frame period allows with the vertical blanking the flush
needs, capped at the register's 1023): the second is the lowest clock any sensor timing allows.

Usage: rate_table.py SUMMARY.json
"""
import json
import math
import sys

PIXCLK_HZ = 26.667e6
HB_DEFAULT = 94
HB_MAX = 1023
# Sensor modes the glasses use: (name, width, height, frames/s, rectification lag K of the shipped
# calibration for that size: glasses-752x480 19, glasses-320x240 9; 640x480 assumed as 752x480).
MODES = [("320x240 @ 30", 320, 240, 30, 9), ("640x480 @ 30", 640, 480, 30, 19),
         ("752x480 @ 30", 752, 480, 30, 19), ("752x480 @ 60", 752, 480, 60, 19)]


def parse(cfg):
    parts = cfg.split("_")
    w, h = (int(x) for x in parts[0].split("x"))
    d, cw, ch, fold = None, 9, 7, 1
    for p in parts[1:]:
        if p.startswith("D"):
            d = int(p[1:])
        elif p.startswith("F"):
            fold = int(p[1:])
        elif "x" in p:
            cw, ch = (int(x) for x in p.split("x"))
    return w, h, d, cw, ch, fold


def lat_steps(w, d, cw, ch, fold, k):
    ry, rx = ch // 2, cw // 2
    return (ry + 1 + k) * w + rx + d + 15 + math.ceil(6 / fold)


def required_hz(mode, d, cw, ch, fold):
    _, w, h, fps, k = mode
    frame_s = 1.0 / fps
    lat = lat_steps(w, d, cw, ch, fold, k)
    out = {}
    for timing in ("fast", "spread"):
        if timing == "fast":
            hb = HB_DEFAULT
        else:
            # The largest HB whose rows still leave the vertical blanking the flush needs at the
            # clock this HB requires; found by search (monotone in HB).
            hb = HB_DEFAULT
            for cand in range(HB_MAX, HB_DEFAULT - 1, -1):
                row_s = (w + cand) / PIXCLK_HZ
                vblank = frame_s - h * row_s
                if vblank <= 0:
                    continue
                r_row = w / row_s
                if lat / vblank <= r_row:  # the flush is not the limit
                    hb = cand
                    break
        row_s = (w + hb) / PIXCLK_HZ
        vblank = frame_s - h * row_s
        if vblank <= 0:
            out[timing] = None  # the sensor cannot send this mode at this rate
            continue
        r = max(w / row_s, lat / vblank)
        out[timing] = (fold * r, hb)
    return out


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: rate_table.py SUMMARY.json")
    try:
        rows = json.load(open(sys.argv[1]))
    except (OSError, ValueError) as e:
        sys.exit(f"rate_table: cannot read {sys.argv[1]}: {e}")
    print("| config | est. clock MHz (routing 0.80 / 0.35 ns) | LUT % | BRAM % | levels | "
          + " | ".join(f"{m[0]}: needs MHz (fast / spread rows)" for m in MODES) + " |")
    print("|---|---|---|---|---|" + "---|" * len(MODES))
    for c in rows:
        if "error" in c or not c.get("fmax_mhz") or c["fmax_mhz"][0] is None:
            continue
        w, h, d, cw, ch, fold = parse(c["config"])
        lo, hi = c["fmax_mhz"]
        cells = []
        for mode in MODES:
            if mode[1] > w or mode[2] > h:
                cells.append("- (larger than MAX_W x MAX_H)")
                continue
            req = required_hz(mode, d, cw, ch, fold)
            fast, spread = req["fast"], req["spread"]
            best = min(x[0] for x in (fast, spread) if x is not None) / 1e6
            verdict = "meets" if best <= lo else ("maybe" if best <= hi else "NO")
            cells.append(f"{fast[0] / 1e6:.1f} / {spread[0] / 1e6:.1f}: **{verdict}**"
                         if fast and spread else "sensor cannot")
        print(f"| {c['config']} | {lo}-{hi} | {c['lut_pct']} | {c['bram_pct']} | "
              f"{c.get('logic_levels')} | " + " | ".join(cells) + " |")
    print("\nmeets: the required clock is at most the estimate with 0.80 ns routing per connection; "
          "maybe: only with 0.35 ns; NO: above both.")


if __name__ == "__main__":
    main()

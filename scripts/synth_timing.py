#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Logic levels and an estimated clock of a yosys-mapped Spartan-6 netlist (rtl/README.md, "Clock
and rate table").

Reads the JSON netlist that scripts/synth.sh writes after `synth_xilinx -family xc6s -flatten`
(`write_json`) and finds, over every path from a timing start point to an end point:

- the **logic levels**: the largest number of LUTs (and distributed-RAM reads, which are LUTs) on
  one path. Carry cells (CARRY4) and wide multiplexers (MUXF7/MUXF8) are not levels: they are
  counted separately, and they and everything else enter the delay below;
- the **delay** of the slowest path under a delay model with an assumed routing delay per
  connection, at the low and the high end of the assumed range, and the clock it allows.

Start points: flip-flop outputs, block RAM outputs (clock to out with or without the output
register, read from the cell's DOA_REG/DOB_REG), SRL outputs, DSP48A1 outputs (registered or not),
top-level inputs. End points: every input of a flip-flop, block RAM, SRL or DSP48A1 (with its
setup), top-level outputs. Combinational cells: LUT1..LUT6, MUXF7, MUXF8, CARRY4, distributed
RAM reads, INV, and DSP48A1 paths through unregistered stages.

The delay model (ns, Spartan-6 speed grade -2; DELAYS below) is an estimate, not a timing
analysis: no placement exists, so every connection that is not dedicated (LUT to MUXF7, MUXF7 to
MUXF8, LUT to the CARRY4 of its slice, CARRY4 to CARRY4) costs an assumed routing delay.

Quasi-static start points (--static REGEX, default the configuration registers `cfg_q` of
stereo_top): registers that change only at a frame start and are then constant for the whole
frame. Paths from them are a multicycle path in a real timing constraint (the design must not use
their value in the clocks right after a change: stereo_top latches cfg_q at the start step and the
first pixel reaches the stages later); the result gives the levels and delay with and without them.

Usage: synth_timing.py NETLIST.json [--top stereo_top] [--json OUT] [--static REGEX]
"""
import argparse
import json
import re
import sys

# Cell delays, ns, speed grade -2. Assumptions, with where to check them: Xilinx DS162 "Spartan-6
# FPGA Data Sheet: DC and Switching Characteristics", tables "CLB Switching Characteristics"
# (TILO, TCKO, TAS/TDICK, carry TOPCY/TBYP/TCINO, wide mux TIF7/TIF8), "Block RAM Switching
# Characteristics" (TRCKO_DO with and without the output register, TRCCK_ADDR/TRDCK_DI setup) and
# "DSP48A1 Switching Characteristics". DS162 was not reachable from the machine this was written
# on: the values are the order of magnitude of those tables, rounded up, and the routing range
# below dominates the estimate anyway.
DELAYS = {
    "ff_clk_to_q": 0.45,  # TCKO
    "ff_setup": 0.35,  # TDICK / TAS after the last LUT's TILO
    "lut": 0.26,  # TILO, any input to O5/O6
    "muxf": 0.30,  # TIF7 / TIF8 (LUT output or select to the wide-mux output)
    "carry_in_to_co": 0.09,  # TBYP, CIN to COUT per CARRY4
    "carry_in_to_o": 0.30,  # TCINO, CIN to the sum outputs
    "carry_s_to_co": 0.40,  # TOPCY, S/DI to COUT
    "carry_s_to_o": 0.40,  # S/DI to the sum outputs
    "bram_clk_to_do": 2.10,  # TRCKO_DO, no output register
    "bram_clk_to_do_reg": 0.70,  # TRCKO_DO_REG, output register used
    "bram_setup": 0.40,  # TRCCK_ADDR / TRDCK_DI / TRCCK_WE
    "srl_clk_to_q": 1.20,  # SRL16/SRLC32 clock to out
    "srl_setup": 0.40,
    "dram_read": 0.30,  # distributed RAM address to output (LUT-RAM)
    "dsp_clk_to_p": 0.70,  # PREG used
    "dsp_m_to_p": 2.00,  # MREG used, PREG not: through the post-adder
    "dsp_comb": 4.50,  # A/B to P with no register
    "dsp_setup": 0.50,
}
# Routing delay per general-interconnect connection: an assumed range (no placement). Spartan-6
# local routes are a few hundred ps; congested or long routes in a full device approach a
# nanosecond.
ROUTING_NS = (0.35, 0.80)

LUTS = {"LUT1", "LUT2", "LUT3", "LUT4", "LUT5", "LUT6", "LUT6_2"}
MUXF = {"MUXF7", "MUXF8"}
DRAM_PREFIX = ("RAM16X", "RAM32X", "RAM64X", "RAM128X", "RAM256X", "RAM32M", "RAM64M")
FF_PREFIX = ("FD", "LD")
BRAM = {"RAMB16BWER", "RAMB8BWER"}
SRL = {"SRL16", "SRL16E", "SRLC16E", "SRLC32E"}
CLOCK_PORTS = {"C", "CLK", "CLKA", "CLKB", "CLKAWRCLK", "CLKBRDCLK", "WCLK"}


def bitlist(v):
    return v if isinstance(v, list) else [v]


def param_int(cell, name, default=0):
    v = cell.get("parameters", {}).get(name)
    if v is None:
        return default
    try:
        return int(str(v), 2) if set(str(v)) <= {"0", "1"} else int(v)
    except ValueError:
        return default


def classify(cell):
    t = cell["type"]
    if t in LUTS:
        return "lut"
    if t in MUXF:
        return "muxf"
    if t == "CARRY4":
        return "carry"
    if t.startswith(DRAM_PREFIX):
        return "dram"
    if t in BRAM:
        return "bram"
    if t in SRL:
        return "srl"
    if t.startswith(FF_PREFIX):
        return "ff"
    if t == "DSP48A1":
        return "dsp"
    if t in ("INV", "BUF"):
        return "inv"
    if t in ("IBUF", "OBUF", "BUFG", "IBUFG", "OBUFT", "IOBUF"):
        return "io"
    return "other"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("netlist")
    ap.add_argument("--top", default="stereo_top")
    ap.add_argument("--json", help="write the result as JSON to this file")
    ap.add_argument("--static", default=r"^cfg_q$",
                    help="regex of quasi-static start-point nets (default: ^cfg_q$); '' for none")
    args = ap.parse_args()
    static_re = re.compile(args.static) if args.static else None
    try:
        modules = json.load(open(args.netlist))["modules"]
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"synth_timing: cannot read netlist {args.netlist}: {e}")
    if args.top not in modules:
        sys.exit(f"synth_timing: no module {args.top} in {args.netlist}")
    mod = modules[args.top]
    cells = mod["cells"]

    names = {}
    static_bits = set()
    for name, nn in mod.get("netnames", {}).items():
        for b in bitlist(nn["bits"]):
            if isinstance(b, int) and static_re is not None and static_re.search(name):
                static_bits.add(b)
            if isinstance(b, int):
                old = names.get(b)
                if old is None or (old.startswith("$") and not name.startswith("$")) or (
                        not name.startswith("$") and len(name) < len(old)):
                    names[b] = name

    driver = {}  # bit -> (cell name, port)
    for cname, c in cells.items():
        for port, d in c["port_directions"].items():
            if d == "output":
                for b in bitlist(c["connections"].get(port, [])):
                    if isinstance(b, int):
                        driver[b] = (cname, port)
    kind = {cname: classify(c) for cname, c in cells.items()}
    # IBUF outputs are top-level inputs: start points at time 0 (registered outside).

    def start_delay(cname, port):
        c, k = cells[cname], kind[cname]
        if k == "ff":
            return DELAYS["ff_clk_to_q"]
        if k == "bram":
            reg = param_int(c, "DOA_REG") if port.endswith("A") or "DOA" in port else param_int(
                c, "DOB_REG")
            return DELAYS["bram_clk_to_do_reg"] if reg else DELAYS["bram_clk_to_do"]
        if k == "srl":
            return DELAYS["srl_clk_to_q"]
        if k == "dsp":
            if param_int(c, "PREG"):
                return DELAYS["dsp_clk_to_p"]
            if param_int(c, "MREG"):
                return DELAYS["dsp_m_to_p"]
            return None  # combinational through the DSP: handled as a cell
        if k in ("io", "other"):
            return 0.0
        return None

    def dedicated(src_cell, src_port, dst_cell, dst_port):
        sk, dk = kind[src_cell], kind[dst_cell]
        if sk == "lut" and dk == "muxf" and dst_port in ("I0", "I1"):
            return True
        if sk == "muxf" and dk == "muxf" and dst_port in ("I0", "I1"):
            return True
        if sk == "lut" and dk == "carry" and (dst_port.startswith("S") or dst_port.startswith("DI")):
            return True
        if sk == "carry" and dk == "carry" and src_port == "CO" and dst_port == "CI":
            return True
        return False

    def cell_delay(cname, in_port, out_port):
        k = kind[cname]
        if k in ("lut", "dram"):
            return DELAYS["lut"] if k == "lut" else DELAYS["dram_read"]
        if k == "muxf":
            return DELAYS["muxf"]
        if k == "inv":
            return 0.0
        if k == "carry":
            from_ci = in_port in ("CI", "CYINIT")
            if out_port == "CO":
                return DELAYS["carry_in_to_co"] if from_ci else DELAYS["carry_s_to_co"]
            return DELAYS["carry_in_to_o"] if from_ci else DELAYS["carry_s_to_o"]
        if k == "dsp":
            return DELAYS["dsp_comb"]
        return 0.0

    # For a DRAM the combinational inputs are the read addresses only (writes are clocked).
    def comb_inputs(cname):
        c, k = cells[cname], kind[cname]
        for port, d in c["port_directions"].items():
            if d != "input" or port in CLOCK_PORTS:
                continue
            if k == "dram" and (port.startswith(("D", "WE", "WCLK")) and not port.startswith("DPRA")):
                continue
            yield port

    result = {"routing_ns": list(ROUTING_NS), "delays_ns": DELAYS, "static": args.static}
    for label, exclude in (("all", False), ("dynamic", True)):
        r = analyse(cells, kind, driver, names, static_bits if exclude else set(), start_delay,
                    dedicated, cell_delay, comb_inputs)
        if r is None:
            sys.exit("synth_timing: no register-to-register path found")
        result[label] = r
    # The headline figures: paths from quasi-static configuration registers excluded.
    d = result["dynamic"]
    result.update({k: d[k] for k in ("logic_levels", "critical_ns_low", "critical_ns_high",
                                     "fmax_mhz_low", "fmax_mhz_high")})
    if args.json:
        json.dump(result, open(args.json, "w"), indent=2)
    for label, text in (("dynamic", "without paths from " + (args.static or "-")),
                        ("all", "all paths")):
        r = result[label]
        print(f"{text}: logic levels {r['logic_levels']} (ends at {r['logic_levels_end']}); "
              f"slowest path {r['critical_ns_low']}-{r['critical_ns_high']} ns "
              f"({r['fmax_mhz_low']}-{r['fmax_mhz_high']} MHz estimated): {r['critical_luts']} LUT, "
              f"{r['critical_carry4']} CARRY4, {r['critical_muxf']} MUXF; "
              f"{r['critical_from']} -> {r['critical_to']}")
        print(f"  deepest path's nets: {' -> '.join(r['deepest_nets'])}")


NEG = float("-inf")


def analyse(cells, kind, driver, names, static_bits, start_delay, dedicated, cell_delay, comb_inputs):
    """Deepest path in LUTs and slowest path in delay from start points to end points; start
    points whose net is in static_bits count as constants (their cones are not paths)."""
    memo = {}  # bit -> (t_low, t_high, luts, carries, muxf, start bit, predecessor bit)
    comb = ("lut", "muxf", "carry", "dram", "inv")

    def arrival(bit):
        if bit in memo:
            return memo[bit]
        stack = [bit]
        while stack:
            b = stack[-1]
            if b in memo:
                stack.pop()
                continue
            cname, port = driver[b]
            k = kind[cname]
            sd = start_delay(cname, port) if k not in comb else None
            if sd is not None:
                memo[b] = (NEG, NEG, 0, 0, 0, None, None) if b in static_bits else (
                    sd, sd, 0, 0, 0, b, None)
                stack.pop()
                continue
            pending = [ib for ip in comb_inputs(cname)
                       for ib in bitlist(cells[cname]["connections"].get(ip, []))
                       if isinstance(ib, int) and ib in driver and ib not in memo]
            if pending:
                stack.extend(pending)
                if len(stack) > 10_000_000:
                    sys.exit("synth_timing: combinational loop in the netlist")
                continue
            # An input driven by nothing (a constant) or only by static cones arrives at 0 and
            # adds no level: such a cone is a constant during a frame.
            best = (NEG, NEG, 0, 0, 0, None, None)
            lut_step = 1 if k in ("lut", "dram") else 0
            for ip in comb_inputs(cname):
                for ib in bitlist(cells[cname]["connections"].get(ip, [])):
                    if not isinstance(ib, int) or ib not in driver:
                        continue
                    a = memo[ib]
                    if a[1] == NEG:
                        continue
                    src_cell, src_port = driver[ib]
                    route = (0.0, 0.0) if dedicated(src_cell, src_port, cname, ip) else ROUTING_NS
                    cd = cell_delay(cname, ip, port)
                    cand = (a[0] + route[0] + cd, a[1] + route[1] + cd, a[2] + lut_step,
                            a[3] + (1 if k == "carry" else 0), a[4] + (1 if k == "muxf" else 0), a[5],
                            ib)
                    if cand[1] > best[1]:
                        best = cand
            memo[b] = best
            stack.pop()
        return memo[bit]

    lev = {}  # bit -> deepest LUT count (NEG: a static cone)

    def levels(bit):
        stack = [bit]
        while stack:
            b = stack[-1]
            if b in lev:
                stack.pop()
                continue
            cname, port = driver[b]
            k = kind[cname]
            if k not in comb and not (k == "dsp" and start_delay(cname, port) is None):
                lev[b] = NEG if b in static_bits else 0
                stack.pop()
                continue
            pending = [ib for ip in comb_inputs(cname)
                       for ib in bitlist(cells[cname]["connections"].get(ip, []))
                       if isinstance(ib, int) and ib in driver and ib not in lev]
            if pending:
                stack.extend(pending)
                continue
            m = NEG
            for ip in comb_inputs(cname):
                for ib in bitlist(cells[cname]["connections"].get(ip, [])):
                    if isinstance(ib, int) and ib in driver:
                        m = max(m, lev[ib])
            lev[b] = m + (1 if k in ("lut", "dram") else 0)
            stack.pop()
        return lev[bit]

    worst = None
    worst_levels = (0, None, None, None)
    for cname, c in cells.items():
        k = kind[cname]
        if k in comb or k in ("io", "other"):
            continue
        if k == "dsp" and start_delay(cname, "P") is None:
            continue
        setup = {"bram": DELAYS["bram_setup"], "srl": DELAYS["srl_setup"],
                 "dsp": DELAYS["dsp_setup"]}.get(k, DELAYS["ff_setup"])
        for port, d in c["port_directions"].items():
            if d != "input" or port in CLOCK_PORTS:
                continue
            for b in bitlist(c["connections"].get(port, [])):
                if not isinstance(b, int) or b not in driver:
                    continue
                a = arrival(b)
                if a[1] == NEG:
                    continue
                src_cell, src_port = driver[b]
                route = (0.0, 0.0) if dedicated(src_cell, src_port, cname, port) else ROUTING_NS
                t = (a[0] + route[0] + setup, a[1] + route[1] + setup)
                if worst is None or t[1] > worst["high_ns"]:
                    worst = {"low_ns": t[0], "high_ns": t[1], "luts": a[2], "carry4": a[3],
                             "muxf": a[4],
                             "from": names.get(a[5], str(a[5])) if a[5] is not None else "input",
                             "to": names.get(b, cname) + f" -> {c['type']}.{port}", "end": b}
                lv = levels(b)
                if lv > worst_levels[0]:
                    worst_levels = (lv, names.get(b, str(b)), c["type"] + "." + port, b)
    if worst is None:
        return None
    # The slowest path's named nets, start to end (yosys's internal $-names left out).
    trace, b = [], worst["end"]
    while b is not None:
        n = names.get(b)
        if n and not n.startswith("$") and (not trace or trace[-1] != n):
            trace.append(n)
        b = memo[b][6] if b in memo else None
    # The deepest path's named nets (most LUTs), start to end: back through the deepest input.
    deep, b = [], worst_levels[3]
    while b is not None and b in driver and lev.get(b, 0) > 0:
        n = names.get(b)
        if n and not n.startswith("$") and (not deep or deep[-1] != n):
            deep.append(n)
        cname, _ = driver[b]
        ins = [ib for ip in comb_inputs(cname)
               for ib in bitlist(cells[cname]["connections"].get(ip, []))
               if isinstance(ib, int) and ib in lev]
        b = max(ins, key=lambda ib: lev[ib]) if ins else None
    if b is not None and names.get(b) and (not deep or deep[-1] != names[b]):
        deep.append(names[b])
    return {
        "deepest_nets": list(reversed(deep)),
        "critical_nets": list(reversed(trace)),
        "logic_levels": int(worst_levels[0]),
        "logic_levels_end": f"{worst_levels[1]} ({worst_levels[2]})",
        "critical_ns_low": round(worst["low_ns"], 2),
        "critical_ns_high": round(worst["high_ns"], 2),
        "fmax_mhz_high": round(1000.0 / worst["low_ns"], 1),
        "fmax_mhz_low": round(1000.0 / worst["high_ns"], 1),
        "critical_luts": worst["luts"],
        "critical_carry4": worst["carry4"],
        "critical_muxf": worst["muxf"],
        "critical_from": worst["from"],
        "critical_to": worst["to"],
    }


if __name__ == "__main__":
    main()

// SPDX-License-Identifier: Apache-2.0
// One SGM path step for N consecutive disparities d0 .. d0+N-1 (spec section 5), combinational:
//   L(p, d) = C(p, d) + min(L(q, d), L(q, d-1) + P1, L(q, d+1) + P1, m + P2') - m
// or L(p, d) = C(p, d) when the predecessor q lies outside the image. With folding (rtl/README.md,
// "Folding") the N lanes are one group of D/F disparities: the neighbours below the first lane and
// above the last one come from the adjacent groups (lo_i = L(q, d0-1) when lo_ok_i, hi_i =
// L(q, d0+N) when hi_ok_i; the ends of the disparity range have no neighbour there). Unfolded,
// N = D and lo_ok_i = hi_ok_i = 0.
//
// Path values are LW = 8 bits: with P2 <= 255 - N (the register clamps it, stereo_top) every
// L = C + (min(...) - m) <= N + P2' <= 255 (spec section 5). The last add (C + the relative term)
// is computed in LW + 1 bits and given out untruncated on wide_o, only for the overflow check of
// stereo_aggregate (a value above 255 would otherwise wrap and pass a "<= bound" test); out_o is
// its low LW bits. Nothing in synthesis reads wide_o.
//
// SATURATE = 1 computes the same values with narrower logic: with r(d) = L(q, d) - m >= 0 and
// rs(d) = min(r(d), P2'),
//   min(L(q, d), L(q, d-1) + P1, L(q, d+1) + P1, m + P2') - m = min(rs(d), min(rs(d-1), rs(d+1)) + P1)
// (a neighbour with r > P2' gives more than P2' either way, and rs(d) <= P2' makes the P2' term
// redundant): one 8-bit neighbour compare and one P1 adder per d instead of two 9-bit adders and
// three 9-bit compares. Every operand is 8 bits; the P1 add nb + P1 (nb = min(rs(d-1), rs(d+1)))
// is 9 bits (at most 255 + 127) and compared with rs(d) <= P2' (spec section 5). The spec's
// all-8-bit form (nb >= P2' - P1 ? P2' : nb + P1) computes the same for every input (rs(d) <= P2')
// but maps to more LUTs: 1,395 against 1,004 for N = 16 (yosys 0.23 synth_xilinx, rtl/README.md
// "Path value width"). The subtraction of m then comes first, which lengthens a loop through m
// (path A), so path A keeps SATURATE = 0 at F = 1; folded (F > 1) path A does not use this module
// (stereo_aggregate: the terms without m one tick early, m subtracted last).
module stereo_sgm_step
#(
  parameter int N = 64,
  parameter bit SATURATE = 1'b0
) (
  input  logic [N*stereo_pkg::LW-1:0] prev_i,    // L(q, d0+j) at [j*stereo_pkg::LW +: stereo_pkg::LW]
  input  logic [stereo_pkg::LW-1:0]   lo_i,      // L(q, d0-1)
  input  logic                        lo_ok_i,   // d0 > 0
  input  logic [stereo_pkg::LW-1:0]   hi_i,      // L(q, d0+N)
  input  logic                        hi_ok_i,   // d0 + N < D
  input  logic [stereo_pkg::LW-1:0]   min_i,     // m = min over all d of L(q, d)
  input  logic [N*stereo_pkg::CW-1:0] cost_i,
  input  logic [6:0]      p1_i,
  input  logic [7:0]      p2_i,      // P2' (already adapted to the intensity edge; <= 255 - N)
  input  logic            inside_i,  // q lies inside the image
  output logic [N*stereo_pkg::LW-1:0] out_o,
  output logic [N*(stereo_pkg::LW+1)-1:0] wide_o  // out_o before truncation (overflow check only)
);
  `include "stereo_local.svh"

  if (SATURATE) begin : g_sat
    // rs of lanes -1 .. N: [(j+1)*LW +: LW] for lane j.
    logic [(N+2)*LW-1:0] rs;
    logic [(N+2)*LW-1:0] pv;   // L(q, .) of lanes -1 .. N
    assign pv = {hi_i, prev_i, lo_i};
    for (genvar j = 0; j < N + 2; j++) begin : g_rs
      logic [LW-1:0] r;
      assign r = pv[j*LW +: LW] - min_i;
      assign rs[j*LW +: LW] = (r < p2_i) ? r : p2_i;
    end
    for (genvar j = 0; j < N; j++) begin : g_d
      logic [LW-1:0] lo, hi, nb;     // rs(d-1), rs(d+1), their minimum
      logic          has_lo, has_hi;
      logic [LW:0]   nb_p1;          // nb + P1 (9 bits)
      logic [LW-1:0] best;           // min(rs(d), nb + P1), the relative term (<= P2')
      logic [LW:0]   wide;
      assign lo = rs[j*LW +: LW];
      assign hi = rs[(j+2)*LW +: LW];
      assign has_lo = (j > 0) || lo_ok_i;
      assign has_hi = (j < N - 1) || hi_ok_i;
      always_comb begin
        if (has_lo && has_hi) nb = (lo < hi) ? lo : hi;
        else if (has_lo) nb = lo;
        else nb = hi;
      end
      assign nb_p1 = (LW+1)'(nb) + (LW+1)'(p1_i);
      assign best  = (nb_p1 < (LW+1)'(rs[(j+1)*LW +: LW])) ? nb_p1[LW-1:0] : rs[(j+1)*LW +: LW];
      assign wide = inside_i ? ((LW+1)'(best) + (LW+1)'(cost_i[j*CW +: CW]))
                             : (LW+1)'(cost_i[j*CW +: CW]);
      assign wide_o[j*(LW+1) +: LW+1] = wide;
      assign out_o[j*LW +: LW] = wide[LW-1:0];
    end
  end else begin : g_plain
    logic [LW:0] m_p2;
    assign m_p2 = {1'b0, min_i} + (LW+1)'(p2_i);

    for (genvar j = 0; j < N; j++) begin : g_d
      logic [LW:0] same, best1, best2, best;
      logic [LW:0] rel;
      logic [LW-1:0] lo_v, hi_v;
      logic          has_lo, has_hi;
      assign same = {1'b0, prev_i[j*LW +: LW]};
      if (j >= 1) begin : g_lo_in
        assign lo_v = prev_i[(j-1)*LW +: LW];
        assign has_lo = 1'b1;
      end else begin : g_lo_edge
        assign lo_v = lo_i;
        assign has_lo = lo_ok_i;
      end
      if (j <= N - 2) begin : g_hi_in
        assign hi_v = prev_i[(j+1)*LW +: LW];
        assign has_hi = 1'b1;
      end else begin : g_hi_edge
        assign hi_v = hi_i;
        assign has_hi = hi_ok_i;
      end
      logic [LW:0] lo, hi;
      assign lo    = {1'b0, lo_v} + (LW+1)'(p1_i);
      assign hi    = {1'b0, hi_v} + (LW+1)'(p1_i);
      assign best1 = (has_lo && lo < same) ? lo : same;
      assign best2 = (has_hi && hi < m_p2) ? hi : m_p2;
      assign best  = (best2 < best1) ? best2 : best1;
      assign rel   = best - {1'b0, min_i};     // 0 .. P2
      logic [LW:0] wide;
      assign wide = inside_i ? (rel + (LW+1)'(cost_i[j*CW +: CW])) : (LW+1)'(cost_i[j*CW +: CW]);
      assign wide_o[j*(LW+1) +: LW+1] = wide;
      assign out_o[j*LW +: LW] = wide[LW-1:0];
    end
  end
endmodule

// SPDX-License-Identifier: Apache-2.0
// One SGM path step for all D disparities (spec section 5), combinational:
//   L(p, d) = C(p, d) + min(L(q, d), L(q, d-1) + P1, L(q, d+1) + P1, m + P2') - m
// or L(p, d) = C(p, d) when the predecessor q lies outside the image.
//
// SATURATE = 1 computes the same values with narrower logic: with r(d) = L(q, d) - m >= 0 and
// rs(d) = min(r(d), P2'),
//   min(L(q, d), L(q, d-1) + P1, L(q, d+1) + P1, m + P2') - m = min(rs(d), min(rs(d-1), rs(d+1)) + P1)
// (a neighbour with r > P2' gives more than P2' either way, and rs(d) <= P2' makes the P2' term
// redundant): one 8-bit neighbour compare and one P1 adder per d instead of two 10-bit adders and
// three 10-bit compares. The subtraction of m then comes first, which lengthens a loop through m
// (path A), so path A keeps SATURATE = 0.
module stereo_sgm_step
#(
  parameter int D = 64,
  parameter bit SATURATE = 1'b0
) (
  input  logic [D*stereo_pkg::LW-1:0] prev_i,    // L(q, d) at [d*stereo_pkg::LW +: stereo_pkg::LW]
  input  logic [stereo_pkg::LW-1:0]   min_i,     // m = min over d of L(q, d)
  input  logic [D*stereo_pkg::CW-1:0] cost_i,
  input  logic [6:0]      p1_i,
  input  logic [7:0]      p2_i,      // P2' (already adapted to the intensity edge)
  input  logic            inside_i,  // q lies inside the image
  output logic [D*stereo_pkg::LW-1:0] out_o
);
  `include "stereo_local.svh"

  if (SATURATE) begin : g_sat
    logic [D*8-1:0] rs;   // min(L(q, d) - m, P2')
    for (genvar d = 0; d < D; d++) begin : g_rs
      logic [LW-1:0] r;
      assign r = prev_i[d*LW +: LW] - min_i;
      assign rs[d*8 +: 8] = (r < LW'(p2_i)) ? r[7:0] : p2_i;
    end
    for (genvar d = 0; d < D; d++) begin : g_d
      logic [7:0]    nb;     // min(rs(d-1), rs(d+1))
      logic [LW-1:0] nb_p1, best;
      if (d == 0) begin : g_first
        assign nb = rs[8 +: 8];
      end else if (d == D - 1) begin : g_last
        assign nb = rs[(d-1)*8 +: 8];
      end else begin : g_mid
        assign nb = (rs[(d-1)*8 +: 8] < rs[(d+1)*8 +: 8]) ? rs[(d-1)*8 +: 8] : rs[(d+1)*8 +: 8];
      end
      assign nb_p1 = LW'(nb) + LW'(p1_i);
      assign best  = (nb_p1 < LW'(rs[d*8 +: 8])) ? nb_p1 : LW'(rs[d*8 +: 8]);
      assign out_o[d*LW +: LW] = inside_i ? (best + LW'(cost_i[d*CW +: CW]))
                                          : LW'(cost_i[d*CW +: CW]);
    end
  end else begin : g_plain
    logic [LW:0] m_p2;
    assign m_p2 = {1'b0, min_i} + (LW+1)'(p2_i);

    for (genvar d = 0; d < D; d++) begin : g_d
      logic [LW:0] same, best1, best2, best;
      logic [LW:0] rel;
      assign same = {1'b0, prev_i[d*LW +: LW]};
      if (d >= 1) begin : g_lo
        logic [LW:0] lo;
        assign lo    = {1'b0, prev_i[(d-1)*LW +: LW]} + (LW+1)'(p1_i);
        assign best1 = (lo < same) ? lo : same;
      end else begin : g_nolo
        assign best1 = same;
      end
      if (d <= D - 2) begin : g_hi
        logic [LW:0] hi;
        assign hi    = {1'b0, prev_i[(d+1)*LW +: LW]} + (LW+1)'(p1_i);
        assign best2 = (hi < m_p2) ? hi : m_p2;
      end else begin : g_nohi
        assign best2 = m_p2;
      end
      assign best  = (best2 < best1) ? best2 : best1;
      assign rel   = best - {1'b0, min_i};     // 0 .. P2
      assign out_o[d*LW +: LW] = inside_i ? (LW'(rel) + LW'(cost_i[d*CW +: CW]))
                                          : LW'(cost_i[d*CW +: CW]);
    end
  end
endmodule

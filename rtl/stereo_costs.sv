// SPDX-License-Identifier: Apache-2.0
// Stage "costs" (spec section 4): C(x, d) = popcount(CL(x) ^ CR(x - d)) for all D disparities,
// N where x - d < 0, in F groups of L = D/F lanes (folding, rtl/README.md "Folding"): one group
// per tick (en_i), group g = disparities g*L .. g*L+L-1, the pixel's groups in F consecutive ticks.
// The right codes of the last D-1 pixels are kept in a ring of F slots of L codes that rotates by
// one slot per tick, so that the group being worked on is always in slot 0 (no multiplexer): the
// slot leaves shifted by one code (lane j takes lane j-1, lane 0 the last code of the group before,
// group 0's lane 0 the next pixel's code), so it is the next pixel's group when it comes round.
// Unfolded (F = 1) the ring is the shift register of D codes. Tokens (pixel, group) flow one per
// tick; every register here advances per tick.
//   tick t   : XOR and 6:3 compressors, first adder level
//   tick t+1 : registered; adder tree
//   tick t+2 : costs registered (outputs)
module stereo_costs
#(
  parameter int D  = 64,
  parameter int NB = 62,
  parameter int F  = 1,
  parameter int GW = (F > 1) ? $clog2(F) : 1
) (
  input  logic          clk_i,
  input  logic          en_i,     // tick
  input  logic          clr_i,
  input  logic [NB-1:0] code_l_i,
  input  logic [NB-1:0] code_r_i,
  input  logic [3:0]    edge_i,
  input  logic [stereo_pkg::PW-1:0]          pos_i,
  input  logic [GW-1:0] grp_i,    // group of this tick's token
  output logic [(D/F)*stereo_pkg::CW-1:0] cost_o,   // C(g*L + j) at [j*stereo_pkg::CW +: stereo_pkg::CW]
  output logic [3:0]    edge_o,
  output logic [stereo_pkg::PW-1:0]          pos_o,
  output logic [GW-1:0] grp_o,
  output logic [GW-1:0] grp_ah_o  // group of the token one tick ahead of the outputs
);
  `include "stereo_local.svh"

  localparam int L = D / F;                      // lanes
  localparam int LIW = (L > 1) ? $clog2(L) : 1;

  localparam int G  = (NB + 5) / 6;              // 6-bit groups
  localparam int GP = 1 << $clog2(G);            // padded to a power of two
  localparam int PAIRS = GP / 2;
  localparam int PL = $clog2(PAIRS);             // adder levels after the first

  // Full adder and 6:3 compressor as plain logic (no carry chain for the first level).
  function automatic logic [1:0] fa(logic a, logic b, logic c);
    fa = {(a & b) | (c & (a ^ b)), a ^ b ^ c};
  endfunction
  function automatic logic [2:0] pop6(logic [5:0] b);
    logic [1:0] s1, s2, s3, s4;
    s1 = fa(b[0], b[1], b[2]);
    s2 = fa(b[3], b[4], b[5]);
    s3 = fa(s1[0], s2[0], 1'b0);
    s4 = fa(s1[1], s2[1], s3[1]);
    pop6 = {s4[1], s4[0], s3[0]};
  endfunction

  // Right codes of this tick's group: cur[j*NB +: NB] = CR(x - g*L - j).
  logic [D*NB-1:0] ring;   // slot s at [s*L*NB +: L*NB]; slot 0 is this tick's group
  logic [L*NB-1:0] cur;
  logic [NB-1:0]   carry_q;  // last code of the group of the previous tick (before its shift)
  if (F == 1) begin : g_nocarry
    assign cur = {ring[NB +: (L-1)*NB], code_r_i};
    assign carry_q = '0;
  end else begin : g_carry
    assign cur = (grp_i == '0) ? {ring[NB +: (L-1)*NB], code_r_i} : ring[0 +: L*NB];
    always_ff @(posedge clk_i) begin
      if (en_i) carry_q <= cur[(L-1)*NB +: NB];
    end
  end
  // The ring rotates by one slot; the slot leaving 0 is shifted by one code.
  for (genvar s = 0; s < F - 1; s++) begin : g_rot
    always_ff @(posedge clk_i) begin
      if (en_i) ring[s*L*NB +: L*NB] <= ring[(s+1)*L*NB +: L*NB];
    end
  end
  logic [L*NB-1:0] shifted;
  if (L > 1) begin : g_shl
    assign shifted = {cur[0 +: (L-1)*NB], carry_q};
  end else begin : g_sh1
    assign shifted = carry_q;
  end
  always_ff @(posedge clk_i) begin
    if (en_i) ring[(F-1)*L*NB +: L*NB] <= shifted;
  end

  logic [3:0] edge_q;
  logic [PW-1:0]       pos_q;
  logic [GW-1:0]       grp_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      edge_q <= edge_i;
      edge_o <= edge_q;
      pos_q  <= clr_i ? POS_NONE : pos_i;
      pos_o  <= clr_i ? POS_NONE : pos_q;
      grp_q  <= grp_i;
      grp_o  <= grp_q;
    end
  end
  assign grp_ah_o = grp_q;

  for (genvar d = 0; d < L; d++) begin : g_d
    logic [GP*6-1:0] x;
    logic [PAIRS*4-1:0] pair_q;
    logic inside_q;
    assign x = {{(GP*6 - NB){1'b0}}, code_l_i ^ cur[d*NB +: NB]};
`ifdef VERILATOR
    // (Simulation form) each pair sum as one population count of its 12 bits (a few host
    // instructions instead of the compressors bit by bit); the same value as the two pop6 below
    // (scripts/lint-rtl.sh proves the two forms of this module equivalent with yosys).
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        for (int k = 0; k < PAIRS; k++) begin
          pair_q[k*4 +: 4] <= 4'($countones(x[k*12 +: 12]));
        end
`else
    logic [GP*3-1:0] grp;
    for (genvar k = 0; k < GP; k++) begin : g_grp
      if (k < G) begin : g_real
        assign grp[k*3 +: 3] = pop6(x[k*6 +: 6]);
      end else begin : g_pad
        assign grp[k*3 +: 3] = 3'd0;
      end
    end
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        for (int k = 0; k < PAIRS; k++) begin
          pair_q[k*4 +: 4] <= {1'b0, grp[(2*k)*3 +: 3]} + {1'b0, grp[(2*k+1)*3 +: 3]};
        end
`endif
        // Disparity g*L + d has a right pixel: x >= g*L + d.
        if (F == 1) inside_q <= (d == 0) || (pos_i[YW +: XW] >= XW'(d));
        else inside_q <= {1'b0, pos_i[YW +: XW]} >= (XW+1)'({grp_i, LIW'(d)});
      end
    end
    // Adder tree over the pairs (levels of 7-bit sums).
    logic [(2*PAIRS)*7-1:0] t /* verilator split_var */;
    for (genvar k = 0; k < PAIRS; k++) begin : g_leaf
      assign t[k*7 +: 7] = {3'b000, pair_q[k*4 +: 4]};
    end
    for (genvar l = 1; l <= PL; l++) begin : g_lvl
      localparam int OFF_IN = 2 * PAIRS - ((2 * PAIRS) >> (l - 1));
      localparam int OFF = 2 * PAIRS - ((2 * PAIRS) >> l);
      for (genvar k = 0; k < (PAIRS >> l); k++) begin : g_add
        assign t[(OFF + k)*7 +: 7] = t[(OFF_IN + 2*k)*7 +: 7] + t[(OFF_IN + 2*k + 1)*7 +: 7];
      end
    end
    if (PL > 0) begin : g_unused
      assign t[(2*PAIRS - 1)*7 +: 7] = 7'd0;
    end
    logic [6:0] total;
    assign total = t[((PL == 0) ? 0 : (2*PAIRS - 2))*7 +: 7];
    always_ff @(posedge clk_i) begin
      if (en_i) cost_o[d*CW +: CW] <= inside_q ? total[CW-1:0] : CW'(NB);
    end
  end
endmodule

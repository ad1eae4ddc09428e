// SPDX-License-Identifier: Apache-2.0
// Stage "costs" (spec section 4): C(x, d) = popcount(CL(x) ^ CR(x - d)) for all D disparities,
// N where x - d < 0. The right codes of the last D-1 pixels are kept in a shift register.
//   step t   : XOR and 6:3 compressors, first adder level
//   step t+1 : registered; adder tree
//   step t+2 : costs registered (outputs)
module stereo_costs
#(
  parameter int D  = 64,
  parameter int NB = 62
) (
  input  logic          clk_i,
  input  logic          en_i,
  input  logic          clr_i,
  input  logic [NB-1:0] code_l_i,
  input  logic [NB-1:0] code_r_i,
  input  logic [3:0]    edge_i,
  input  logic [stereo_pkg::PW-1:0]          pos_i,
  output logic [D*stereo_pkg::CW-1:0] cost_o,   // C(d) at [d*stereo_pkg::CW +: stereo_pkg::CW]
  output logic [3:0]    edge_o,
  output logic [stereo_pkg::PW-1:0]          pos_o
);
  `include "stereo_local.svh"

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

  // Right codes: sr[0] is the current pixel's, sr[d] the one d pixels earlier.
  logic [D*NB-1:0] sr;
  assign sr[0 +: NB] = code_r_i;
  for (genvar d = 1; d < D; d++) begin : g_sr
    logic [NB-1:0] q;
    always_ff @(posedge clk_i) begin
      if (en_i) q <= sr[(d-1)*NB +: NB];
    end
    assign sr[d*NB +: NB] = q;
  end

  logic [3:0] edge_q;
  logic [PW-1:0]       pos_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      edge_q <= edge_i;
      edge_o <= edge_q;
      pos_q  <= clr_i ? POS_NONE : pos_i;
      pos_o  <= clr_i ? POS_NONE : pos_q;
    end
  end

  for (genvar d = 0; d < D; d++) begin : g_d
    logic [G*6-1:0] x;
    logic [GP*3-1:0] grp;
    logic [PAIRS*4-1:0] pair_q;
    logic inside_q;
    assign x = {{(G*6 - NB){1'b0}}, code_l_i ^ sr[d*NB +: NB]};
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
        inside_q <= (d == 0) || (pos_i[YW +: XW] >= XW'(d));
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

// SPDX-License-Identifier: Apache-2.0
// Stage "subpixel" (spec sections 7, 8): value = 8 d* + f, f = sign(n) ((16|n| + q) / (2q)) in
// -4..4, from the equiangular or parabola fit; 8 d* at the range ends; 0 when invalid. The
// division is four comparisons (f's magnitude is at most 4).
//   step t   : n, q and 16|n| + q
//   step t+1 : registered; comparisons with 2q, 4q, 6q, 8q
//   step t+2 : word registered (output)
module stereo_subpixel
#(
  parameter int D = 64
) (
  input  logic          clk_i,
  input  logic          en_i,
  input  logic          clr_i,
  input  logic [stereo_pkg::CFGW-1:0]          cfg_i,
  input  logic [$clog2(D)-1:0] dstar_i,
  input  logic          valid_i,
  input  logic [stereo_pkg::SW-1:0] sm_i,
  input  logic [stereo_pkg::SW-1:0] s0_i,
  input  logic [stereo_pkg::SW-1:0] sp_i,
  input  logic [stereo_pkg::PW-1:0]          pos_i,
  output logic [stereo_pkg::WW-1:0] word_o,
  output logic [stereo_pkg::PW-1:0]          pos_o
);
  `include "stereo_local.svh"

  localparam int IW = $clog2(D);
  localparam int QW = 17;

  // ---- step t ----
  logic          neg_d;
  logic [QW-1:0] q_d, num_d;
  logic [SW-1:0] an, mx;
  assign neg_d = sp_i > sm_i;
  assign an    = neg_d ? (sp_i - sm_i) : (sm_i - sp_i);
  assign mx    = neg_d ? sp_i : sm_i;
  assign q_d   = cfg_i[C_PARABOLA] ? ((QW'(sm_i) + QW'(sp_i) - (QW'(s0_i) << 1)) << 1)
                                : ((QW'(mx) - QW'(s0_i)) << 1);
  assign num_d = (QW'(an) << 4) + q_d;

  logic          interp_q, valid_q, neg_q;
  logic [IW-1:0] dstar_q;
  logic [QW-1:0] q_q, num_q;
  logic [PW-1:0]          pos_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      interp_q <= (dstar_i != '0) && (dstar_i != IW'(D - 1));
      valid_q  <= valid_i && (dstar_i != '0);
      neg_q    <= neg_d;
      dstar_q  <= dstar_i;
      q_q      <= q_d;
      num_q    <= num_d;
      pos_q    <= clr_i ? POS_NONE : pos_i;
    end
  end

  // ---- step t+1: magnitude = #{k in 1..4 : num >= 2qk} ----
  logic [QW+2:0] q2, q4, q6, q8;
  logic [2:0]    mag;
  assign q2  = (QW+3)'(q_q) << 1;
  assign q4  = (QW+3)'(q_q) << 2;
  assign q6  = q2 + q4;
  assign q8  = (QW+3)'(q_q) << 3;
  always_comb begin
    mag = 3'd0;
    if ((QW+3)'(num_q) >= q2) mag = 3'd1;
    if ((QW+3)'(num_q) >= q4) mag = 3'd2;
    if ((QW+3)'(num_q) >= q6) mag = 3'd3;
    if ((QW+3)'(num_q) >= q8) mag = 3'd4;
  end
  logic [WW-1:0] base, word_d;
  assign base = WW'(dstar_q) << 3;
  always_comb begin
    word_d = base;
    if (interp_q) word_d = neg_q ? (base - WW'(mag)) : (base + WW'(mag));
    if (!valid_q) word_d = '0;
  end

  always_ff @(posedge clk_i) begin
    if (en_i) begin
      word_o <= word_d;
      pos_o  <= clr_i ? POS_NONE : pos_q;
    end
  end
endmodule

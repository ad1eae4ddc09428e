// SPDX-License-Identifier: Apache-2.0
// Concurrent properties of a folded stage's output token stream (bound by stereo_sva_bind.sv into
// costs and aggregate; rtl/README.md "Folding"): one token (pixel, group) per tick, the groups of
// a pixel 0 .. F-1 in consecutive ticks, the pixels in raster order with lines of W pixels (after
// the first frame start), a frame start (clr_i) removes every token in flight, and a defined
// position never has a column outside the line. With F = 1 these are stereo_pos_sva's properties.
// A reset (stereo_top's) disarms the checker until SETTLE ticks after the next frame start: a reset
// in the middle of a pixel's ticks restarts the groups at 0 while the stages' group registers (no
// reset) still hold the cut pixel's.
module stereo_tok_sva
#(
  parameter int F  = 1,
  parameter int GW = (F > 1) ? $clog2(F) : 1
) (
  input logic                        clk_i,
  input logic                        rst_ni,   // stereo_top's reset
  input logic                        en_i,
  input logic                        clr_i,
  input logic [stereo_pkg::CFGW-1:0] cfg_i,
  input logic [stereo_pkg::PW-1:0]   pos_o,
  input logic [GW-1:0]               grp_o
);
  `include "stereo_local.svh"

  logic [XW-1:0] width;
  assign width = cfg_i[C_WIDTH +: XW];

  // The stages have no reset: their tokens are defined after the first frame start, and (F > 1)
  // their groups once the group pipeline (costs 2, aggregate 3 ticks) has been filled after it:
  // SETTLE ticks (16: with margin for a longer aggregate). With F = 1 the checker arms at the first frame start (stereo_pos_sva's rule) and
  // the group properties are not checked (the group is the constant 0 and its registers have no
  // reset).
  localparam int SETTLE = (F == 1) ? 0 : 16;
  logic          armed_q = 1'b0;
  logic          seen_q = 1'b0;
  logic [4:0]    settle_q = '0;
  logic          cleared_q = 1'b0;  // the last tick was a frame start
  logic [PW-1:0] last_q;            // pos_o in the previous tick
  logic [GW-1:0] lgrp_q;            // grp_o in the previous tick
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      armed_q   <= 1'b0;
      seen_q    <= 1'b0;
      settle_q  <= '0;
      cleared_q <= 1'b0;
    end else if (en_i) begin
      if (clr_i) seen_q <= 1'b1;
      if ((seen_q || clr_i) && settle_q != 5'(SETTLE)) settle_q <= settle_q + 5'd1;
      if ((seen_q || clr_i) && settle_q == 5'(SETTLE)) armed_q <= 1'b1;
      cleared_q <= clr_i;
      last_q    <= pos_o;
      lgrp_q    <= grp_o;
    end
  end
  logic [PW-1:0] succ;     // raster successor of last_q
  always_comb begin
    if ({1'b0, last_q[YW +: XW]} + (XW+1)'(1) == {1'b0, width}) begin
      succ = {1'b1, XW'(0), last_q[0 +: YW] + YW'(1)};
    end else begin
      succ = {1'b1, last_q[YW +: XW] + XW'(1), last_q[0 +: YW]};
    end
  end
  logic [GW-1:0] next_grp;
  assign next_grp = (F == 1 || lgrp_q == GW'(F - 1)) ? '0 : lgrp_q + GW'(1);

  if (F > 1) begin : g_groups
    a_tok_group: assert property (@(posedge clk_i) armed_q && en_i |-> grp_o == next_grp)
      else $error("SVA frame structure: token group %0d follows group %0d (F = %0d)", grp_o, lgrp_q,
                  F);
    // The other groups of a defined pixel follow its group 0 in the same pixel.
    a_tok_pixel: assert property (@(posedge clk_i)
        armed_q && en_i && !cleared_q && pos_o[PW-1] && grp_o != '0 |-> pos_o == last_q)
      else $error("SVA frame structure: group %0d of pixel (%0d, %0d) after a token of (%0d, %0d)",
                  grp_o, pos_o[YW +: XW], $signed(pos_o[0 +: YW]), last_q[YW +: XW],
                  $signed(last_q[0 +: YW]));
  end
  // A new pixel (group 0) is the raster successor of the last one.
  a_pos_raster: assert property (@(posedge clk_i)
      armed_q && en_i && !cleared_q && last_q[PW-1] && (F == 1 || grp_o == '0) |-> pos_o == succ)
    else $error("SVA frame structure: position (%0d, %0d) follows (%0d, %0d) with W = %0d",
                pos_o[YW +: XW], $signed(pos_o[0 +: YW]), last_q[YW +: XW],
                $signed(last_q[0 +: YW]), width);
  a_pos_column: assert property (@(posedge clk_i)
      armed_q && pos_o[PW-1] |-> pos_o[YW +: XW] < width)
    else $error("SVA frame structure: column %0d outside a line of W = %0d", pos_o[YW +: XW], width);
  a_pos_clear: assert property (@(posedge clk_i) cleared_q |-> !pos_o[PW-1])
    else $error("SVA frame structure: position not cleared by the frame start");
endmodule

// SPDX-License-Identifier: Apache-2.0
// Concurrent properties of a stage's output position (bound by stereo_sva_bind.sv into census,
// costs, aggregate, select, subpixel and median): once the first frame has started, the position
// moves one pixel per step in raster order with lines of W pixels, only a frame start (clr_i)
// removes it, and a defined position never has a column outside the line. A reset (stereo_top's)
// disarms the checker until the next frame start: the stages have no reset, and the configuration
// (the line width) returns to its reset value while positions of the old frame are still held.
module stereo_pos_sva (
  input logic                        clk_i,
  input logic                        rst_ni,   // stereo_top's reset
  input logic                        en_i,
  input logic                        clr_i,
  input logic [stereo_pkg::CFGW-1:0] cfg_i,
  input logic [stereo_pkg::PW-1:0]   pos_o
);
  `include "stereo_local.svh"

  logic [XW-1:0] width;
  assign width = cfg_i[C_WIDTH +: XW];

  // The stages have no reset: their positions are defined after the first frame start clears
  // them (the first step the pipeline takes after power-up or reset is a start).
  logic          armed_q = 1'b0;
  logic          cleared_q = 1'b0;  // the last step was a frame start
  logic [PW-1:0] last_q;            // pos_o in the previous step
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      armed_q   <= 1'b0;
      cleared_q <= 1'b0;
    end else if (en_i) begin
      if (clr_i) armed_q <= 1'b1;
      cleared_q <= clr_i;
      last_q    <= pos_o;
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

  // In the step of a frame start the position may already be cleared (select with F > 1 clears it
  // in the start tick, before the pixel tick it is checked in).
  a_pos_raster: assert property (@(posedge clk_i)
      armed_q && en_i && !cleared_q && last_q[PW-1] |-> pos_o == succ || (clr_i && !pos_o[PW-1]))
    else $error("SVA frame structure: position (%0d, %0d) follows (%0d, %0d) with W = %0d",
                pos_o[YW +: XW], $signed(pos_o[0 +: YW]), last_q[YW +: XW],
                $signed(last_q[0 +: YW]), width);
  a_pos_column: assert property (@(posedge clk_i)
      armed_q && pos_o[PW-1] |-> pos_o[YW +: XW] < width)
    else $error("SVA frame structure: column %0d outside a line of W = %0d", pos_o[YW +: XW], width);
  a_pos_clear: assert property (@(posedge clk_i) cleared_q |-> !pos_o[PW-1])
    else $error("SVA frame structure: position not cleared by the frame start");
endmodule

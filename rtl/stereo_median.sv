// SPDX-License-Identifier: Apache-2.0
// Stage "median" (spec section 9): 3x3 median of the output words; the first and last row and
// column pass unchanged (and every pixel when the median is off). Two rows of words in one
// line-buffer memory; columns are sorted as they enter, the median of the window is then
// med3(max of the lows, med3 of the middles, min of the highs).
//   step t   : word of pixel q arrives; line buffer read at its column
//   step t+1 : column (q - 2W, q - W, q) sorted; line buffer written back
//   step t+2 : window of three sorted columns, centre c = q - W - 1; max/med/min
//   step t+3 : median
//   step t+4 : word of pixel c registered (output)
module stereo_median
#(
  parameter int MAX_W = 1280
) (
  input  logic          clk_i,
  input  logic          en_i,
  input  logic          clr_i,
  input  logic [stereo_pkg::CFGW-1:0]          cfg_i,
  input  logic [stereo_pkg::WW-1:0] word_i,
  input  logic [stereo_pkg::PW-1:0]          pos_i,
  output logic [stereo_pkg::WW-1:0] word_o,
  output logic [stereo_pkg::PW-1:0]          pos_o
);
  `include "stereo_local.svh"

  localparam int AW = $clog2(MAX_W);

  function automatic logic [WW-1:0] min2(logic [WW-1:0] a, logic [WW-1:0] b);
    min2 = (a < b) ? a : b;
  endfunction
  function automatic logic [WW-1:0] max2(logic [WW-1:0] a, logic [WW-1:0] b);
    max2 = (a < b) ? b : a;
  endfunction
  function automatic logic [WW-1:0] med3(logic [WW-1:0] a, logic [WW-1:0] b, logic [WW-1:0] c);
    med3 = max2(min2(a, b), min2(max2(a, b), c));
  endfunction

  // ---- step t: line buffer (slot 0: row above, slot 1: two rows above) ----
  logic [2*WW-1:0] mem [MAX_W];
  logic [2*WW-1:0] rdata_q;
  logic [WW-1:0]   word_q;
  logic [PW-1:0]            pos_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      rdata_q <= mem[pos_i[YW +: AW]];
      word_q  <= word_i;
      pos_q   <= clr_i ? POS_NONE : pos_i;
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i) mem[pos_q[YW +: AW]] <= {rdata_q[WW-1:0], word_q};
  end

  // ---- step t+1: sort the column ----
  logic [WW-1:0] top, mid, bot, lo, md, hi;
  assign top = rdata_q[WW +: WW];
  assign mid = rdata_q[0 +: WW];
  assign bot = word_q;
  assign lo  = min2(min2(top, mid), bot);
  assign hi  = max2(max2(top, mid), bot);
  assign md  = med3(top, mid, bot);

  // Window: index 2 is the newest column.
  logic [WW-1:0] lo_q0, lo_q1, lo_q2, md_q0, md_q1, md_q2, hi_q0, hi_q1, hi_q2;
  logic [WW-1:0] raw_q1, raw_q2;   // unsorted middle row (the centre word)
  logic [PW-1:0]          pos2_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      lo_q2  <= lo;
      md_q2  <= md;
      hi_q2  <= hi;
      raw_q2 <= mid;
      lo_q1  <= lo_q2;
      md_q1  <= md_q2;
      hi_q1  <= hi_q2;
      raw_q1 <= raw_q2;
      lo_q0  <= lo_q1;
      md_q0  <= md_q1;
      hi_q0  <= hi_q1;
      pos2_q <= clr_i ? POS_NONE : pos_q;
    end
  end

  // ---- step t+2 ----
  logic [PW-1:0] ctr;
  assign ctr = pos_back(pos2_q, 1, 1, cfg_i[C_WIDTH +: XW]);
  logic [WW-1:0] a_q, b_q, c_q, raw3_q;
  logic          pass_q;
  logic [PW-1:0]          pos3_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      a_q    <= max2(max2(lo_q0, lo_q1), lo_q2);
      b_q    <= med3(md_q0, md_q1, md_q2);
      c_q    <= min2(min2(hi_q0, hi_q1), hi_q2);
      raw3_q <= raw_q1;
      pass_q <= !cfg_i[C_MEDIAN] || (ctr[YW +: XW] == '0) || ($signed(ctr[0 +: YW]) == '0) ||
                ({1'b0, ctr[YW +: XW]} + (XW+1)'(1) == {1'b0, cfg_i[C_WIDTH +: XW]}) ||
                ($signed(ctr[0 +: YW]) + YW'(1) == $signed({1'b0, cfg_i[C_HEIGHT +: (YW-1)]}));
      pos3_q <= clr_i ? POS_NONE : ctr;
    end
  end

  // ---- step t+3 ----
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      word_o <= pass_q ? raw3_q : med3(a_q, b_q, c_q);
      pos_o  <= clr_i ? POS_NONE : pos3_q;
    end
  end
endmodule

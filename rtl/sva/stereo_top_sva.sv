// SPDX-License-Identifier: Apache-2.0
// Concurrent properties of stereo_top (bound by stereo_sva_bind.sv; Verilated regression builds
// only, never synthesised): the stream rules at the input and output, and the frame structure of
// the input steps and of the words pushed into the output FIFO. Table: rtl/README.md, "Assertions".
module stereo_top_sva
#(
  parameter int D = 64
) (
  input logic                        clk_i,
  input logic                        rst_ni,
  input logic                        in_valid_i,
  input logic                        in_ready_o,
  input logic [7:0]                  in_left_i,
  input logic [7:0]                  in_right_i,
  input logic                        in_sof_i,
  input logic                        in_eol_i,
  input logic                        out_valid_o,
  input logic                        out_ready_i,
  input logic [15:0]                 out_data_o,
  input logic                        out_sof_o,
  input logic                        out_eol_o,
  input logic [stereo_pkg::CFGW-1:0] cfg_q,
  input logic                        run_q,
  input logic                        input_step,
  input logic                        start,
  input logic                        take,
  input logic                        set_trunc,
  input logic                        push,
  input logic [stereo_pkg::PW-1:0]   pos_m,
  input logic                        fifo_sof,   // flags the output FIFO takes with the word
  input logic                        fifo_eol
);
  `include "stereo_local.svh"

  logic [XW-1:0]     width;
  logic [YW-2:0]     height;
  assign width  = cfg_q[C_WIDTH +: XW];
  assign height = cfg_q[C_HEIGHT +: (YW-1)];

  // ---- stream rules: a beat offered and not taken stays unchanged, valid included ----
  // The input rule checks the source (the harness or the board's bridge).
  a_in_stable: assert property (@(posedge clk_i) disable iff (!rst_ni)
      in_valid_i && !in_ready_o |=> in_valid_i && $stable({in_sof_i, in_eol_i, in_left_i, in_right_i}))
    else $error("SVA stream rule: input beat changed or withdrawn while valid && !ready");
  a_out_stable: assert property (@(posedge clk_i) disable iff (!rst_ni)
      out_valid_o && !out_ready_i |=> out_valid_o && $stable({out_sof_o, out_eol_o, out_data_o}))
    else $error("SVA stream rule: output beat changed or withdrawn while valid && !ready");
  a_out_range: assert property (@(posedge clk_i) disable iff (!rst_ni)
      out_valid_o |-> out_data_o <= 16'(8 * (D - 1)))
    else $error("SVA output word %0d out of range", out_data_o);

  // ---- input frame: a frame takes exactly W*H input steps ----
  logic [23:0] takes_q;     // pixels taken since the frame's start
  logic        in_frame_q;  // the frame is taking input
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      takes_q    <= '0;
      in_frame_q <= 1'b0;
    end else begin
      if (start) begin
        takes_q    <= 24'd1;
        in_frame_q <= 1'b1;
      end else begin
        if (take) takes_q <= takes_q + 24'd1;
        if (in_frame_q && run_q && !input_step) in_frame_q <= 1'b0;
      end
    end
  end
  a_in_frame: assert property (@(posedge clk_i) disable iff (!rst_ni)
      in_frame_q && run_q && !input_step |-> takes_q == 24'(width) * 24'(height))
    else $error("SVA frame structure: input ended after %0d pixels, not W*H = %0d x %0d", takes_q,
                width, height);

  // ---- output frame: words pushed in raster order, W per line (eol on the last), H lines ----
  // The expected position follows the word actually pushed, so that one fault is reported once.
  logic [XW-1:0] col_q;       // position of the next word of the frame
  logic [YW-2:0] row_q;
  logic          open_q;      // a frame's words are being pushed and it is not complete
  logic          trunc_q;     // a frame was truncated since the last start-of-frame word
  logic [XW-1:0] col, px;
  logic [YW-2:0] row, py;
  assign col = fifo_sof ? '0 : col_q;
  assign row = fifo_sof ? '0 : row_q;
  assign px  = pos_m[YW +: XW];
  assign py  = pos_m[0 +: (YW-1)];
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      col_q   <= '0;
      row_q   <= '0;
      open_q  <= 1'b0;
      trunc_q <= 1'b0;
    end else begin
      if (set_trunc) trunc_q <= 1'b1;
      if (push) begin
        if (fifo_sof) trunc_q <= set_trunc;
        if ({1'b0, px} + (XW+1)'(1) == {1'b0, width}) begin
          col_q  <= '0;
          row_q  <= py + (YW-1)'(1);
          open_q <= {1'b0, py} + YW'(1) != {1'b0, height};
        end else begin
          col_q  <= px + XW'(1);
          row_q  <= py;
          open_q <= 1'b1;
        end
      end
    end
  end
  a_out_sof: assert property (@(posedge clk_i) disable iff (!rst_ni)
      push && fifo_sof |-> !open_q || trunc_q || set_trunc)
    else $error("SVA frame structure: start of frame after %0d lines + %0d words, not H = %0d", row_q,
                col_q, height);
  a_out_pos: assert property (@(posedge clk_i) disable iff (!rst_ni)
      push |-> (fifo_sof || open_q) && pos_m[YW +: XW] == col && pos_m[0 +: YW] == {1'b0, row})
    else $error("SVA frame structure: word of pixel (%0d, %0d) pushed where (%0d, %0d) is due",
                pos_m[YW +: XW], $signed(pos_m[0 +: YW]), col, row);
  a_out_eol: assert property (@(posedge clk_i) disable iff (!rst_ni)
      push |-> fifo_eol == ({1'b0, col} + (XW+1)'(1) == {1'b0, width}))
    else $error("SVA frame structure: end-of-line flag %0d on word %0d of a line of W = %0d", fifo_eol,
                col, width);
endmodule

// SPDX-License-Identifier: Apache-2.0
// Stage "output": the 16-bit disparity word with start-of-frame and end-of-line flags, in a
// two-entry FIFO in front of the valid/ready output. The pipeline advances only while the FIFO
// has room (fewer than two words), so that a word produced in a step always fits.
module stereo_output
(
  input  logic          clk_i,
  input  logic          rst_ni,
  input  logic          clr_i,     // synchronous flush (not used for frame starts)
  input  logic          push_i,    // a word of the frame leaves the pipeline in this step
  input  logic [stereo_pkg::WW-1:0] word_i,
  input  logic          sof_i,
  input  logic          eol_i,
  output logic          room_o,    // registered: fewer than two words held
  output logic          valid_o,
  input  logic          ready_i,
  output logic [15:0]   data_o,
  output logic          sof_o,
  output logic          eol_o
);
  `include "stereo_local.svh"

  logic [17:0] f0_q, f1_q;   // {sof, eol, data}
  logic [17:0] head;
  logic   rd_q, wr_q;        // read and write pointers
  logic [1:0] cnt_q;
  logic   pop;
  assign pop = valid_o && ready_i;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      rd_q  <= 1'b0;
      wr_q  <= 1'b0;
      cnt_q <= 2'd0;
    end else if (clr_i) begin
      rd_q  <= 1'b0;
      wr_q  <= 1'b0;
      cnt_q <= 2'd0;
    end else begin
      if (push_i) wr_q <= !wr_q;
      if (pop) rd_q <= !rd_q;
      cnt_q <= cnt_q + 2'(push_i) - 2'(pop);
    end
  end
  always_ff @(posedge clk_i) begin
    if (push_i && !wr_q) f0_q <= {sof_i, eol_i, 16'(word_i)};
    if (push_i && wr_q) f1_q <= {sof_i, eol_i, 16'(word_i)};
  end

  assign room_o  = cnt_q != 2'd2;
  assign valid_o = cnt_q != 2'd0;
  assign head    = rd_q ? f1_q : f0_q;
  assign data_o  = head[15:0];
  assign sof_o   = head[17];
  assign eol_o   = head[16];

`ifndef SYNTHESIS
  always_ff @(posedge clk_i) begin
    if (rst_ni) assert (!(push_i && cnt_q == 2'd2)) else $error("output FIFO overflow");
  end
`endif
endmodule

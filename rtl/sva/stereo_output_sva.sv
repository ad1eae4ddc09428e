// SPDX-License-Identifier: Apache-2.0
// Concurrent properties of the output stage's two-word FIFO (bound by stereo_sva_bind.sv): no
// overflow, no underflow, the count and flags agree with a reference queue, words leave in order.
module stereo_output_sva (
  input logic        clk_i,
  input logic        rst_ni,
  input logic        clr_i,
  input logic        push_i,
  input logic [stereo_pkg::WW-1:0] word_i,
  input logic        sof_i,
  input logic        eol_i,
  input logic        room_o,
  input logic        valid_o,
  input logic        ready_i,
  input logic [15:0] data_o,
  input logic        sof_o,
  input logic        eol_o,
  input logic [1:0]  cnt_q
);
  // Reference queue: words pushed and not yet taken, oldest first (at most 2 are kept; a third is
  // an overflow and reported).
  logic [17:0] ref0_q, ref1_q;
  logic [1:0]  occ_q;
  logic        pop;
  assign pop = valid_o && ready_i;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      occ_q <= '0;
    end else if (clr_i) begin
      occ_q <= '0;
    end else begin
      unique case ({push_i, pop && occ_q != 2'd0})
        2'b10: begin
          if (occ_q == 2'd0) ref0_q <= {sof_i, eol_i, 16'(word_i)};
          else ref1_q <= {sof_i, eol_i, 16'(word_i)};
          if (occ_q != 2'd2) occ_q <= occ_q + 2'd1;
        end
        2'b01: begin
          ref0_q <= ref1_q;
          occ_q  <= occ_q - 2'd1;
        end
        2'b11: begin
          if (occ_q == 2'd1) ref0_q <= {sof_i, eol_i, 16'(word_i)};
          else begin
            ref0_q <= ref1_q;
            ref1_q <= {sof_i, eol_i, 16'(word_i)};
          end
        end
        default: ;
      endcase
    end
  end

  a_fifo_overflow: assert property (@(posedge clk_i) disable iff (!rst_ni)
      push_i |-> occ_q != 2'd2)
    else $error("SVA FIFO overflow: word pushed into the full output FIFO");
  a_fifo_underflow: assert property (@(posedge clk_i) disable iff (!rst_ni)
      pop |-> occ_q != 2'd0)
    else $error("SVA FIFO underflow: output beat taken from the empty output FIFO");
  a_fifo_count: assert property (@(posedge clk_i) disable iff (!rst_ni)
      cnt_q == occ_q && room_o == (occ_q != 2'd2) && valid_o == (occ_q != 2'd0))
    else $error("SVA FIFO count %0d, room %0d, valid %0d where %0d words are held", cnt_q, room_o,
                valid_o, occ_q);
  a_fifo_order: assert property (@(posedge clk_i) disable iff (!rst_ni)
      valid_o && occ_q != 2'd0 |-> {sof_o, eol_o, data_o} == ref0_q)
    else $error("SVA FIFO order: output beat is not the oldest word held");
endmodule

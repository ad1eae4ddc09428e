// SPDX-License-Identifier: Apache-2.0
// A delay of N enabled clocks (N >= 1) for a W-bit value: a shift register, which the FPGA maps
// to SRL primitives when it is long and has no reset.
module stereo_delay #(
  parameter int W = 8,
  parameter int N = 1
) (
  input  logic         clk_i,
  input  logic         en_i,
  input  logic [W-1:0] d_i,
  output logic [W-1:0] q_o
);
  logic [N*W-1:0] sr_q;
  for (genvar k = 0; k < N; k++) begin : g_stage
    logic [W-1:0] nxt;
    if (k == 0) begin : g_first
      assign nxt = d_i;
    end else begin : g_next
      assign nxt = sr_q[(k-1)*W +: W];
    end
    always_ff @(posedge clk_i) begin
      if (en_i) sr_q[k*W +: W] <= nxt;
    end
  end
  assign q_o = sr_q[(N-1)*W +: W];
endmodule

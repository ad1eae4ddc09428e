// SPDX-License-Identifier: Apache-2.0
// Probe for scripts/synth_timing.py (tests/synth), built from Spartan-6 primitives so that its
// logic levels are known exactly (no synthesis step can restructure it):
// - a_q -> LUT6 -> LUT6 -> [mid_q when REG_MID] -> MUXF7 -> LUT6 -> out_q:
//   3 LUT levels with REG_MID = 0, 2 with REG_MID = 1 (a MUXF7 is not a level);
// - x_q -> LUT6 -> CARRY4 -> CARRY4 -> sum_q: 1 level and two carry cells;
// - cfg_q -> four LUT6 -> cfg_out_q: 4 levels, counted only when cfg_q is not declared static.
module timing_probe #(
  parameter bit REG_MID = 1
) (
  input  logic       clk_i,
  input  logic [5:0] a_i,
  input  logic [5:0] x_i,
  input  logic [5:0] cfg_i,
  output logic       out_o,
  output logic [3:0] sum_o,
  output logic       cfg_out_o
);
  logic [5:0] a_q, x_q, cfg_q;
  logic l1, l2, l2b, mid, mux, l3, lx, c0, c1;
  logic [3:0] co0, o0, co1, o1;
  logic [3:0] k;
  for (genvar i = 0; i < 6; i++) begin : g_in
    FDRE ra (.C(clk_i), .CE(1'b1), .R(1'b0), .D(a_i[i]), .Q(a_q[i]));
    FDRE rx (.C(clk_i), .CE(1'b1), .R(1'b0), .D(x_i[i]), .Q(x_q[i]));
    FDRE rc (.C(clk_i), .CE(1'b1), .R(1'b0), .D(cfg_i[i]), .Q(cfg_q[i]));
  end
  LUT6 #(.INIT(64'h6996966996696996)) u_l1 (.I0(a_q[0]), .I1(a_q[1]), .I2(a_q[2]), .I3(a_q[3]),
    .I4(a_q[4]), .I5(a_q[5]), .O(l1));
  LUT6 #(.INIT(64'h8000000000000001)) u_l2 (.I0(l1), .I1(a_q[1]), .I2(a_q[2]), .I3(a_q[3]),
    .I4(a_q[4]), .I5(a_q[5]), .O(l2));
  LUT6 #(.INIT(64'hfffffffe00000001)) u_l2b (.I0(a_q[1]), .I1(a_q[0]), .I2(a_q[2]), .I3(a_q[3]),
    .I4(a_q[4]), .I5(a_q[5]), .O(l2b));
  if (REG_MID) begin : g_reg
    FDRE rm (.C(clk_i), .CE(1'b1), .R(1'b0), .D(l2), .Q(mid));
  end else begin : g_comb
    assign mid = l2;
  end
  MUXF7 u_mux (.I0(mid), .I1(l2b), .S(a_q[0]), .O(mux));
  LUT6 #(.INIT(64'h0123456789abcdef)) u_l3 (.I0(mux), .I1(a_q[1]), .I2(a_q[2]), .I3(a_q[3]),
    .I4(a_q[4]), .I5(a_q[5]), .O(l3));
  FDRE ro (.C(clk_i), .CE(1'b1), .R(1'b0), .D(l3), .Q(out_o));
  LUT6 #(.INIT(64'h6996966996696996)) u_lx (.I0(x_q[0]), .I1(x_q[1]), .I2(x_q[2]), .I3(x_q[3]),
    .I4(x_q[4]), .I5(x_q[5]), .O(lx));
  CARRY4 u_c0 (.CI(1'b0), .CYINIT(1'b0), .DI(x_q[3:0]), .S({x_q[5:3], lx}), .CO(co0), .O(o0));
  CARRY4 u_c1 (.CI(co0[3]), .CYINIT(1'b0), .DI(4'b0), .S(x_q[3:0]), .CO(co1), .O(o1));
  for (genvar i = 0; i < 4; i++) begin : g_sum
    FDRE rs (.C(clk_i), .CE(1'b1), .R(1'b0), .D(o1[i]), .Q(sum_o[i]));
  end
  LUT6 #(.INIT(64'h6996966996696996)) u_k0 (.I0(cfg_q[0]), .I1(cfg_q[1]), .I2(cfg_q[2]),
    .I3(cfg_q[3]), .I4(cfg_q[4]), .I5(cfg_q[5]), .O(k[0]));
  for (genvar i = 1; i < 4; i++) begin : g_cfg
    LUT6 #(.INIT(64'h6996966996696996)) u_k (.I0(k[i-1]), .I1(cfg_q[1]), .I2(cfg_q[2]),
      .I3(cfg_q[3]), .I4(cfg_q[4]), .I5(cfg_q[5]), .O(k[i]));
  end
  FDRE rk (.C(clk_i), .CE(1'b1), .R(1'b0), .D(k[3]), .Q(cfg_out_o));
endmodule

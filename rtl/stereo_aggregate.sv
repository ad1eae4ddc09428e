// SPDX-License-Identifier: Apache-2.0
// Stage "aggregate" (spec section 5): the four SGM paths A (from the left), B (top-left), C (top),
// E (top-right) in one raster pass, and their sum S. The previous row of B, C and E lives in one
// block-RAM memory per path (D x 9 bits per pixel), their minima in one more memory; path A keeps
// one pixel in registers (its minimum is the only loop of the pipeline: a combinational tree).
//   step t   : costs of pixel p arrive; memories read at the predecessors' columns
//   step t+1 : costs and previous-row values registered; L computed for all paths
//   step t+2 : L registered, written back (B, C, E), summed; minima trees start
//   step t+3 : S registered (outputs)
//   step t+2+TM : minima of B, C, E written to their memory
module stereo_aggregate
#(
  parameter int MAX_W = 1280,
  parameter int D     = 64,
  parameter int NB    = 62
) (
  input  logic          clk_i,
  input  logic          en_i,
  input  logic          clr_i,
  input  logic [stereo_pkg::CFGW-1:0]          cfg_i,
  input  logic [D*stereo_pkg::CW-1:0] cost_i,
  input  logic [3:0]    edge_i,     // {E, C, B, A}
  input  logic [stereo_pkg::PW-1:0]          pos_i,
  output logic [D*stereo_pkg::SW-1:0] sum_o,    // S(d) at [d*stereo_pkg::SW +: stereo_pkg::SW]
  output logic [stereo_pkg::PW-1:0]          pos_o
);
  `include "stereo_local.svh"

  localparam int AW = $clog2(MAX_W);
  localparam int IW = $clog2(D);
  localparam int TM = ($clog2(D) + 1) / 2;   // latency of a registered minimum tree

  // ---- step t+1: registered costs, flags, position ----
  logic [D*CW-1:0] cost_q;
  logic [3:0]      edge_q;
  logic [PW-1:0]            pos_q, pos2_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      cost_q <= cost_i;
      edge_q <= edge_i;
      pos_q  <= clr_i ? POS_NONE : pos_i;
      pos2_q <= clr_i ? POS_NONE : pos_q;
    end
  end

  // P2' per path: halved (not below P1) across an intensity edge.
  logic [7:0] p2_half;
  assign p2_half = ({1'b0, cfg_i[C_P1 +: 7]} > (cfg_i[C_P2 +: 8] >> 1)) ? {1'b0, cfg_i[C_P1 +: 7]} : (cfg_i[C_P2 +: 8] >> 1);
  logic [4*8-1:0] p2e;
  for (genvar r = 0; r < 4; r++) begin : g_p2
    assign p2e[r*8 +: 8] = edge_q[r] ? p2_half : cfg_i[C_P2 +: 8];
  end

  // Inside flags of the predecessors of pixel pos_q.
  logic row_ok, left_ok, right_ok;
  assign row_ok   = $signed(pos_q[0 +: YW]) > 0;
  assign left_ok  = pos_q[YW +: XW] != '0;
  assign right_ok = ({1'b0, pos_q[YW +: XW]} + (XW+1)'(1)) < {1'b0, cfg_i[C_WIDTH +: XW]};

  // ---- previous-row memories of paths B (r=0), C (r=1), E (r=2) ----
  logic [3*D*LW-1:0] lq;          // L(q, .) per path, read at step t, valid at t+1
  logic [3*LW-1:0]   mq;          // their minima
  logic [3*D*LW-1:0] lbce_q;      // L(p, .) of B, C, E registered at t+2
  logic [3*LW-1:0]   min_new;     // minima of lbce_q, TM steps later
  logic [PW-1:0]              pos_m;       // position of min_new

  // Position of min_new: pos2_q delayed by TM steps.
  // (Only its column is used, as a write address: no clearing needed.)
  stereo_delay #(.W(XW + YW + 1), .N(TM)) u_pos_m (.clk_i, .en_i, .d_i(pos2_q), .q_o(pos_m));

  for (genvar r = 0; r < 3; r++) begin : g_path
    logic [D*LW-1:0] mem [MAX_W];
    logic [D*LW-1:0] rdata_q;
    logic [AW-1:0]   raddr;
    // Column of the predecessor of pos_i: x-1 (B), x (C), x+1 (E); wrapped reads are masked later.
    always_comb begin
      raddr = pos_i[YW +: AW];
      if (r == 0) raddr = pos_i[YW +: AW] - AW'(1);
      if (r == 2) raddr = pos_i[YW +: AW] + AW'(1);
    end
    always_ff @(posedge clk_i) begin
      if (en_i) rdata_q <= mem[raddr];
    end
    always_ff @(posedge clk_i) begin
      if (en_i) mem[pos2_q[YW +: AW]] <= lbce_q[r*D*LW +: D*LW];
    end
    assign lq[r*D*LW +: D*LW] = rdata_q;

    stereo_min_tree #(.N(D), .W(LW), .REG_EVERY(2)) u_min (
      .clk_i, .en_i,
      .val_i(lbce_q[r*D*LW +: D*LW]),
      .min_o(min_new[r*LW +: LW]),
      .idx_o()
    );
  end

  // Minima memories: B, C and E are read at different columns (x-1, x, x+1), so one each.
  logic [LW-1:0] mrd_b_q, mrd_c_q, mrd_e_q;
  logic [LW-1:0] mmem_b [MAX_W];
  logic [LW-1:0] mmem_c [MAX_W];
  logic [LW-1:0] mmem_e [MAX_W];
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      mrd_b_q <= mmem_b[pos_i[YW +: AW] - AW'(1)];
      mrd_c_q <= mmem_c[pos_i[YW +: AW]];
      mrd_e_q <= mmem_e[pos_i[YW +: AW] + AW'(1)];
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      mmem_b[pos_m[YW +: AW]] <= min_new[0 +: LW];
      mmem_c[pos_m[YW +: AW]] <= min_new[LW +: LW];
      mmem_e[pos_m[YW +: AW]] <= min_new[2*LW +: LW];
    end
  end
  assign mq = {mrd_e_q, mrd_c_q, mrd_b_q};

  // ---- step t+1: path values ----
  logic [D*LW-1:0] la_q;          // L_A of the previous pixel (registered at t+2)
  logic [LW-1:0]   ma;
  logic [IW-1:0]   ma_idx_unused;
  stereo_min_tree #(.N(D), .W(LW), .REG_EVERY(0)) u_min_a (
    .clk_i, .en_i,
    .val_i(la_q),
    .min_o(ma),
    .idx_o(ma_idx_unused)
  );

  logic [D*LW-1:0] la_d;
  logic [3*D*LW-1:0] lbce_d;
  // Path A's step in the plain form: the saturating form (B, C, E) would save 1.5 k LUTs at D64 but
  // puts the subtraction of the minimum first, lengthening path A's one-clock loop from 33 to 36
  // logic levels (stereo_aggregate alone, yosys synth_xilinx -family xc6s).
  stereo_sgm_step #(.D(D), .SATURATE(1'b0)) u_step_a (
    .prev_i(la_q), .min_i(ma), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]), .p2_i(p2e[0 +: 8]),
    .inside_i(left_ok), .out_o(la_d)
  );
  stereo_sgm_step #(.D(D), .SATURATE(1'b1)) u_step_b (
    .prev_i(lq[0 +: D*LW]), .min_i(mq[0 +: LW]), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]),
    .p2_i(p2e[8 +: 8]), .inside_i(row_ok && left_ok), .out_o(lbce_d[0 +: D*LW])
  );
  stereo_sgm_step #(.D(D), .SATURATE(1'b1)) u_step_c (
    .prev_i(lq[D*LW +: D*LW]), .min_i(mq[LW +: LW]), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]),
    .p2_i(p2e[16 +: 8]), .inside_i(row_ok), .out_o(lbce_d[D*LW +: D*LW])
  );
  stereo_sgm_step #(.D(D), .SATURATE(1'b1)) u_step_e (
    .prev_i(lq[2*D*LW +: D*LW]), .min_i(mq[2*LW +: LW]), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]),
    .p2_i(p2e[24 +: 8]), .inside_i(row_ok && right_ok), .out_o(lbce_d[2*D*LW +: D*LW])
  );

  always_ff @(posedge clk_i) begin
    if (en_i) begin
      la_q   <= la_d;
      lbce_q <= lbce_d;
    end
  end

  // ---- step t+2: S = L_A + L_B + L_C + L_E ----
  for (genvar d = 0; d < D; d++) begin : g_sum
    logic [SW-1:0] ab, ce;
    assign ab = SW'(la_q[d*LW +: LW]) + SW'(lbce_q[d*LW +: LW]);
    assign ce = SW'(lbce_q[(D + d)*LW +: LW]) + SW'(lbce_q[(2*D + d)*LW +: LW]);
    always_ff @(posedge clk_i) begin
      if (en_i) sum_o[d*SW +: SW] <= ab + ce;
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i) pos_o <= clr_i ? POS_NONE : pos2_q;
  end

`ifndef SYNTHESIS
  // No path value exceeds N + P2 (spec section 5: 9 bits suffice). Not in a frame's start step:
  // what the stages compute then is dropped (and after reset the registers hold no pixel yet).
  logic [LW-1:0] bound;
  assign bound = LW'(NB) + LW'(cfg_i[C_P2 +: 8]);
  always_ff @(posedge clk_i) begin
    if (en_i && !clr_i && pos_in_frame(pos_q, cfg_i[C_HEIGHT +: (YW-1)])) begin
      for (int d = 0; d < D; d++) begin
        assert (la_d[d*LW +: LW] <= bound)
          else $error("path A overflow at d=%0d, pixel (%0d, %0d)", d, pos_q[YW +: XW],
                      $signed(pos_q[0 +: YW]));
        for (int r = 0; r < 3; r++) begin
          assert (lbce_d[(r*D + d)*LW +: LW] <= bound)
            else $error("path %0d overflow at d=%0d, pixel (%0d, %0d)", r, d, pos_q[YW +: XW],
                        $signed(pos_q[0 +: YW]));
        end
      end
    end
  end
`endif
endmodule

// SPDX-License-Identifier: Apache-2.0
// Stage "aggregate" (spec section 5): the four SGM paths A (from the left), B (top-left), C (top),
// E (top-right) in one raster pass, and their sum S, for one group of L = D/F disparities per tick
// (folding, rtl/README.md "Folding"; F = 1: all D in every tick = step). The previous row of B, C
// and E lives in one block-RAM memory per path (L x 9 bits per word, F words per pixel), their
// minima in one more memory each; path A keeps one pixel in a ring of F slots of L values (the
// group being worked on is always in slot 0). Every register advances per tick (en_i).
//   tick t   : costs of token (p, g) arrive; memories read (F > 1: B, C, E one tick earlier)
//   tick t+1 : costs and previous-row values registered; L computed for all paths
//   tick t+2 : L registered, written back (B, C, E), summed; minima trees start
//   tick t+3 : S registered (outputs)
//   tick t+2+TM : group minima of B, C, E; the pixel's minima (running minimum over the groups)
//                 written to their memories with the last group
// Path A's minimum m(p-1) over all D disparities is a running minimum over the groups: complete
// with p-1's last group, one register, used by all groups of p (the pipeline's only loop).
// Memory addresses: F = 1, the column (as before folding); F > 1, the raster index mod (W + 1)
// (a slot counter): path B's predecessor of pixel (x, y) is then in the slot that (x, y) itself
// overwrites, C's in the next, E's in the one after, so no value is overwritten before it is read
// however late (in ticks) the pixel before writes back.
module stereo_aggregate
#(
  parameter int MAX_W = 1280,
  parameter int D     = 64,
  parameter int NB    = 62,
  parameter int F     = 1,
  parameter int GW    = (F > 1) ? $clog2(F) : 1
) (
  input  logic          clk_i,
  input  logic          en_i,       // tick
  input  logic          clr_i,
  input  logic [stereo_pkg::CFGW-1:0]          cfg_i,
  input  logic [(D/F)*stereo_pkg::CW-1:0] cost_i,
  input  logic [3:0]    edge_i,     // {E, C, B, A}
  input  logic [stereo_pkg::PW-1:0]          pos_i,
  input  logic [GW-1:0] grp_i,
  input  logic [GW-1:0] grp_ah_i,   // group of the next tick's token (F > 1)
  output logic [(D/F)*stereo_pkg::SW-1:0] sum_o,    // S(g*L + j) at [j*stereo_pkg::SW +: stereo_pkg::SW]
  output logic [stereo_pkg::PW-1:0]          pos_o,
  output logic [GW-1:0] grp_o
);
  `include "stereo_local.svh"

  localparam int L  = D / F;
  localparam int AW = (F == 1) ? $clog2(MAX_W) : $clog2(MAX_W + 1);
  localparam int DEPTH = (F == 1) ? MAX_W : (MAX_W + 1) * F;
  localparam int MAW = (F == 1) ? AW : AW + GW;   // memory word address {slot, group}
  localparam int TM = ($clog2(L) + 1) / 2;   // latency of a registered minimum tree
  localparam logic [GW-1:0] LAST = GW'(F - 1);

  // ---- tick t+1: registered costs, flags, position ----
  logic [L*CW-1:0] cost_q;
  logic [3:0]      edge_q;
  logic [PW-1:0]            pos_q, pos2_q;
  logic [GW-1:0]            grp_q, grp2_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      cost_q <= cost_i;
      edge_q <= edge_i;
      pos_q  <= clr_i ? POS_NONE : pos_i;
      pos2_q <= clr_i ? POS_NONE : pos_q;
      grp_q  <= grp_i;
      grp2_q <= grp_q;
    end
  end
  logic first_q, last_q;   // the token at t+1 is its pixel's first / last group
  assign first_q = (F == 1) || grp_q == '0;
  assign last_q  = (F == 1) || grp_q == LAST;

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

  // ---- memory addresses ----
  // Slot s + k mod (w + 1), for s <= w and k <= 2 (F > 1).
  function automatic logic [AW-1:0] slot_add(logic [AW-1:0] sa_s, int sa_k, logic [AW-1:0] sa_w);
    logic [AW:0] v;
    v = {1'b0, sa_s} + (AW+1)'(sa_k);
    slot_add = (v > {1'b0, sa_w}) ? AW'(v - {1'b0, sa_w} - (AW+1)'(1)) : v[AW-1:0];
  endfunction
  logic [3*MAW-1:0] raddr;     // path memories: B, C, E words of the token read this tick
  logic [3*AW-1:0]  mraddr;    // minima memories: B, C, E of the token arriving this tick
  logic [MAW-1:0]   waddr;     // word of the token at t+2
  logic [AW-1:0]    mwaddr;    // slot (column) of the pixel whose minima are written
  logic [AW-1:0]    slot2_q;   // slot of the token at t+2 (F > 1)
  logic [AW-1:0]    slot_tm;   // slot of the minima tree's output token

  if (F == 1) begin : g_addr_col
    // Column of the predecessor of pos_i: x-1 (B), x (C), x+1 (E); wrapped reads are masked later.
    assign raddr  = {pos_i[YW +: AW] + AW'(1), pos_i[YW +: AW], pos_i[YW +: AW] - AW'(1)};
    assign mraddr = raddr;
    assign waddr  = pos2_q[YW +: AW];
    assign slot2_q = pos2_q[YW +: AW];
  end else begin : g_addr_slot
    // slot_ah_q: slot of the token one tick ahead (grp_ah_i); +1 per pixel, mod W+1.
    logic [AW-1:0] slot_ah_q, slot_i_q, slot1_q, slot2r_q;
    logic [AW-1:0] wrap;
    assign wrap = AW'(cfg_i[C_WIDTH +: XW]);  // slot W is the last (W + 1 slots)
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        if (clr_i) slot_ah_q <= '0;
        else if (grp_ah_i == LAST) slot_ah_q <= (slot_ah_q == wrap) ? '0 : slot_ah_q + AW'(1);
        slot_i_q <= slot_ah_q;   // slot of the token arriving at t (pos_i)
        slot1_q  <= slot_i_q;
        slot2r_q <= slot1_q;
      end
    end
    // B at the token's own slot, C at the next, E at the one after (mod W + 1).
    assign raddr = {slot_add(slot_ah_q, 2, wrap), grp_ah_i, slot_add(slot_ah_q, 1, wrap), grp_ah_i,
                    slot_ah_q, grp_ah_i};
    assign mraddr = {slot_add(slot_i_q, 2, wrap), slot_add(slot_i_q, 1, wrap), slot_i_q};
    assign waddr  = {slot2r_q, grp2_q};
    assign slot2_q = slot2r_q;
  end

  // ---- previous-row memories of paths B (r=0), C (r=1), E (r=2) ----
  logic [3*L*LW-1:0] lq;          // L(q, group) per path, valid at t+1
  logic [3*LW-1:0]   lq_lo, lq_hi; // L(q, g*L - 1), L(q, g*L + L) per path
  logic [3*LW-1:0]   mq;          // their minima
  logic [3*L*LW-1:0] lbce_q;      // L(p, group) of B, C, E registered at t+2
  logic [3*LW-1:0]   min_new;     // group minima of lbce_q, TM ticks later

  // Slot and group of min_new: delayed by TM ticks.
  logic [GW-1:0] grp_tm;
  stereo_delay #(.W(AW + GW), .N(TM)) u_slot_m (
    .clk_i, .en_i, .d_i({slot2_q, grp2_q}), .q_o({slot_tm, grp_tm})
  );

  for (genvar r = 0; r < 3; r++) begin : g_path
    logic [L*LW-1:0] mem [DEPTH];
    logic [L*LW-1:0] rdata_q;
    always_ff @(posedge clk_i) begin
      if (en_i) rdata_q <= mem[raddr[r*MAW +: MAW]];
    end
    always_ff @(posedge clk_i) begin
      if (en_i) mem[waddr] <= lbce_q[r*L*LW +: L*LW];
    end
    if (F == 1) begin : g_direct
      assign lq[r*L*LW +: L*LW] = rdata_q;
      assign lq_lo[r*LW +: LW] = '0;
      assign lq_hi[r*LW +: LW] = '0;
    end else begin : g_ahead
      // rdata_q is the next token's word (read one tick ahead); its first value is the upper
      // neighbour of this token's group. The lower neighbour is the last value of the previous
      // token's word.
      logic [L*LW-1:0] rd2_q;
      logic [LW-1:0]   lo_q;
      always_ff @(posedge clk_i) begin
        if (en_i) begin
          rd2_q <= rdata_q;
          lo_q  <= rd2_q[(L-1)*LW +: LW];
        end
      end
      assign lq[r*L*LW +: L*LW] = rd2_q;
      assign lq_lo[r*LW +: LW] = lo_q;
      assign lq_hi[r*LW +: LW] = rdata_q[0 +: LW];
    end

    stereo_min_tree #(.N(L), .W(LW), .REG_EVERY(2)) u_min (
      .clk_i, .en_i,
      .val_i(lbce_q[r*L*LW +: L*LW]),
      .min_o(min_new[r*LW +: LW]),
      .idx_o()
    );
  end

  // The pixel's minima: running minimum over its groups (F > 1), written with the last group.
  logic [3*LW-1:0] min_px;
  logic            min_we;
  if (F == 1) begin : g_min_direct
    assign min_px = min_new;
    assign min_we = 1'b1;
    assign mwaddr = slot_tm;
  end else begin : g_min_run
    logic [3*LW-1:0] run_q;
    for (genvar r = 0; r < 3; r++) begin : g_run
      logic [LW-1:0] a, b;
      assign a = run_q[r*LW +: LW];
      assign b = min_new[r*LW +: LW];
      assign min_px[r*LW +: LW] = (grp_tm == '0 || b < a) ? b : a;
    end
    always_ff @(posedge clk_i) begin
      if (en_i) run_q <= min_px;
    end
    assign min_we = grp_tm == LAST;
    assign mwaddr = slot_tm;
  end

  // Minima memories: B, C and E are read at different slots, so one each.
  logic [LW-1:0] mrd_b_q, mrd_c_q, mrd_e_q;
  logic [LW-1:0] mmem_b [(F == 1) ? MAX_W : MAX_W + 1];
  logic [LW-1:0] mmem_c [(F == 1) ? MAX_W : MAX_W + 1];
  logic [LW-1:0] mmem_e [(F == 1) ? MAX_W : MAX_W + 1];
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      mrd_b_q <= mmem_b[mraddr[0 +: AW]];
      mrd_c_q <= mmem_c[mraddr[AW +: AW]];
      mrd_e_q <= mmem_e[mraddr[2*AW +: AW]];
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i && min_we) begin
      mmem_b[mwaddr] <= min_px[0 +: LW];
      mmem_c[mwaddr] <= min_px[LW +: LW];
      mmem_e[mwaddr] <= min_px[2*LW +: LW];
    end
  end
  assign mq = {mrd_e_q, mrd_c_q, mrd_b_q};

  // ---- tick t+1: path values ----
  // Path A: ring of F slots of L values, L_A(p-1, .) of the group at t+1 in slot 0; the new values
  // enter slot F-1 (so at t+2 they are in slot F-1).
  logic [D*LW-1:0] la_ring;
  logic [L*LW-1:0] la_d;
  logic [LW-1:0]   ma;            // m(p-1) for the token at t+1
  logic [LW-1:0]   la_lo, la_hi;  // L_A(p-1, g*L - 1), L_A(p-1, g*L + L)
  logic [LW-1:0]   amin_run;      // running minimum of L_A(p, .) over the groups so far
  logic [LW-1:0]   amin_q;        // amin_run of the last tick: m(p-1) when the token is a first group
  for (genvar s = 0; s < F - 1; s++) begin : g_arot
    always_ff @(posedge clk_i) begin
      if (en_i) la_ring[s*L*LW +: L*LW] <= la_ring[(s+1)*L*LW +: L*LW];
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i) la_ring[(F-1)*L*LW +: L*LW] <= la_d;
  end
  logic [LW-1:0] amin_grp;
  logic [$clog2(L)-1:0] amin_idx_unused;
  stereo_min_tree #(.N(L), .W(LW), .REG_EVERY(0)) u_min_a (
    .clk_i, .en_i,
    .val_i(la_d),
    .min_o(amin_grp),
    .idx_o(amin_idx_unused)
  );
  if (F == 1) begin : g_a_plain
    assign ma = amin_q;
    assign la_lo = '0;
    assign la_hi = '0;
    assign amin_run = amin_grp;
  end else begin : g_a_fold
    logic [LW-1:0] mhold_q, alo_q;
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        if (first_q) mhold_q <= amin_q;
        alo_q <= la_ring[(L-1)*LW +: LW];
      end
    end
    assign ma = first_q ? amin_q : mhold_q;
    assign la_lo = alo_q;
    assign la_hi = la_ring[L*LW +: LW];
    assign amin_run = (first_q || amin_grp < amin_q) ? amin_grp : amin_q;
  end
  always_ff @(posedge clk_i) begin
    if (en_i) amin_q <= amin_run;
  end

  logic [3*L*LW-1:0] lbce_d;
  // Path A's step in the plain form: the saturating form (B, C, E) would save 1.5 k LUTs at D64 but
  // puts the subtraction of the minimum first, lengthening path A's one-clock loop from 33 to 36
  // logic levels (stereo_aggregate alone, yosys synth_xilinx -family xc6s).
  stereo_sgm_step #(.N(L), .SATURATE(1'b0)) u_step_a (
    .prev_i(la_ring[0 +: L*LW]), .lo_i(la_lo), .lo_ok_i(!first_q), .hi_i(la_hi), .hi_ok_i(!last_q),
    .min_i(ma), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]), .p2_i(p2e[0 +: 8]),
    .inside_i(left_ok), .out_o(la_d)
  );
  stereo_sgm_step #(.N(L), .SATURATE(1'b1)) u_step_b (
    .prev_i(lq[0 +: L*LW]), .lo_i(lq_lo[0 +: LW]), .lo_ok_i(!first_q), .hi_i(lq_hi[0 +: LW]),
    .hi_ok_i(!last_q), .min_i(mq[0 +: LW]), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]),
    .p2_i(p2e[8 +: 8]), .inside_i(row_ok && left_ok), .out_o(lbce_d[0 +: L*LW])
  );
  stereo_sgm_step #(.N(L), .SATURATE(1'b1)) u_step_c (
    .prev_i(lq[L*LW +: L*LW]), .lo_i(lq_lo[LW +: LW]), .lo_ok_i(!first_q), .hi_i(lq_hi[LW +: LW]),
    .hi_ok_i(!last_q), .min_i(mq[LW +: LW]), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]),
    .p2_i(p2e[16 +: 8]), .inside_i(row_ok), .out_o(lbce_d[L*LW +: L*LW])
  );
  stereo_sgm_step #(.N(L), .SATURATE(1'b1)) u_step_e (
    .prev_i(lq[2*L*LW +: L*LW]), .lo_i(lq_lo[2*LW +: LW]), .lo_ok_i(!first_q),
    .hi_i(lq_hi[2*LW +: LW]), .hi_ok_i(!last_q), .min_i(mq[2*LW +: LW]), .cost_i(cost_q),
    .p1_i(cfg_i[C_P1 +: 7]), .p2_i(p2e[24 +: 8]), .inside_i(row_ok && right_ok),
    .out_o(lbce_d[2*L*LW +: L*LW])
  );

  always_ff @(posedge clk_i) begin
    if (en_i) lbce_q <= lbce_d;
  end

  // ---- tick t+2: S = L_A + L_B + L_C + L_E ----
  logic [L*LW-1:0] la_new;   // L_A of the token at t+2
  assign la_new = la_ring[(F-1)*L*LW +: L*LW];
  for (genvar d = 0; d < L; d++) begin : g_sum
    logic [SW-1:0] ab, ce;
    assign ab = SW'(la_new[d*LW +: LW]) + SW'(lbce_q[d*LW +: LW]);
    assign ce = SW'(lbce_q[(L + d)*LW +: LW]) + SW'(lbce_q[(2*L + d)*LW +: LW]);
    always_ff @(posedge clk_i) begin
      if (en_i) sum_o[d*SW +: SW] <= ab + ce;
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      pos_o <= clr_i ? POS_NONE : pos2_q;
      grp_o <= grp2_q;
    end
  end

`ifndef SYNTHESIS
  // No path value exceeds N + P2 (spec section 5: 9 bits suffice). Not in a frame's start step:
  // what the stages compute then is dropped (and after reset the registers hold no pixel yet).
  logic [LW-1:0] bound;
  assign bound = LW'(NB) + LW'(cfg_i[C_P2 +: 8]);
  always_ff @(posedge clk_i) begin
    if (en_i && !clr_i && pos_in_frame(pos_q, cfg_i[C_HEIGHT +: (YW-1)])) begin
      for (int d = 0; d < L; d++) begin
        assert (la_d[d*LW +: LW] <= bound)
          else $error("path A overflow at d=%0d, pixel (%0d, %0d)", 32'(grp_q) * L + d,
                      pos_q[YW +: XW], $signed(pos_q[0 +: YW]));
        for (int r = 0; r < 3; r++) begin
          assert (lbce_d[(r*L + d)*LW +: LW] <= bound)
            else $error("path %0d overflow at d=%0d, pixel (%0d, %0d)", r, 32'(grp_q) * L + d,
                        pos_q[YW +: XW], $signed(pos_q[0 +: YW]));
        end
      end
    end
  end
`endif
endmodule

// SPDX-License-Identifier: Apache-2.0
// Stage "aggregate" (spec section 5): the four SGM paths A (from the left), B (top-left), C (top),
// E (top-right) in one raster pass, and their sum S, for one group of L = D/F disparities per tick
// (folding, rtl/README.md "Folding"; F = 1: all D in every tick = step). The previous row of B, C
// and E lives in one block-RAM memory per path (L x 8 bits per word, F words per pixel), their
// minima in one more memory each; path A keeps one pixel in a ring of F slots of L values (the
// group being worked on is always in slot 0). Every register advances per tick (en_i).
//   tick t   : costs of token (p, g) arrive; memories read (F > 1: B, C, E one tick earlier)
//   tick t+1 : costs and previous-row values registered; L computed for all paths
//   tick t+2 : L registered, written back (B, C, E), summed; minima trees start
//   tick t+3 : S registered (outputs)
//   tick t+2+TM : group minima of B, C, E; the pixel's minima (running minimum over the groups)
//                 written to their memories with the last group
// Path A's minimum m(p-1) over all D disparities: F = 1, a combinational tree over L_A(p-1, .)
// and one register (the pipeline's one-clock loop). F > 1 (section "path A" below, rtl/README.md
// "Path A's loop"): m(p) = min(A(p) - m(p-1), P2' + Cmin(p)) with A(p) and Cmin(p) from pipelined
// trees that do not depend on m, so the loop m(p-1) -> m(p) is a subtract, a compare and a mux;
// L_A's terms u without m are computed at tick t, one tick before the step.
// Memory addresses: F = 1, the column (as before folding); F > 1, the raster index mod (W + 1)
// (a slot counter): path B's predecessor of pixel (x, y) is then in the slot that (x, y) itself
// overwrites, C's in the next, E's in the one after, so no value is overwritten before it is read
// however late (in ticks) the pixel before writes back.
// Path values are stereo_pkg::LW = 8 bits (P2 <= 255 - NB, clamped by stereo_top's P2 register;
// spec section 5), sums SW = 10; the overflow check (end of the file) tests each value before it
// is truncated to 8 bits.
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

  // Block RAM packing (rtl/README.md, "Path value width"): with F > 1 the rows are MAX_W + 1 slots
  // of F words. When MAX_W * F is a multiple of 256 (640 x 4 = 2560, 640 x 2 = 1280, the Verilated
  // 1280 x F), slots 0 .. MAX_W - 1 fill whole block-RAM banks and the last slot's F words would
  // take a bank of their own (2564 words: 2048 + 516, the 516 in 1K-deep primitives), so the block
  // RAM holds MAIN = MAX_W * F words and the last slot is F words of registers (selected after the
  // read register: the same read-first timing).
  localparam int MAIN = (F > 1 && (MAX_W * F) % 256 == 0) ? MAX_W * F : DEPTH;
  for (genvar r = 0; r < 3; r++) begin : g_path
    logic [L*LW-1:0] mem [MAIN];
    logic [L*LW-1:0] rdata;   // the word read in the tick before (read register, or the side's)
    if (MAIN == DEPTH) begin : g_ram
      logic [L*LW-1:0] rdata_q;
      always_ff @(posedge clk_i) begin
        if (en_i) rdata_q <= mem[raddr[r*MAW +: MAW]];
      end
      assign rdata = rdata_q;
      always_ff @(posedge clk_i) begin
        if (en_i) mem[waddr] <= lbce_q[r*L*LW +: L*LW];
      end
    end else begin : g_ram_side
      logic [L*LW-1:0] side [F];   // slot MAX_W: words MAIN + g
      logic [L*LW-1:0] main_q, side_q;
      logic            side_q_sel;
      logic [MAW-1:0]  ra;
      assign ra = raddr[r*MAW +: MAW];
      always_ff @(posedge clk_i) begin
        if (en_i) begin
          main_q     <= mem[ra];
          side_q     <= side[ra[GW-1:0]];
          side_q_sel <= ra >= MAW'(MAIN);
        end
      end
      always_ff @(posedge clk_i) begin
        if (en_i && waddr < MAW'(MAIN)) mem[waddr] <= lbce_q[r*L*LW +: L*LW];
      end
      always_ff @(posedge clk_i) begin
        if (en_i && waddr >= MAW'(MAIN)) side[waddr[GW-1:0]] <= lbce_q[r*L*LW +: L*LW];
      end
      assign rdata = side_q_sel ? side_q : main_q;
    end
    if (F == 1) begin : g_direct
      assign lq[r*L*LW +: L*LW] = rdata;
      assign lq_lo[r*LW +: LW] = '0;
      assign lq_hi[r*LW +: LW] = '0;
    end else begin : g_ahead
      // rdata is the next token's word (read one tick ahead); its first value is the upper
      // neighbour of this token's group. The lower neighbour is the last value of the previous
      // token's word.
      logic [L*LW-1:0] rd2_q;
      logic [LW-1:0]   lo_q;
      always_ff @(posedge clk_i) begin
        if (en_i) begin
          rd2_q <= rdata;
          lo_q  <= rd2_q[(L-1)*LW +: LW];
        end
      end
      assign lq[r*L*LW +: L*LW] = rd2_q;
      assign lq_lo[r*LW +: LW] = lo_q;
      assign lq_hi[r*LW +: LW] = rdata[0 +: LW];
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

  // ---- path A ----
  // A ring of NSA slots of L values that rotates by one slot per tick; the new values enter the
  // last slot, so at t+2 they are in slot NSA-1. F = 1: slot 0 = L_A(p-1, .) at t+1. F > 1: F-1
  // slots, slot 0 = L_A(p-1, g) of the token at t (its group one pixel before).
  localparam int NSA = (F == 1) ? 1 : F - 1;
  logic [NSA*L*LW-1:0] la_ring;
  logic [L*LW-1:0]     la_d;      // L_A of the token at t+1
  logic [L*(LW+1)-1:0] la_wide;   // the same before truncation to LW bits (overflow check only)
  for (genvar s = 0; s < NSA - 1; s++) begin : g_arot
    always_ff @(posedge clk_i) begin
      if (en_i) la_ring[s*L*LW +: L*LW] <= la_ring[(s+1)*L*LW +: L*LW];
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i) la_ring[(NSA-1)*L*LW +: L*LW] <= la_d;
  end

  if (F == 1) begin : g_a_plain
    // m(p-1) = the minimum of L_A(p-1, .) over all D, registered: the one-clock loop la_d ->
    // min tree -> amin_q -> step (rtl/README.md, "Path A's loop").
    logic [LW-1:0] amin_grp, amin_q;
    logic [$clog2(L)-1:0] amin_idx_unused;
    stereo_min_tree #(.N(L), .W(LW), .REG_EVERY(0)) u_min_a (
      .clk_i, .en_i,
      .val_i(la_d),
      .min_o(amin_grp),
      .idx_o(amin_idx_unused)
    );
    always_ff @(posedge clk_i) begin
      if (en_i) amin_q <= amin_grp;
    end
    // The plain form: the saturating form (B, C, E) would save 1.5 k LUTs at D64 but puts the
    // subtraction of the minimum first, lengthening the loop from 33 to 36 logic levels.
    stereo_sgm_step #(.N(L), .SATURATE(1'b0)) u_step_a (
      .prev_i(la_ring[0 +: L*LW]), .lo_i({LW{1'b0}}), .lo_ok_i(1'b0), .hi_i({LW{1'b0}}),
      .hi_ok_i(1'b0),
      .min_i(amin_q), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]), .p2_i(p2e[0 +: 8]),
      .inside_i(left_ok), .out_o(la_d), .wide_o(la_wide)
    );
  end else begin : g_a_fold
    // F > 1 (rtl/README.md, "Path A's loop"): with q = p-1, P2' = pixel p's P2 and
    //   u(d) = C(p, d) + min(L(q, d), L(q, d-1) + P1, L(q, d+1) + P1)   (no m in it)
    //   L(p, d) = min(u(d) - m(q), C(p, d) + P2')                          (= spec section 5)
    //   m(p)    = min(A(p) - m(q), P2' + Cmin(p)),  A(p) = min_d u(d), Cmin(p) = min_d C(p, d)
    // (q outside the image: L = C, m(p) = Cmin(p)). u is computed one tick early (tick t, from
    // cost_i and ring slot 0 = L(q, g)), registered, and also fed to a tree with a register
    // inside and a running minimum over the groups: A(p) and Cmin(p) are registered in the tick of
    // p+1's first group at t+1, where m(p) is a subtract, a compare and a multiplexer. The
    // loops: m(p-1) -> m(p) (that) and L(q, g+1) -> L(p, g) (the upper neighbour of the last lane,
    // one tick at F = 2: an add, a compare, the subtract and the minimum with C + P2').
    // Terms of u at tick t: lane 0 of group g > 0 takes the lower neighbour L(q, g*L - 1) (alo_q:
    // slot 0's last value one tick before); the last lane's upper neighbour L(q, g*L + L) is not there yet (F = 2), so
    // its term C(p, g*L + L - 1) + P1 + L(q, g*L + L) (= xb one tick later) is added to the last
    // lane's u at t+1 and, as the tree's input, to lane 0 of the next group's u (so A(p) sees it
    // exactly once).
    localparam int UW = LW + 1;   // u and the terms: C + P1 + L <= 62 + 127 + 255 < 512
    localparam int LA = $clog2(L);
    localparam int KA = (2 * LA - 1) / 4;   // tree levels of A in tick t (0: all in t+1)
    localparam int KC = (LA + 1) / 2;       // tree levels of Cmin in tick t

    logic [L*LW-1:0] lq1;      // tick t: L(q, g) of the token at t
    logic [LW-1:0]   alo_q;    // tick t: L(q, g*L - 1) (the last value of slot 0 one tick before)
    logic            has_lo;   // tick t: g > 0
    logic [UW-1:0]   cp_last_q;   // C(p, g*L + L - 1) + P1 of the token at t+1
    logic [UW-1:0]   xb;          // cp_last_q + L(q', g'*L) with (q', g') the token at t's
                                  // predecessor: the upper-neighbour term of the token at t+1's
                                  // last lane, and the lower cross term of the token at t
    assign lq1    = la_ring[0 +: L*LW];
    assign has_lo = grp_i != '0;
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        alo_q     <= lq1[(L-1)*LW +: LW];
        cp_last_q <= UW'(cost_i[(L-1)*CW +: CW]) + UW'(cfg_i[C_P1 +: 7]);
      end
    end
    assign xb = cp_last_q + UW'(lq1[0 +: LW]);

    // ---- tick t: u of the token at t ----
    logic [L*UW-1:0] u;        // u(g*L + j) without the last lane's upper neighbour
    logic [L*UW-1:0] ua;       // the tree's inputs: u, lane 0 with xb when g > 0
    logic [L*UW-1:0] u_q;      // u at t+1
    for (genvar j = 0; j < L; j++) begin : g_u
      logic [LW-1:0] lo, hi, nb;
      logic          lo_ok, hi_ok;
      logic [UW-1:0] cs, cp, z;
      if (j >= 1) begin : g_lo_in
        assign lo = lq1[(j-1)*LW +: LW];
        assign lo_ok = 1'b1;
      end else begin : g_lo_edge
        assign lo = alo_q;
        assign lo_ok = has_lo;
      end
      if (j <= L - 2) begin : g_hi_in
        assign hi = lq1[(j+1)*LW +: LW];
        assign hi_ok = 1'b1;
      end else begin : g_hi_edge
        assign hi = '0;
        assign hi_ok = 1'b0;
      end
      always_comb begin
        if (lo_ok && hi_ok) nb = (hi < lo) ? hi : lo;
        else if (lo_ok) nb = lo;
        else nb = hi;
      end
      assign cs = UW'(cost_i[j*CW +: CW]) + UW'(lq1[j*LW +: LW]);
      assign cp = UW'(cost_i[j*CW +: CW]) + UW'(cfg_i[C_P1 +: 7]);
      assign z  = cp + UW'(nb);
      assign u[j*UW +: UW] = ((lo_ok || hi_ok) && z < cs) ? z : cs;
      if (j == 0) begin : g_ua_x
        // xb joins the early term cs, not u: no extra level on the tree's input.
        logic [UW-1:0] csx;
        assign csx = (has_lo && xb < cs) ? xb : cs;
        assign ua[0 +: UW] = (z < csx) ? z : csx;
      end else begin : g_ua
        assign ua[j*UW +: UW] = u[j*UW +: UW];
      end
    end
    always_ff @(posedge clk_i) begin
      if (en_i) u_q <= u;
    end

    // ---- trees: A and Cmin of the token at t, finished at t+1, running minima over the groups ----
    logic [UW-1:0] a_grp, arun_d, arun_q;   // arun_q: A(p) in the tick of p+1's first group at t+1
    logic [CW-1:0] c_grp, crun_d, crun_q;   // the same for Cmin(p)
    logic [LA-1:0] a_idx_unused, c_idx_unused;
    if (KA == 0) begin : g_ta_late
      // The whole tree at t+1, on u_q (lane 0 with its xb of tick t).
      logic [UW-1:0] ua0_q;
      always_ff @(posedge clk_i) begin
        if (en_i) ua0_q <= ua[0 +: UW];
      end
      stereo_min_tree #(.N(L), .W(UW), .REG_EVERY(0)) u_tree_a (
        .clk_i, .en_i, .val_i({u_q[L*UW-1:UW], ua0_q}), .min_o(a_grp), .idx_o(a_idx_unused)
      );
    end else begin : g_ta_split
      stereo_min_tree #(.N(L), .W(UW), .REG_AT(KA)) u_tree_a (
        .clk_i, .en_i, .val_i(ua), .min_o(a_grp), .idx_o(a_idx_unused)
      );
    end
    stereo_min_tree #(.N(L), .W(CW), .REG_AT(KC)) u_tree_c (
      .clk_i, .en_i, .val_i(cost_i), .min_o(c_grp), .idx_o(c_idx_unused)
    );
    assign arun_d = (first_q || a_grp < arun_q) ? a_grp : arun_q;
    assign crun_d = (first_q || c_grp < crun_q) ? c_grp : crun_q;
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        arun_q <= arun_d;
        crun_q <= crun_d;
      end
    end

    // ---- tick t+1: m(p-1) and the token's L_A ----
    logic [7:0]    p2a_q;      // P2' of the token at t+2 (= of p-1 in p's first group)
    logic          ina_q;      // the same token's predecessor lies inside the image
    logic [LW-1:0] mhold_q;    // m(p-1) for the groups of p after the first
    logic [UW-1:0] m_a, m_b, m_px;
    logic [LW-1:0] ma;         // m(p-1) for the token at t+1
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        p2a_q   <= p2e[0 +: 8];
        ina_q   <= left_ok;
        mhold_q <= ma;
      end
    end
    assign m_a  = arun_q - UW'(mhold_q);
    assign m_b  = UW'(p2a_q) + UW'(crun_q);
    assign m_px = !ina_q ? UW'(crun_q) : (m_b < m_a) ? m_b : m_a;
    assign ma   = first_q ? LW'(m_px) : mhold_q;

    for (genvar j = 0; j < L; j++) begin : g_l
      logic [UW-1:0] uf, r, c2, best;
      if (j == L - 1) begin : g_uf_hi
        assign uf = (!last_q && xb < u_q[j*UW +: UW]) ? xb : u_q[j*UW +: UW];
      end else begin : g_uf
        assign uf = u_q[j*UW +: UW];
      end
      assign r    = uf - UW'(ma);
      assign c2   = UW'(cost_q[j*CW +: CW]) + UW'(p2e[0 +: 8]);
      assign best = (c2 < r) ? c2 : r;
      assign la_wide[j*(LW+1) +: LW+1] = left_ok ? (LW+1)'(best) : (LW+1)'(cost_q[j*CW +: CW]);
      assign la_d[j*LW +: LW] = la_wide[j*(LW+1) +: LW];
    end
  end

  logic [3*L*LW-1:0] lbce_d;
  logic [3*L*(LW+1)-1:0] lbce_wide;   // before truncation to LW bits (overflow check only)
  stereo_sgm_step #(.N(L), .SATURATE(1'b1)) u_step_b (
    .prev_i(lq[0 +: L*LW]), .lo_i(lq_lo[0 +: LW]), .lo_ok_i(!first_q), .hi_i(lq_hi[0 +: LW]),
    .hi_ok_i(!last_q), .min_i(mq[0 +: LW]), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]),
    .p2_i(p2e[8 +: 8]), .inside_i(row_ok && left_ok), .out_o(lbce_d[0 +: L*LW]),
    .wide_o(lbce_wide[0 +: L*(LW+1)])
  );
  stereo_sgm_step #(.N(L), .SATURATE(1'b1)) u_step_c (
    .prev_i(lq[L*LW +: L*LW]), .lo_i(lq_lo[LW +: LW]), .lo_ok_i(!first_q), .hi_i(lq_hi[LW +: LW]),
    .hi_ok_i(!last_q), .min_i(mq[LW +: LW]), .cost_i(cost_q), .p1_i(cfg_i[C_P1 +: 7]),
    .p2_i(p2e[16 +: 8]), .inside_i(row_ok), .out_o(lbce_d[L*LW +: L*LW]),
    .wide_o(lbce_wide[L*(LW+1) +: L*(LW+1)])
  );
  stereo_sgm_step #(.N(L), .SATURATE(1'b1)) u_step_e (
    .prev_i(lq[2*L*LW +: L*LW]), .lo_i(lq_lo[2*LW +: LW]), .lo_ok_i(!first_q),
    .hi_i(lq_hi[2*LW +: LW]), .hi_ok_i(!last_q), .min_i(mq[2*LW +: LW]), .cost_i(cost_q),
    .p1_i(cfg_i[C_P1 +: 7]), .p2_i(p2e[24 +: 8]), .inside_i(row_ok && right_ok),
    .out_o(lbce_d[2*L*LW +: L*LW]), .wide_o(lbce_wide[2*L*(LW+1) +: L*(LW+1)])
  );

  always_ff @(posedge clk_i) begin
    if (en_i) lbce_q <= lbce_d;
  end

  // ---- tick t+2: S = L_A + L_B + L_C + L_E ----
  logic [L*LW-1:0] la_new;   // L_A of the token at t+2
  assign la_new = la_ring[(NSA-1)*L*LW +: L*LW];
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
  // No path value exceeds N + P2 (spec section 5), and none exceeds 255, i.e. the 8-bit value
  // (LW) is the value: both checked on the value BEFORE its truncation to LW bits (la_wide,
  // lbce_wide), since a wrapped value would pass "<= bound". With the P2 register's clamp
  // (P2 <= 255 - NB) the second follows from the first; a P2 above it (planted by
  // RtlSva.PathValueOverflowFiresWithAnUnclampedP2) breaks it. Not in a frame's start step: what
  // the stages compute then is dropped (and after reset the registers hold no pixel yet).
  logic [LW+1:0] bound;
  assign bound = (LW+2)'(NB) + (LW+2)'(cfg_i[C_P2 +: 8]);
  function automatic logic fits(logic [LW:0] fv, logic [LW+1:0] fb);
    fits = ((LW+2)'(fv) <= fb) && !fv[LW];
  endfunction
  always_ff @(posedge clk_i) begin
    if (en_i && !clr_i && pos_in_frame(pos_q, cfg_i[C_HEIGHT +: (YW-1)])) begin
      for (int d = 0; d < L; d++) begin
        assert (fits(la_wide[d*(LW+1) +: LW+1], bound))
          else $error("path value overflow: path A %0d at d=%0d, pixel (%0d, %0d), bound %0d",
                      la_wide[d*(LW+1) +: LW+1], 32'(grp_q) * L + d, pos_q[YW +: XW],
                      $signed(pos_q[0 +: YW]), bound);
        for (int r = 0; r < 3; r++) begin
          assert (fits(lbce_wide[(r*L + d)*(LW+1) +: LW+1], bound))
            else $error("path value overflow: path %0d %0d at d=%0d, pixel (%0d, %0d), bound %0d",
                        r, lbce_wide[(r*L + d)*(LW+1) +: LW+1], 32'(grp_q) * L + d,
                        pos_q[YW +: XW], $signed(pos_q[0 +: YW]), bound);
        end
      end
    end
  end
`endif
endmodule

// SPDX-License-Identifier: Apache-2.0
// Stage "select" (spec section 6): winner d* (smallest minimiser of S), uniqueness against the
// best rival |d - d*| >= 2, and the left-right check against the right image's winners found on
// the diagonal of the volume by a systolic chain of D (value, d) registers. S arrives in F groups
// of L = D/F disparities, one per tick (folding, rtl/README.md "Folding"; F = 1: all of S in every
// tick = step):
//   tick t          : group g of pixel p arrives; winner tree (L lanes) starts; the chain's
//                     stages of group g take S(p, k) at stage k
//   tick t+TW       : the group's winner; running winner over the groups (final with group F-1)
//   tick t0+F-1+TW  : (t0 = the tick of p's group 0) d* final; second pass over the groups (S
//                     delayed): rival tree (L lanes) on S masked around d*, S(d*-1), S(d*+1)
//   tick t0+2(F-1)+2TW : running rival final: uniqueness; the pixel's record is complete
//   per pixel (the tick of the pixel's last group, "px"): the record delayed to the
//                     left-right check D pixels later, dR(x - d*) final for every d*: check;
//                     d*, validity and the three costs for the sub-pixel fit registered (outputs)
// The chain is a ring of F slots of L stages that rotates by one slot per tick, so that the group
// being worked on is always in slot 0 (no multiplexer); the first stage of a group takes over from
// the last stage of the group before as it was before that group's update (carry register).
module stereo_select
#(
  parameter int D  = 64,
  parameter int F  = 1,
  parameter int GW = (F > 1) ? $clog2(F) : 1
) (
  input  logic          clk_i,
  input  logic          en_i,     // tick
  input  logic          clr_i,
  input  logic [stereo_pkg::CFGW-1:0]          cfg_i,
  input  logic [(D/F)*stereo_pkg::SW-1:0] sum_i,
  input  logic [stereo_pkg::PW-1:0]          pos_i,
  input  logic [GW-1:0] grp_i,
  output logic [$clog2(D)-1:0] dstar_o,
  output logic          valid_o,
  output logic [stereo_pkg::SW-1:0] sm_o,
  output logic [stereo_pkg::SW-1:0] s0_o,
  output logic [stereo_pkg::SW-1:0] sp_o,
  output logic [stereo_pkg::PW-1:0]          pos_o
);
  `include "stereo_local.svh"

  localparam int L  = D / F;
  localparam int IW = $clog2(D);
  localparam int LIW = $clog2(L);
  localparam int TW = (LIW + 1) / 2;       // latency of a registered tree (L lanes)
  localparam int RW = IW + 3 * SW + 1;     // delayed record: d*, sm, s0, sp, unique
  localparam logic [GW-1:0] LAST = GW'(F - 1);
  // The record is complete 2(F-1) + 2TW ticks after the pixel's group 0; it is taken at the
  // KS-th pixel tick after the pixel's own and delayed DL more pixels to the check (D pixels).
  localparam int KS = 1 + (2 * TW + F - 1) / F;
  localparam int DL = D - KS;

  // Pixel tick: the token of this tick is its pixel's last group; the per-pixel registers (the
  // record delay, the right winners' history, the outputs) advance then. px_clr: a frame start in
  // this tick or since the last pixel tick.
  logic px, px_clr;
  if (F == 1) begin : g_px1
    assign px = en_i;
    assign px_clr = clr_i;
  end else begin : g_pxf
    logic clr_pend_q;
    assign px = en_i && grp_i == LAST;
    assign px_clr = clr_i || clr_pend_q;
    always_ff @(posedge clk_i) begin
      if (en_i) clr_pend_q <= px_clr && !px;
    end
  end

  // Full disparity of lane j of group g.
  function automatic logic [IW-1:0] dis(logic [GW-1:0] di_g, int di_j);
    if (F == 1) dis = IW'(di_j);
    else dis = IW'({di_g, LIW'(di_j)});
  endfunction

  // ---- winner: tree over the group, running minimum over the groups ----
  logic [SW-1:0]  gmin;
  logic [LIW-1:0] gidx;
  stereo_min_tree #(.N(L), .W(SW), .REG_EVERY(2)) u_win (
    .clk_i, .en_i, .val_i(sum_i), .min_o(gmin), .idx_o(gidx)
  );
  logic [GW-1:0] grp_w;   // group of the tree's output
  logic [SW-1:0] s0_w;    // running winner (final when grp_w == LAST)
  logic [IW-1:0] dstar_w;
  if (F == 1) begin : g_win1
    assign grp_w = '0;
    assign s0_w = gmin;
    assign dstar_w = IW'(gidx);
  end else begin : g_winf
    logic [SW-1:0] bv_q;
    logic [IW-1:0] bd_q;
    logic          take;
    stereo_delay #(.W(GW), .N(TW)) u_gw (.clk_i, .en_i, .d_i(grp_i), .q_o(grp_w));
    // Groups come in increasing d: a tie keeps the earlier (smaller) winner.
    assign take = grp_w == '0 || gmin < bv_q;
    assign s0_w = take ? gmin : bv_q;
    assign dstar_w = take ? IW'({grp_w, gidx}) : bd_q;
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        bv_q <= s0_w;
        bd_q <= dstar_w;
      end
    end
  end

  // ---- second pass: S delayed until d* is final ----
  logic [L*SW-1:0] s_w;
  logic [GW-1:0]   grp_2;   // group of s_w
  stereo_delay #(.W(L*SW), .N(F - 1 + TW)) u_sd (.clk_i, .en_i, .d_i(sum_i), .q_o(s_w));
  logic [IW-1:0] dsel;      // d* of the pixel in the second pass
  logic [SW-1:0] s0_sel;
  if (F == 1) begin : g_sel1
    assign grp_2 = '0;
    assign dsel = dstar_w;
    assign s0_sel = s0_w;
  end else begin : g_self
    logic [IW-1:0] dh_q;
    logic [SW-1:0] s0h_q;
    stereo_delay #(.W(GW), .N(F - 1 + TW)) u_g2 (.clk_i, .en_i, .d_i(grp_i), .q_o(grp_2));
    assign dsel = grp_2 == '0 ? dstar_w : dh_q;
    assign s0_sel = grp_2 == '0 ? s0_w : s0h_q;
    always_ff @(posedge clk_i) begin
      if (en_i && grp_2 == '0) begin
        dh_q  <= dstar_w;
        s0h_q <= s0_w;
      end
    end
  end

  // ---- rival (uniqueness) and neighbours of the winner ----
  logic [L*SW-1:0] masked;
  logic [SW-1:0]   sm_g, sp_g;     // S(d*-1), S(d*+1) when in this group, else 0
  always_comb begin
    sm_g = '0;
    sp_g = '0;
    for (int j = 0; j < L; j++) begin
      if ({1'b0, dis(grp_2, j)} + (IW+1)'(1) < (IW+1)'(D) && dsel == dis(grp_2, j) + IW'(1))
        sm_g = s_w[j*SW +: SW];
      if (dis(grp_2, j) >= IW'(1) && dsel == dis(grp_2, j) - IW'(1)) sp_g = s_w[j*SW +: SW];
    end
  end
  for (genvar j = 0; j < L; j++) begin : g_mask
    logic near;
    logic [IW-1:0] d;
    assign d = dis(grp_2, j);
    assign near = (dsel == d) || ((d >= IW'(1)) && (dsel == d - IW'(1))) ||
                  (({1'b0, d} + (IW+1)'(1) < (IW+1)'(D)) && (dsel == d + IW'(1)));
    assign masked[j*SW +: SW] = near ? '1 : s_w[j*SW +: SW];
  end
  logic [SW-1:0] sm_w, sp_w;   // final with the second pass's last group
  if (F == 1) begin : g_nb1
    assign sm_w = sm_g;
    assign sp_w = sp_g;
  end else begin : g_nbf
    logic [SW-1:0] sm_q, sp_q;
    logic in_sm, in_sp;
    // d* - 1 and d* + 1 lie in this group.
    assign in_sm = dsel != '0 && (dsel - IW'(1)) >> LIW == IW'(grp_2);
    assign in_sp = {1'b0, dsel} + (IW+1)'(1) < (IW+1)'(D) && (dsel + IW'(1)) >> LIW == IW'(grp_2);
    assign sm_w = in_sm ? sm_g : (grp_2 == '0 ? '0 : sm_q);
    assign sp_w = in_sp ? sp_g : (grp_2 == '0 ? '0 : sp_q);
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        sm_q <= sm_w;
        sp_q <= sp_w;
      end
    end
  end
  logic [SW-1:0]  r_min;
  logic [LIW-1:0] r_idx_unused;
  stereo_min_tree #(.N(L), .W(SW), .REG_EVERY(2)) u_rival (
    .clk_i, .en_i, .val_i(masked), .min_o(r_min), .idx_o(r_idx_unused)
  );
  logic [SW-1:0] s2_w;       // running rival (final when grp_r == LAST)
  logic [GW-1:0] grp_r;
  if (F == 1) begin : g_riv1
    assign grp_r = '0;
    assign s2_w = r_min;
  end else begin : g_rivf
    logic [SW-1:0] s2_q;
    stereo_delay #(.W(GW), .N(TW)) u_gr (.clk_i, .en_i, .d_i(grp_2), .q_o(grp_r));
    assign s2_w = (grp_r == '0 || r_min < s2_q) ? r_min : s2_q;
    always_ff @(posedge clk_i) begin
      if (en_i) s2_q <= s2_w;
    end
  end
  // Winner record delayed along the rival tree.
  logic [IW+3*SW-1:0] wr;
  stereo_delay #(.W(IW+3*SW), .N(TW)) u_wr (
    .clk_i, .en_i, .d_i({dsel, sm_w, s0_sel, sp_w}), .q_o(wr)
  );
  // Uniqueness: invalid when 100 * S(d*) > (100 - U) * S2.
  logic [17:0] lhs, rhs;
  logic        unique_d;
  assign lhs = 18'(wr[SW +: SW]) * 18'd100;
  assign rhs = 18'(s2_w) * (18'd100 - 18'(cfg_i[C_UNIQ +: 7]));
  assign unique_d = (cfg_i[C_UNIQ +: 7] == 7'd0) || !(lhs > rhs);

  // Record taken when complete (F = 1: every tick), then delayed DL pixels to the left-right
  // check (a shift register: SRL primitives on the FPGA).
  logic [RW-1:0] rec_c, rec;
  always_ff @(posedge clk_i) begin
    if (en_i && grp_r == LAST) rec_c <= {wr, unique_d};
  end
  stereo_delay #(.W(RW), .N(DL)) u_rec (.clk_i, .en_i(px), .d_i(rec_c), .q_o(rec));
  logic [IW-1:0] dstar_l;
  logic          unique_l;
  assign dstar_l  = rec[RW-1 -: IW];
  assign unique_l = rec[0];

  // ---- right winners on the diagonal: stage k holds right pixel x - k with d <= k seen ----
  // ch_v/ch_d: the ring, slot 0 (stages g*L .. g*L+L-1 of this tick's group g) first.
  logic [D*SW-1:0] ch_v;
  logic [D*IW-1:0] ch_d;
  logic [L*SW-1:0] nv;   // the group's stages after this tick
  logic [L*IW-1:0] nd;
  logic [SW-1:0]   cv_q; // stage g*L - 1 before its update (the group before's last stage)
  logic [IW-1:0]   cd_q;
  for (genvar j = 0; j < L; j++) begin : g_chain
    logic [SW-1:0] pv;   // stage k-1 of the last pixel
    logic [IW-1:0] pd;
    logic [IW-1:0] k;
    logic          take;
    assign k = dis(grp_i, j);
    if (j > 0) begin : g_in
      assign pv = ch_v[(j-1)*SW +: SW];
      assign pd = ch_d[(j-1)*IW +: IW];
    end else begin : g_first
      assign pv = cv_q;
      assign pd = cd_q;
    end
    // Stage 0 always takes S(x, 0); stage k > 0 when x >= k and S(x, k) beats stage k-1.
    assign take = (k == '0) || ((pos_i[YW +: XW] >= XW'(k)) && (sum_i[j*SW +: SW] < pv));
    assign nv[j*SW +: SW] = take ? sum_i[j*SW +: SW] : pv;
    assign nd[j*IW +: IW] = take ? k : pd;
  end
  if (F == 1) begin : g_carry1
    assign cv_q = '0;
    assign cd_q = '0;
  end else begin : g_carryf
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        cv_q <= ch_v[(L-1)*SW +: SW];
        cd_q <= ch_d[(L-1)*IW +: IW];
      end
    end
  end
  for (genvar s = 0; s < F - 1; s++) begin : g_crot
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        ch_v[s*L*SW +: L*SW] <= ch_v[(s+1)*L*SW +: L*SW];
        ch_d[s*L*IW +: L*IW] <= ch_d[(s+1)*L*IW +: L*IW];
      end
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      ch_v[(F-1)*L*SW +: L*SW] <= nv;
      ch_d[(F-1)*L*IW +: L*IW] <= nd;
    end
  end
  // Final right winners: hist[0] = dR(x - D), hist[j] = dR(x - D - j) in the pixel tick of x.
  logic [D*IW-1:0] hist;
  if (F == 1) begin : g_fin1
    assign hist[0 +: IW] = ch_d[(D-1)*IW +: IW];
  end else begin : g_finf
    logic [IW-1:0] fin_q;   // stage D-1 after the last pixel tick: dR(x - 1 - (D-1))
    always_ff @(posedge clk_i) begin
      if (px) fin_q <= nd[(L-1)*IW +: IW];
    end
    assign hist[0 +: IW] = fin_q;
  end
  for (genvar j = 1; j < D; j++) begin : g_hist
    logic [IW-1:0] q;
    always_ff @(posedge clk_i) begin
      if (px) q <= hist[(j-1)*IW +: IW];
    end
    assign hist[j*IW +: IW] = q;
  end

  // ---- left-right check of pixel pos_i - D ----
  logic [PW-1:0] pos_l;
  assign pos_l = pos_back(pos_i, 0, D, cfg_i[C_WIDTH +: XW]);
  logic [IW-1:0] dr;
  always_comb begin
    dr = '0;
    for (int j = 0; j < D; j++) begin
      if (dstar_l == IW'(j)) dr = hist[j*IW +: IW];
    end
  end
  logic [IW:0] diff;
  logic        lr_ok;
  assign diff  = (dr > dstar_l) ? {1'b0, dr - dstar_l} : {1'b0, dstar_l - dr};
  assign lr_ok = !cfg_i[C_LR_EN] ||
                 ((pos_l[YW +: XW] >= XW'(dstar_l)) && (diff <= (IW+1)'(cfg_i[C_LR_TOL +: 3])));

  always_ff @(posedge clk_i) begin
    if (px) begin
      dstar_o <= dstar_l;
      valid_o <= unique_l && lr_ok;
      sm_o    <= rec[2*SW+1 +: SW];
      s0_o    <= rec[SW+1 +: SW];
      sp_o    <= rec[1 +: SW];
      pos_o   <= px_clr ? POS_NONE : pos_l;
    end else if (en_i && clr_i) begin
      // F > 1: a frame start between two pixel ticks clears the output position at once (the
      // subpixel stage may take it before the next pixel tick; after power-up the group pipeline
      // that times px is not yet filled). Unreachable with F = 1 (px = en_i).
      pos_o   <= POS_NONE;
    end
  end
endmodule

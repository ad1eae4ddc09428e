// SPDX-License-Identifier: Apache-2.0
// Stage "select" (spec section 6): winner d* (smallest minimiser of S), uniqueness against the
// best rival |d - d*| >= 2, and the left-right check against the right image's winners found on
// the diagonal of the volume by a systolic chain of D (value, d) registers.
//   step t        : S of pixel p arrives; winner tree starts; the chain takes S(p, k) at stage k
//   step t+TW     : d* known; rival tree starts on S masked around d*; S(d*-1), S(d*+1) chosen
//   step t+2TW+1  : uniqueness decided (registered)
//   step t+D      : dR(x - d*) final for every d*: left-right check
//   step t+D+1    : d*, validity and the three costs for the sub-pixel fit registered (outputs)
module stereo_select
#(
  parameter int D = 64
) (
  input  logic          clk_i,
  input  logic          en_i,
  input  logic          clr_i,
  input  logic [stereo_pkg::CFGW-1:0]          cfg_i,
  input  logic [D*stereo_pkg::SW-1:0] sum_i,
  input  logic [stereo_pkg::PW-1:0]          pos_i,
  output logic [$clog2(D)-1:0] dstar_o,
  output logic          valid_o,
  output logic [stereo_pkg::SW-1:0] sm_o,
  output logic [stereo_pkg::SW-1:0] s0_o,
  output logic [stereo_pkg::SW-1:0] sp_o,
  output logic [stereo_pkg::PW-1:0]          pos_o
);
  `include "stereo_local.svh"

  localparam int IW = $clog2(D);
  localparam int TW = (IW + 1) / 2;        // latency of a registered tree
  localparam int DL = D - 2 * TW;          // delay to the left-right check
  localparam int RW = IW + 3 * SW + 1;     // delayed record: d*, sm, s0, sp, unique

  // ---- winner ----
  logic [SW-1:0] s0_w;
  logic [IW-1:0] dstar_w;
  stereo_min_tree #(.N(D), .W(SW), .REG_EVERY(2)) u_win (
    .clk_i, .en_i, .val_i(sum_i), .min_o(s0_w), .idx_o(dstar_w)
  );

  // S delayed to the winner.
  logic [D*SW-1:0] s_w;
  stereo_delay #(.W(D*SW), .N(TW)) u_sd (.clk_i, .en_i, .d_i(sum_i), .q_o(s_w));

  // ---- rival (uniqueness) and neighbours of the winner ----
  logic [D*SW-1:0] masked;
  logic [SW-1:0]   sm_w, sp_w;
  always_comb begin
    sm_w = '0;
    sp_w = '0;
    for (int d = 0; d < D; d++) begin
      if (d + 1 < D && dstar_w == IW'(d + 1)) sm_w = s_w[d*SW +: SW];
      if (d >= 1 && dstar_w == IW'(d - 1)) sp_w = s_w[d*SW +: SW];
    end
  end
  for (genvar d = 0; d < D; d++) begin : g_mask
    logic near;
    assign near = (dstar_w == IW'(d)) || ((d >= 1) && (dstar_w == IW'(d - 1))) ||
                  ((d + 1 < D) && (dstar_w == IW'(d + 1)));
    assign masked[d*SW +: SW] = near ? '1 : s_w[d*SW +: SW];
  end
  logic [SW-1:0] s2_w;
  logic [IW-1:0] s2_idx_unused;
  stereo_min_tree #(.N(D), .W(SW), .REG_EVERY(2)) u_rival (
    .clk_i, .en_i, .val_i(masked), .min_o(s2_w), .idx_o(s2_idx_unused)
  );
  // Winner record delayed along the rival tree.
  logic [IW+3*SW-1:0] wr;
  stereo_delay #(.W(IW+3*SW), .N(TW)) u_wr (
    .clk_i, .en_i, .d_i({dstar_w, sm_w, s0_w, sp_w}), .q_o(wr)
  );
  // Uniqueness: invalid when 100 * S(d*) > (100 - U) * S2.
  logic [17:0] lhs, rhs;
  logic        unique_d;
  assign lhs = 18'(wr[SW +: SW]) * 18'd100;
  assign rhs = 18'(s2_w) * (18'd100 - 18'(cfg_i[C_UNIQ +: 7]));
  assign unique_d = (cfg_i[C_UNIQ +: 7] == 7'd0) || !(lhs > rhs);

  // Record delayed to the left-right check (a shift register: SRL primitives on the FPGA).
  logic [RW-1:0] rec;
  stereo_delay #(.W(RW), .N(DL)) u_rec (.clk_i, .en_i, .d_i({wr, unique_d}), .q_o(rec));
  logic [IW-1:0] dstar_l;
  logic          unique_l;
  assign dstar_l  = rec[RW-1 -: IW];
  assign unique_l = rec[0];

  // ---- right winners on the diagonal: stage k holds right pixel x - k with d <= k seen ----
  logic [D*SW-1:0] ch_v;
  logic [D*IW-1:0] ch_d;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      ch_v[0 +: SW] <= sum_i[0 +: SW];
      ch_d[0 +: IW] <= '0;
    end
  end
  for (genvar k = 1; k < D; k++) begin : g_chain
    logic take;
    assign take = (pos_i[YW +: XW] >= XW'(k)) && (sum_i[k*SW +: SW] < ch_v[(k-1)*SW +: SW]);
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        ch_v[k*SW +: SW] <= take ? sum_i[k*SW +: SW] : ch_v[(k-1)*SW +: SW];
        ch_d[k*IW +: IW] <= take ? IW'(k) : ch_d[(k-1)*IW +: IW];
      end
    end
  end
  // Final right winners: hist[0] = dR(x), hist[j] = dR(x - j) for the pixel x of the check.
  logic [D*IW-1:0] hist;
  assign hist[0 +: IW] = ch_d[(D-1)*IW +: IW];
  for (genvar j = 1; j < D; j++) begin : g_hist
    logic [IW-1:0] q;
    always_ff @(posedge clk_i) begin
      if (en_i) q <= hist[(j-1)*IW +: IW];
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
    if (en_i) begin
      dstar_o <= dstar_l;
      valid_o <= unique_l && lr_ok;
      sm_o    <= rec[2*SW+1 +: SW];
      s0_o    <= rec[SW+1 +: SW];
      sp_o    <= rec[1 +: SW];
      pos_o   <= clr_i ? POS_NONE : pos_l;
    end
  end
endmodule

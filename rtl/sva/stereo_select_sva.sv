// SPDX-License-Identifier: Apache-2.0
// Concurrent properties of stereo_select (bound by stereo_sva_bind.sv): the alignment of the
// left-right check. The diagonal chain: stage k holds, after pixel x, the best right-image match
// of right pixel x - k over d <= k, so stage k either took S(x, k) (then d = k) or kept stage k-1
// as it was before x. The winner record: the record that reaches the check at pixel p is the
// winner (smallest minimiser) and minimum of the S of pixel p - D, the left pixel the check is for.
//
// Folded (F > 1; rtl/README.md "Folding") S arrives in F groups of L = D/F disparities, one per
// tick (en_i), and the per-pixel registers advance in the tick of the pixel's last group (px).
// The chain is a ring of F slots of L stages that rotates by one slot per tick: in the tick of
// group g, slot s holds the stages of group (g + s) mod F, slot 0 (group g) is updated into slot
// F-1, and group g's first stage takes over from stage g*L-1 as it was before its own update (in
// the tick before). The chain property checks that update lane by lane in the clocks after every
// tick, and d <= k for every stage of the ring; the record property holds per pixel with the
// reference winner as a running minimum over the groups. With F = 1 both are the unfolded
// properties (one slot, one group, px = en_i).
//
// The stages have no reset. After reset the group stream is regular once the group registers
// (costs 2 and aggregate 3 ticks, with margin: 16; select 2(F-1) + 2TW) have been refilled:
// SETTLE ticks (F > 1; a reset in the middle of a pixel's ticks restarts the groups at 0). The
// checks that need history (d <= k, the record D pixels back) wait for D pixels after that.
module stereo_select_sva
#(
  parameter int D  = 64,
  parameter int F  = 1,
  parameter int GW = (F > 1) ? $clog2(F) : 1
) (
  input logic                          clk_i,
  input logic                          rst_ni,   // stereo_top's reset
  input logic                          en_i,
  input logic                          px,
  input logic [(D/F)*stereo_pkg::SW-1:0] sum_i,
  input logic [stereo_pkg::PW-1:0]     pos_i,
  input logic [GW-1:0]                 grp_i,
  input logic [D*stereo_pkg::SW-1:0]   ch_v,
  input logic [D*$clog2(D)-1:0]        ch_d,
  input logic [$clog2(D)-1:0]          dstar_l,
  input logic [$clog2(D)+3*stereo_pkg::SW:0] rec
);
  `include "stereo_local.svh"
  localparam int IW = $clog2(D);
  localparam int L = D / F;
  localparam int LIW = $clog2(L);
  localparam int TW = (LIW + 1) / 2;                  // select's tree latency
  localparam int SETTLE = (F == 1) ? 0 : 16 + 2 * (F - 1) + 2 * TW;

  // ---- settling after reset, then D pixels of history ----
  logic [5:0]  ticks_q = '0;     // ticks since reset, up to SETTLE
  logic [IW:0] filled_q = '0;    // pixels since then, up to D
  logic        settled;
  assign settled = ticks_q == 6'(SETTLE);
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      ticks_q  <= '0;
      filled_q <= '0;
    end else begin
      if (en_i && !settled) ticks_q <= ticks_q + 6'd1;
      if (px && settled && filled_q != (IW+1)'(D)) filled_q <= filled_q + (IW+1)'(1);
    end
  end
  logic full;
  assign full = filled_q == (IW+1)'(D);

  // ---- chain: the inputs of the last tick ----
  logic [L*SW-1:0] s_q, v0_q;    // S of the last tick's group, slot 0 before the update
  logic [L*IW-1:0] d0_q;
  logic [SW-1:0]   cv_q;         // slot 0's last stage in the tick before (the carry)
  logic [IW-1:0]   cd_q;
  logic [XW-1:0]   x_q;
  logic [GW-1:0]   g_q;
  int              g_last;       // group of the last tick (F = 1: 0; the RTL ignores grp_i there)
  assign g_last = (F == 1) ? 0 : 32'(g_q);
  logic [1:0]      stepped_q = '0;   // ticks seen, up to 2 (the carry needs two)
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      s_q  <= sum_i;
      v0_q <= ch_v[0 +: L*SW];
      d0_q <= ch_d[0 +: L*IW];
      cv_q <= v0_q[(L-1)*SW +: SW];
      cd_q <= d0_q[(L-1)*IW +: IW];
      x_q  <= pos_i[YW +: XW];
      g_q  <= grp_i;
      if (stepped_q != 2'd2) stepped_q <= stepped_q + 2'd1;
    end
  end
  logic [D-1:0] bad;   // [slot*L + lane]: a stage that is not what the last tick must have left
  always_comb begin
    bad = '0;
    // Slot F-1: group g_q after the last tick.
    for (int j = 0; j < L; j++) begin
      int k;
      logic [SW-1:0] pv, nv, sv;
      logic [IW-1:0] pd, nd;
      k  = g_last * L + j;
      pv = (j > 0) ? v0_q[(j-1)*SW +: SW] : cv_q;
      pd = (j > 0) ? d0_q[(j-1)*IW +: IW] : cd_q;
      sv = s_q[j*SW +: SW];
      nv = ch_v[((F-1)*L + j)*SW +: SW];
      nd = ch_d[((F-1)*L + j)*IW +: IW];
      // Stage k takes S(x, k) when the pixel has a right pixel x - k and S(x, k) beats stage k-1.
      if (k == 0 || (32'(x_q) >= k && sv < pv)) bad[(F-1)*L + j] = nd != IW'(k) || nv != sv;
      else bad[(F-1)*L + j] = nd != pd || nv != pv;
    end
    // d <= k in every stage once D pixels have pushed the power-up values out of the chain.
    for (int s = 0; s < F; s++) begin
      for (int j = 0; j < L; j++) begin
        int k;
        k = ((32'(grp_i) + s) % F) * L + j;
        if (full && 32'(ch_d[(s*L + j)*IW +: IW]) > k) bad[s*L + j] = 1'b1;
      end
    end
  end
  int first_bad, first_stage;
  always_comb begin
    first_bad = -1;
    first_stage = -1;
    for (int i = D - 1; i >= 0; i--) begin
      if (bad[i]) begin
        first_bad = i;
        first_stage = (i / L == F - 1) ? g_last * L + i % L : ((32'(grp_i) + i / L) % F) * L + i % L;
      end
    end
  end
  a_chain: assert property (@(posedge clk_i)
      stepped_q == 2'd2 || (F == 1 && stepped_q != 2'd0) |-> bad == '0)
    else $error("SVA left-right chain misaligned at stage %0d (d %0d, slot %0d lane %0d)",
                first_stage, ch_d[first_bad*IW +: IW], first_bad / L, first_bad % L);

  // ---- winner record: reference winners of the last D pixels ----
  // Running minimum (smallest index first) of the pixel's groups so far, this tick's included.
  logic [SW-1:0] smin, rmin_q;
  logic [IW-1:0] sarg, rarg_q;
  always_comb begin
    if (F == 1 || grp_i == '0) begin
      smin = sum_i[0 +: SW];
      sarg = '0;
    end else begin
      smin = rmin_q;
      sarg = rarg_q;
    end
    for (int j = 0; j < L; j++) begin
      if ((F == 1 || grp_i == '0) && j == 0) continue;
      if (sum_i[j*SW +: SW] < smin) begin
        smin = sum_i[j*SW +: SW];
        sarg = IW'((F == 1 ? 0 : 32'(grp_i)) * L + j);
      end
    end
  end
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      rmin_q <= smin;
      rarg_q <= sarg;
    end
  end
  localparam int RFW = IW + SW;
  logic [D*RFW-1:0] ref_q;       // [j*RFW +: RFW]: winner and minimum of the S of pixel p - 1 - j
  always_ff @(posedge clk_i) begin
    if (px) ref_q <= {ref_q[0 +: (D-1)*RFW], sarg, smin};
  end
  logic [RFW-1:0] ref_last;
  assign ref_last = ref_q[(D-1)*RFW +: RFW];
  a_record: assert property (@(posedge clk_i) px && full |-> {dstar_l, rec[SW+1 +: SW]} == ref_last)
    else $error("SVA left-right record misaligned: d* %0d, S %0d; the pixel D steps back has %0d, %0d",
                dstar_l, rec[SW+1 +: SW], ref_last[SW +: IW], ref_last[0 +: SW]);
endmodule

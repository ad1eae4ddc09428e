// SPDX-License-Identifier: Apache-2.0
// Concurrent properties of stereo_select (bound by stereo_sva_bind.sv): the alignment of the
// left-right check. The diagonal chain: stage k holds, after step t, the best right-image match
// of right pixel x(t) - k over d <= k, so stage k either took S(x(t), k) (then d = k) or kept
// stage k-1 of step t-1. The winner record: the record that reaches the check in step t + D is
// the winner (smallest minimiser) and minimum of the S that arrived in step t, i.e. of the left
// pixel pos_i - D the check is for. Folded (F > 1; rtl/README.md "Folding"), S arrives in F
// groups, one per tick (en_i), and the per-pixel registers advance in the pixel's last group (px):
// the record property holds per pixel with the reference winner as a running minimum over the
// groups; the chain property (stage k against stage k-1 of the last pixel) is the F = 1 one (the
// folded chain rotates through a ring; its values reach the output words, which the regression
// compares with the model).
module stereo_select_sva
#(
  parameter int D  = 64,
  parameter int F  = 1,
  parameter int GW = (F > 1) ? $clog2(F) : 1
) (
  input logic                          clk_i,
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

  logic [IW:0]     filled_q = '0;   // pixel steps taken, up to D
  if (F == 1) begin : g_chain
    // ---- chain: the inputs of the last step ----
    logic [D*SW-1:0] s_q, chv_q;
    logic [D*IW-1:0] chd_q;
    logic [XW-1:0]   x_q;
    logic            stepped_q = 1'b0;
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        s_q       <= sum_i;
        chv_q     <= ch_v;
        chd_q     <= ch_d;
        x_q       <= pos_i[YW +: XW];
        stepped_q <= 1'b1;
      end
    end
    logic [D-1:0] bad;   // stage k is not what the last step must have left in it
    always_comb begin
      bad    = '0;
      bad[0] = ch_d[0 +: IW] != '0 || ch_v[0 +: SW] != s_q[0 +: SW];
      for (int k = 1; k < D; k++) begin
        // Stage k takes S(x, k) when the pixel has a right pixel x - k and S(x, k) beats stage k-1.
        if (x_q >= XW'(k) && s_q[k*SW +: SW] < chv_q[(k-1)*SW +: SW]) begin
          bad[k] = ch_d[k*IW +: IW] != IW'(k) || ch_v[k*SW +: SW] != s_q[k*SW +: SW];
        end else begin
          bad[k] = ch_d[k*IW +: IW] != chd_q[(k-1)*IW +: IW] ||
                   ch_v[k*SW +: SW] != chv_q[(k-1)*SW +: SW];
        end
        // d <= k holds once D steps have pushed the registers' power-up values out of the chain.
        if (filled_q == (IW+1)'(D) && ch_d[k*IW +: IW] > IW'(k)) bad[k] = 1'b1;
      end
    end
    int first_bad;
    always_comb begin
      first_bad = -1;
      for (int k = D - 1; k >= 0; k--) if (bad[k]) first_bad = k;
    end
    a_chain: assert property (@(posedge clk_i) stepped_q |-> bad == '0)
      else $error("SVA left-right chain misaligned at stage %0d (d %0d)", first_bad,
                  ch_d[first_bad*IW +: IW]);

  end
  // ---- winner record: reference winners of the last D steps ----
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
        sarg = IW'(32'(grp_i) * L + j);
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
  logic [D*RFW-1:0] ref_q;       // [j*RFW +: RFW]: winner and minimum of the S of pixel step t - j
  always_ff @(posedge clk_i) begin
    if (px) begin
      ref_q <= {ref_q[0 +: (D-1)*RFW], sarg, smin};
      if (filled_q != (IW+1)'(D)) filled_q <= filled_q + (IW+1)'(1);
    end
  end
  logic [RFW-1:0] ref_last;
  assign ref_last = ref_q[(D-1)*RFW +: RFW];
  a_record: assert property (@(posedge clk_i)
      px && filled_q == (IW+1)'(D) |-> {dstar_l, rec[SW+1 +: SW]} == ref_last)
    else $error("SVA left-right record misaligned: d* %0d, S %0d; the pixel D steps back has %0d, %0d",
                dstar_l, rec[SW+1 +: SW], ref_last[SW +: IW], ref_last[0 +: SW]);
endmodule

// SPDX-License-Identifier: Apache-2.0
// Minimum of N values and the smallest index attaining it, as a binary comparison tree. A register
// follows every REG_EVERY levels and the last level (REG_EVERY = 0: purely combinational), or,
// with REG_AT > 0, only level REG_AT (the levels after it combinational: a tree that ends in the
// logic after it, e.g. a running minimum).
// Latency: 0 when REG_EVERY = 0 and REG_AT = 0; 1 with REG_AT > 0; else
// ceil(log2(N) / REG_EVERY) enabled clocks.
module stereo_min_tree #(
  parameter int N         = 64,
  parameter int W         = 11,
  parameter int REG_EVERY = 2,
  parameter int REG_AT    = 0,   // > 0: register after this level only (<= log2(N)), REG_EVERY unused
  parameter int IW        = (N > 1) ? $clog2(N) : 1
) (
  input  logic           clk_i,
  input  logic           en_i,
  input  logic [N*W-1:0] val_i,   // value d at [d*W +: W]
  output logic [W-1:0]   min_o,
  output logic [IW-1:0]  idx_o
);
  localparam int LEVELS = (N > 1) ? $clog2(N) : 1;
  localparam int NP     = 1 << LEVELS;
  // Heap layout: level l has NP >> l nodes starting at offset OFF(l) = 2*NP - (2*NP >> l).
  localparam int TOTAL  = 2 * NP;

  logic [TOTAL*W-1:0]  node_v /* verilator split_var */;
  logic [TOTAL*IW-1:0] node_i /* verilator split_var */;

  for (genvar n = 0; n < NP; n++) begin : g_leaf
    if (n < N) begin : g_real
      assign node_v[n*W +: W] = val_i[n*W +: W];
    end else begin : g_pad
      assign node_v[n*W +: W] = '1;
    end
    assign node_i[n*IW +: IW] = IW'(n);
  end

  for (genvar l = 1; l <= LEVELS; l++) begin : g_level
    localparam int NODES = NP >> l;
    localparam int OFF_IN = 2 * NP - ((2 * NP) >> (l - 1));
    localparam int OFF = 2 * NP - ((2 * NP) >> l);
    localparam bit REG = (REG_AT > 0) ? (l == REG_AT)
                                      : (REG_EVERY != 0) && ((l % REG_EVERY == 0) || (l == LEVELS));
    for (genvar n = 0; n < NODES; n++) begin : g_node
      logic [W-1:0]  a_v, b_v, r_v;
      logic [IW-1:0] a_i, b_i, r_i;
      assign a_v = node_v[(OFF_IN + 2*n) * W +: W];
      assign b_v = node_v[(OFF_IN + 2*n + 1) * W +: W];
      assign a_i = node_i[(OFF_IN + 2*n) * IW +: IW];
      assign b_i = node_i[(OFF_IN + 2*n + 1) * IW +: IW];
      // Ties keep the left (smaller index) operand.
      assign r_v = (b_v < a_v) ? b_v : a_v;
      assign r_i = (b_v < a_v) ? b_i : a_i;
      if (REG) begin : g_reg
        logic [W-1:0]  q_v;
        logic [IW-1:0] q_i;
        always_ff @(posedge clk_i) begin
          if (en_i) begin
            q_v <= r_v;
            q_i <= r_i;
          end
        end
        assign node_v[(OFF + n) * W +: W]   = q_v;
        assign node_i[(OFF + n) * IW +: IW] = q_i;
      end else begin : g_comb
        assign node_v[(OFF + n) * W +: W]   = r_v;
        assign node_i[(OFF + n) * IW +: IW] = r_i;
      end
    end
  end

  assign min_o = node_v[(TOTAL - 2) * W +: W];
  assign idx_o = node_i[(TOTAL - 2) * IW +: IW];

  // The top node (offset 2*NP-2) is the last one written; slot 2*NP-1 is unused.
  assign node_v[(TOTAL - 1) * W +: W]   = '0;
  assign node_i[(TOTAL - 1) * IW +: IW] = '0;
endmodule

// SPDX-License-Identifier: Apache-2.0
// Stage "census" (spec section 3): CH-1 raw rows per image in one line-buffer memory each (all
// rows of a column in one word, read and written once per step), a CW x CH window of registers,
// and the census codes of both images at the window centre. Also the intensity-edge flags of the
// four SGM predecessors of the centre (spec section 5), from the left image.
//   step t   : line buffers read at column xs_i (the step's own column)
//   step t+1 : column registered; shifted into the window; line buffers written back
//   step t+2 : window holds columns up to the step's; codes computed for centre pos_i
//   step t+3 : codes and flags registered (outputs)
module stereo_census
#(
  parameter int MAX_W = 1280,
  parameter int CWIN  = 9,   // window width
  parameter int CHIN  = 7,   // window height
  parameter int NB    = CWIN * CHIN - 1
) (
  input  logic          clk_i,
  input  logic          en_i,     // the pipeline advances one step
  input  logic          clr_i,    // frame start: positions in flight are dropped
  input  logic [stereo_pkg::CFGW-1:0]          cfg_i,
  input  logic [stereo_pkg::XW-1:0] xs_i,     // column of the step (line-buffer address)
  input  logic [7:0]    pix_l_i,
  input  logic [7:0]    pix_r_i,
  input  logic [stereo_pkg::PW-1:0]          pos_i,    // centre of the window at step t+2
  output logic [NB-1:0] code_l_o,
  output logic [NB-1:0] code_r_o,
  output logic [3:0]    edge_o,   // {E, C, B, A}: |I(p) - I(q)| >= edge threshold (> 0)
  output logic [stereo_pkg::PW-1:0]          pos_o
);
  `include "stereo_local.svh"

  localparam int RX = CWIN / 2;
  localparam int RY = CHIN / 2;
  localparam int LB = (CHIN - 1) * 8;   // line-buffer word: CH-1 rows of a column
  localparam int AW = $clog2(MAX_W);
  localparam int CTR = RY * CWIN + RX;  // index of the centre in the window

  logic [AW-1:0] waddr_q;
  always_ff @(posedge clk_i) begin
    if (en_i) waddr_q <= xs_i[AW-1:0];
  end

  // ---- which window columns and rows lie inside the image ----
  logic [CWIN-1:0] col_ok;
  logic [CHIN-1:0] row_ok;
  for (genvar i = 0; i < CWIN; i++) begin : g_colok
    if (i < RX) begin : g_left
      assign col_ok[i] = pos_i[YW +: XW] >= XW'(RX - i);
    end else if (i > RX) begin : g_right
      assign col_ok[i] = ({1'b0, pos_i[YW +: XW]} + (XW+1)'(i - RX)) < {1'b0, cfg_i[C_WIDTH +: XW]};
    end else begin : g_mid
      assign col_ok[i] = 1'b1;
    end
  end
  for (genvar j = 0; j < CHIN; j++) begin : g_rowok
    if (j < RY) begin : g_top
      assign row_ok[j] = $signed(pos_i[0 +: YW]) >= YW'(RY - j);
    end else if (j > RY) begin : g_bottom
      assign row_ok[j] = ($signed(pos_i[0 +: YW]) + YW'(j - RY)) < $signed({1'b0, cfg_i[C_HEIGHT +: (YW-1)]});
    end else begin : g_mid
      assign row_ok[j] = 1'b1;
    end
  end

  logic [2*NB-1:0] code;       // left at [0 +: NB], right at [NB +: NB]
  logic [5*8-1:0]  lum;        // left image: p, A, B, C, E

  // ---- line buffer, window and code, per image ----
  for (genvar g = 0; g < 2; g++) begin : g_img
    logic [7:0] pix_q;
    always_ff @(posedge clk_i) begin
      if (en_i) pix_q <= (g == 0) ? pix_l_i : pix_r_i;
    end

    logic [LB-1:0] mem [MAX_W];
    logic [LB-1:0] rdata_q;
    logic [LB-1:0] wdata;
    always_ff @(posedge clk_i) begin
      if (en_i) rdata_q <= mem[xs_i[AW-1:0]];
    end
    // Slot 0 holds the previous row; the new word shifts the column down by one row.
    if (CHIN > 2) begin : g_shift
      assign wdata = {rdata_q[LB-9:0], pix_q};
    end else begin : g_one
      assign wdata = pix_q;
    end
    always_ff @(posedge clk_i) begin
      if (en_i) mem[waddr_q] <= wdata;
    end

    logic [CHIN*8-1:0] col;                      // the step's column, row 0 = top
    for (genvar j = 0; j < CHIN - 1; j++) begin : g_row
      assign col[j*8 +: 8] = rdata_q[(CHIN - 2 - j)*8 +: 8];
    end
    assign col[(CHIN-1)*8 +: 8] = pix_q;

    logic [CWIN*CHIN*8-1:0] win_q;               // window, [(j*CWIN + i)*8 +: 8]
    for (genvar j = 0; j < CHIN; j++) begin : g_wrow
      for (genvar i = 0; i < CWIN; i++) begin : g_wcol
        logic [7:0] nxt;
        if (i == CWIN - 1) begin : g_in
          assign nxt = col[j*8 +: 8];
        end else begin : g_shift
          assign nxt = win_q[(j*CWIN + i + 1)*8 +: 8];
        end
        always_ff @(posedge clk_i) begin
          if (en_i) win_q[(j*CWIN + i)*8 +: 8] <= nxt;
        end
      end
    end

    // Census code: raster order, top-left neighbour is the most significant bit.
    logic [7:0] centre;
    assign centre = win_q[CTR*8 +: 8];
    for (genvar j = 0; j < CHIN; j++) begin : g_j
      for (genvar i = 0; i < CWIN; i++) begin : g_i
        localparam int K = j * CWIN + i;
        if (K < CTR) begin : g_before
          assign code[g*NB + NB - 1 - K] = col_ok[i] & row_ok[j] &
                                           (win_q[K*8 +: 8] < centre);
        end else if (K > CTR) begin : g_after
          assign code[g*NB + NB - K] = col_ok[i] & row_ok[j] & (win_q[K*8 +: 8] < centre);
        end
      end
    end

    if (g == 0) begin : g_lum
      assign lum = {win_q[((RY-1)*CWIN + RX + 1)*8 +: 8], win_q[((RY-1)*CWIN + RX)*8 +: 8],
                    win_q[((RY-1)*CWIN + RX - 1)*8 +: 8], win_q[(CTR - 1)*8 +: 8],
                    win_q[CTR*8 +: 8]};
    end
  end

  // ---- intensity steps of the left image towards the SGM predecessors ----
  function automatic logic is_edge(logic [7:0] a, logic [7:0] b, logic [7:0] thr);
    logic [7:0] diff;
    diff = (a > b) ? (a - b) : (b - a);
    is_edge = (thr != 8'd0) && (diff >= thr);
  endfunction

  logic [3:0] edge_d;
  for (genvar r = 0; r < 4; r++) begin : g_edge
    assign edge_d[r] = is_edge(lum[7:0], lum[(r+1)*8 +: 8], cfg_i[C_EDGE +: 8]);
  end

  always_ff @(posedge clk_i) begin
    if (en_i) begin
      code_l_o <= code[0 +: NB];
      code_r_o <= code[NB +: NB];
      edge_o   <= edge_d;
      pos_o    <= clr_i ? POS_NONE : pos_i;
    end
  end
endmodule

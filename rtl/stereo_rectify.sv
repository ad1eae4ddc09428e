// SPDX-License-Identifier: Apache-2.0
// Stage "rectify" (spec section 2): the compressed table (a coarse grid of 1/64-pixel source
// points per camera), bilinear interpolation of the coordinates, bilinear sampling of the raw
// pixels from a ring of raw rows per camera. Off (cfg rect enable = 0): the raw pixels pass
// through with the same delay.
//
// Schedule: a fixed lag of K rows (K = cfg rect lag). The step that takes raw pixel (x, r)
// computes rectified pixel (x, r - K); the pixel leaves the stage RL = 5 steps later. Output row y
// may read raw rows up to y + K - 1 (all of them arrived before raw row y + K began), so the host
// chooses K = max over y of ready(y) - y, + 1; the ring holds RROWS raw rows and must keep row
// keep(y) while raw row y + K + 1 is written: RROWS >= max over y of y + K + 2 - keep(y)
// (glasses::rtl::rect_schedule checks both for a table).
//
// Coordinates, exactly as spec section 2 but separable (the same integer sums):
//   per row and node column n, computed during the previous output row (column n in step x = n):
//     A(n) = G*N(n, j) + fy*(N(n, j+1) - N(n, j))                 (node rows j, j+1; X and Y)
//   per pixel: S = G*A(i) + fx*(A(i+1) - A(i)),  X5 = (S + 2^(2s)) >> (2s + 1)
//   pixel:     h_b = 32*p(c0, r_b) + ax*(p(c1, r_b) - p(c0, r_b)),  b = 0, 1
//              out = (32*h_0 + ay*(h_1 - h_0) + 512) >> 10
// Memories: node table per camera in two banks (even and odd node rows: rows j and j+1 are read
// in the same step), the row of A values in two banks (even and odd n, double-buffered by the
// output row's parity), the raw ring per camera in four banks (row parity x column parity: the
// four taps are read in the same step; a clamped tap that repeats its neighbour reads the same
// bank word).
//   step t   : node banks and A banks read at the step's position
//   step t+1 : A(n) of the next row written; S and X5 computed (registered at t+2)
//   step t+2 : taps clamped, ring slots and bank addresses computed, ring banks read
//   step t+3 : horizontal interpolation (registered at t+4)
//   step t+4 : vertical interpolation and rounding (registered at t+5: the stage's output)
module stereo_rectify
#(
  parameter int MAX_W  = 1280,
  parameter int MAX_H  = 512,
  parameter int RROWS  = 32,   // raw rows per camera in the ring (even)
  parameter int MIN_GS = 4     // smallest grid shift the node memories are sized for (3..6)
) (
  input  logic                       clk_i,
  input  logic                       en_i,     // the pipeline advances one step
  input  logic [stereo_pkg::CFGW-1:0] cfg_i,
  // the step: raw pixels, whether they are written (an input step), raw position and ring slot
  input  logic                       wr_i,
  input  logic [7:0]                 pix_l_i,
  input  logic [7:0]                 pix_r_i,
  input  logic [stereo_pkg::XW-1:0]  xs_i,
  input  logic [stereo_pkg::YW-1:0]  ys_i,     // signed raw row
  input  logic [$clog2(RROWS)-1:0]   slot_i,   // ring slot of raw row ys_i
  input  logic                       start_i,  // the step is a frame's first (ys_i = 0)
  input  logic [stereo_pkg::YW-1:0]  yr_i,     // raw row of the step if it is not a start step
  input  logic                       nrow_i,   // the next step's raw row is ys_i + 1
  input  logic [5:0]                 start_lag_i, // a start step: the new frame's K
  input  logic [2:0]                 start_gs_i,  // and grid shift
  // node table writes (register interface; not gated by the step)
  input  logic                       tw_i,
  input  logic                       tw_cam_i, // 0 left, 1 right
  input  logic [11:0]                tw_j_i,   // node row
  input  logic [11:0]                tw_n_i,   // node column
  input  logic [31:0]                tw_x_i,   // source x, 1/64 pixel, signed (low NW bits)
  input  logic [31:0]                tw_y_i,   // source y
  // rectified pixels of the step 5 steps back
  output logic [7:0]                 pix_l_o,
  output logic [7:0]                 pix_r_o
);
  `include "stereo_local.svh"

  localparam int MAXWH = MAX_W > MAX_H ? MAX_W : MAX_H;
  localparam int NW   = $clog2(2 * MAXWH * 64 + 1) + 1;    // node value (RectTable::validate range)
  localparam int AWD  = NW + 7;                           // A values: |A| <= 64 |node|
  localparam int SWD  = NW + 14;                          // S values: |S| <= 4096 |node|
  localparam int X5W  = NW + 1;                           // 1/32-pixel coordinate
  localparam int IXW  = X5W - 5;                          // its integer part
  localparam int NXM  = ((MAX_W - 1) >> MIN_GS) + 2;      // node columns at the smallest grid
  localparam int NYM  = ((MAX_H - 1) >> MIN_GS) + 2;      // node rows
  localparam int NYH  = (NYM + 1) / 2;                    // node rows per bank
  localparam int NDEP = NYH * NXM;
  localparam int NAW  = $clog2(NDEP);
  localparam int AHD  = (NXM + 1) / 2;                    // A entries per bank and row parity
  localparam int AIW  = AHD > 1 ? $clog2(AHD) : 1;
  localparam int AAW  = AIW + 1;
  localparam int HW   = (MAX_W + 1) / 2;                  // ring columns per bank
  localparam int RDEP = (RROWS / 2) * HW;
  localparam int RAW  = $clog2(RDEP);
  localparam int SLW  = $clog2(RROWS);

  // ---- configuration ----
  logic [XW-1:0]     width;
  logic [YW-2:0]     height;
  logic              rect_en;
  logic [2:0]        gs;       // grid shift s
  logic [5:0]        lag;      // K
  assign width   = cfg_i[C_WIDTH +: XW];
  assign height  = cfg_i[C_HEIGHT +: (YW-1)];
  assign rect_en = cfg_i[C_RECT_EN];
  assign gs      = cfg_i[C_RECT_S +: 3];
  assign lag     = cfg_i[C_RECT_K +: 6];

  logic [5:0] gmask;   // G - 1
  assign gmask = 6'((7'd1 << gs) - 7'd1);

  // ---- node table: bank [camera][row parity], word {x, y} ----
  logic [NAW-1:0]  tw_addr;
  assign tw_addr = NAW'((32'(tw_j_i) >> 1) * NXM + 32'(tw_n_i));
  logic tw_ok;
  assign tw_ok = tw_i && tw_n_i < 12'(NXM) && tw_j_i < 12'(NYM);

  // ---- step t: positions ----
  // Values of the step's raw row ys (and the configuration): the output row yo = ys - K, the row
  // yn = yo + 1 whose A values the step makes, yn's node row jn (kept inside the table for rows
  // outside the image: their values are unused), its fraction fyn and the bank rows of jn, jn + 1.
  localparam int JHW = NYH > 1 ? $clog2(NYH) : 1;   // bank row (jn >> 1, (jn + 1) >> 1 < NYH)
  localparam int RIW = 2 * JHW + 6 + 3;
  // ri_back: ys - yo (K; K - 1 for the row after ys).
  function automatic logic [RIW-1:0] row_info(logic [YW-1:0] ri_ys, logic [YW-1:0] ri_back,
                                              logic [2:0] ri_gs);
    logic [5:0]           ri_gmask;
    logic signed [YW-1:0] ri_yo, ri_yn;
    logic [11:0]          ri_jn;
    ri_gmask = 6'((7'd1 << ri_gs) - 7'd1);
    ri_yo    = $signed(ri_ys) - $signed(ri_back);
    ri_yn    = ri_yo + YW'(1);
    if (ri_yn < 0) begin
      ri_jn = '0;
    end else if ((12'(ri_yn) >> ri_gs) > 12'(NYM - 2)) begin
      ri_jn = 12'(NYM - 2);
    end else begin
      ri_jn = 12'(ri_yn) >> ri_gs;
    end
    // {(jn + 1) >> 1, jn >> 1, fyn, jn[0], yn[0], yo[0]}
    row_info = {JHW'((32'(ri_jn) + 32'd1) >> 1), JHW'(32'(ri_jn) >> 1), 6'(ri_yn) & ri_gmask,
                ri_jn[0], ri_yn[0], ri_yo[0]};
  endfunction

  // The row values change only with the row: they are kept in a register (row_q) that a step
  // loads with the next step's (the row after yr_i with nrow_i; in a start step row 0 or, with
  // nrow_i, 1 with the new frame's K and grid shift), so the node address depends on registers
  // and the column only, and the step's own signals (start_i, nrow_i) only select. A start step
  // itself has row 0 and the previous frame's configuration (cfg_i), as ys_i gives.
  logic [RIW-1:0] row_q, row, row_start0, row_start1, row_after;
  assign row        = start_i ? row_info('0, YW'(lag), gs) : row_q;
  assign row_start0 = row_info(YW'(0), YW'(start_lag_i), start_gs_i);
  assign row_start1 = row_info(YW'(1), YW'(start_lag_i), start_gs_i);
  assign row_after  = row_info(yr_i, YW'(lag) - YW'(1), gs);
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      if (start_i) row_q <= nrow_i ? row_start1 : row_start0;
      else if (nrow_i) row_q <= row_after;
    end
  end
  logic [JHW-1:0] jh0, jh1;   // bank rows of node rows jn + 1 (even bank) or jn (odd bank)
  logic [5:0]     fyn;
  logic           jn_odd, yn_odd, yo_odd;
  assign {jh0, jh1, fyn, jn_odd, yn_odd, yo_odd} = row;

  logic [XW-1:0]  ncol;   // node column of the step (kept inside the memory)
  assign ncol = xs_i < XW'(NXM) ? xs_i : '0;
  logic [NAW-1:0] naddr [2];  // [row parity]: node rows j, j+1 lie in different banks
  assign naddr[0] = NAW'(32'(jh0) * NXM + 32'(ncol));
  assign naddr[1] = NAW'(32'(jh1) * NXM + 32'(ncol));

  // ---- step t -> t+1: node reads (A of the next row) ----
  logic [2*NW-1:0] nd_q [4];        // [camera][bank parity]
  for (genvar b = 0; b < 4; b++) begin : g_node
    logic [2*NW-1:0] mem [NDEP];
    always_ff @(posedge clk_i) begin
      if (tw_ok && {tw_cam_i, tw_j_i[0]} == 2'(b)) mem[tw_addr] <= {tw_x_i[NW-1:0], tw_y_i[NW-1:0]};
    end
    always_ff @(posedge clk_i) begin
      if (en_i) nd_q[b] <= mem[naddr[b % 2]];
    end
  end
  logic            a_we_q;
  logic            jn_odd_q;
  logic [5:0]      fyn_q;
  logic [XW-1:0]   n_q;
  logic            yn_odd_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      a_we_q   <= xs_i < XW'(NXM);
      jn_odd_q <= jn_odd;
      fyn_q    <= fyn;
      n_q      <= xs_i;
      yn_odd_q <= yn_odd;
    end
  end

  // A values of node column n_q: {left x, left y, right x, right y}.
  logic [4*AWD-1:0] a_new;
  for (genvar v = 0; v < 4; v++) begin : g_anew
    logic [2*NW-1:0] w_e, w_o;
    logic signed [NW-1:0] n_top, n_bot;    // node rows j, j+1
    logic signed [AWD-1:0] top_s, bot_s, fy_s, val;
    assign w_e   = nd_q[2*(v/2)];
    assign w_o   = nd_q[2*(v/2) + 1];
    assign n_top = jn_odd_q ? (v % 2 == 0 ? w_o[NW +: NW] : w_o[0 +: NW])
                            : (v % 2 == 0 ? w_e[NW +: NW] : w_e[0 +: NW]);
    assign n_bot = jn_odd_q ? (v % 2 == 0 ? w_e[NW +: NW] : w_e[0 +: NW])
                            : (v % 2 == 0 ? w_o[NW +: NW] : w_o[0 +: NW]);
    assign top_s = AWD'(n_top);
    assign bot_s = AWD'(n_bot);
    assign fy_s  = AWD'(fyn_q);
    assign val   = (top_s <<< gs) + fy_s * (bot_s - top_s);
    assign a_new[v*AWD +: AWD] = val;
  end

  // Cell of the step's pixel.
  logic [XW-1:0] ci;
  logic [5:0]    fx;
  assign ci = xs_i >> gs;
  assign fx = 6'(xs_i) & gmask;

  // ---- A banks: [n parity], address {row parity, n >> 1} ----
  logic [AAW-1:0]   a_waddr, a_raddr [2];
  assign a_waddr    = {yn_odd_q, AIW'(n_q >> 1)};
  assign a_raddr[0] = {yo_odd, AIW'((ci + XW'(1)) >> 1)};
  assign a_raddr[1] = {yo_odd, AIW'(ci >> 1)};
  logic [4*AWD-1:0] ar_q [2];
  for (genvar b = 0; b < 2; b++) begin : g_abank
    logic [4*AWD-1:0] mem [2**AAW];
    always_ff @(posedge clk_i) begin
      if (en_i && a_we_q && n_q[0] == 1'(b)) mem[a_waddr] <= a_new;
    end
    always_ff @(posedge clk_i) begin
      if (en_i) ar_q[b] <= mem[a_raddr[b]];
    end
  end
  logic [4*AWD-1:0] ae_q, ao_q;
  assign ae_q = ar_q[0];
  assign ao_q = ar_q[1];
  logic             ci_odd_q;
  logic [5:0]       fx_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      ci_odd_q <= ci[0];
      fx_q     <= fx;
    end
  end

  // ---- step t+1: S and X5 ----
  logic [3:0] rs;                 // 2s + 1
  assign rs = {gs, 1'b1};
  logic [4*X5W-1:0] x5_d;
  for (genvar v = 0; v < 4; v++) begin : g_x5
    logic signed [AWD-1:0] a_lo, a_hi;
    logic signed [SWD-1:0] lo_s, hi_s, fx_s, sum, half;
    assign a_lo    = ci_odd_q ? ao_q[v*AWD +: AWD] : ae_q[v*AWD +: AWD];
    assign a_hi    = ci_odd_q ? ae_q[v*AWD +: AWD] : ao_q[v*AWD +: AWD];
    assign lo_s    = SWD'(a_lo);
    assign hi_s    = SWD'(a_hi);
    assign fx_s    = SWD'(fx_q);
    assign half    = SWD'(1) <<< (rs - 4'd1);
    assign sum     = (lo_s <<< gs) + fx_s * (hi_s - lo_s) + half;
    assign x5_d[v*X5W +: X5W] = X5W'(sum >>> rs);
  end

  // Position of the step, carried to t+2 for the ring slots.
  logic [YW-1:0]  ys_q1, ys_q2;
  logic [SLW-1:0] slot_q1, slot_q2;
  logic [4*X5W-1:0] x5_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      ys_q1   <= ys_i;
      slot_q1 <= slot_i;
      ys_q2   <= ys_q1;
      slot_q2 <= slot_q1;
      x5_q    <= x5_d;
    end
  end

  // ---- raw ring per camera: bank [camera][row parity][column parity] ----
  logic [RAW-1:0] rw_addr_q;
  logic [1:0]     rw_bank_q;   // {row parity, column parity} of the written pixel
  logic [7:0]     rw_l_q, rw_r_q;
  logic           rw_q;
  always_ff @(posedge clk_i) begin
    if (en_i) begin
      rw_q      <= wr_i;
      rw_addr_q <= RAW'((32'(slot_i) >> 1) * HW + (32'(xs_i) >> 1));
      rw_bank_q <= {ys_i[0], xs_i[0]};
      rw_l_q    <= pix_l_i;
      rw_r_q    <= pix_r_i;
    end
  end

  // ---- step t+2: taps, slots, bank addresses; ring read ----
  function automatic logic [XW-1:0] clamp_x(logic signed [IXW:0] v, logic [XW-1:0] w);
    if (v < 0) clamp_x = '0;
    else if (v >= $signed((IXW+1)'(w))) clamp_x = w - XW'(1);
    else clamp_x = XW'(v);
  endfunction
  function automatic logic [YW-2:0] clamp_y(logic signed [IXW:0] v, logic [YW-2:0] h);
    if (v < 0) clamp_y = '0;
    else if (v >= $signed((IXW+1)'(h))) clamp_y = h - (YW-1)'(1);
    else clamp_y = (YW-1)'(v);
  endfunction

  // Ring slot of raw row r: the step's own row ys has slot_q2; r lies 1..RROWS-1 rows above it
  // for every pixel of the image (offsets outside are clamped: such pixels are not used).
  function automatic logic [SLW-1:0] slot_of(logic [YW-2:0] r, logic [YW-1:0] ys,
                                             logic [SLW-1:0] sl);
    logic signed [YW:0] off;
    logic [SLW:0] o, d;
    off = $signed({ys[YW-1], ys}) - $signed({2'b00, r});
    if (off < 0) o = '0;
    else if (off > (YW+1)'(RROWS - 1)) o = (SLW+1)'(RROWS - 1);
    else o = (SLW+1)'(off);
    d = {1'b0, sl} - o;
    slot_of = d[SLW] ? SLW'(d + (SLW+1)'(RROWS)) : SLW'(d);
  endfunction

  logic [7:0]  tap_q [8];         // [camera][row parity][column parity]
  logic [4:0]  ax_q [2], ay_q [2];
  logic [3:0]  par_q [2];         // {r1, r0, c1, c0} parities
  for (genvar c = 0; c < 2; c++) begin : g_cam
    logic signed [X5W-1:0] sx, sy;
    logic signed [IXW-1:0] ix, iy;
    logic [XW-1:0] c0, c1;
    logic [YW-2:0] r0, r1;
    assign sx = x5_q[(2*c) * X5W +: X5W];
    assign sy = x5_q[(2*c + 1) * X5W +: X5W];
    assign ix = IXW'(sx >>> 5);
    assign iy = IXW'(sy >>> 5);

    assign c0 = clamp_x((IXW+1)'(ix), width);
    assign c1 = clamp_x((IXW+1)'(ix) + (IXW+1)'(1), width);
    assign r0 = clamp_y((IXW+1)'(iy), height);
    assign r1 = clamp_y((IXW+1)'(iy) + (IXW+1)'(1), height);

    logic [SLW-1:0] s0, s1;
    assign s0 = slot_of(r0, ys_q2, slot_q2);
    assign s1 = slot_of(r1, ys_q2, slot_q2);

    for (genvar rb = 0; rb < 2; rb++) begin : g_rb
      for (genvar cb = 0; cb < 2; cb++) begin : g_cb
        logic [SLW-1:0] sl;
        logic [XW-1:0]  col;
        logic [RAW-1:0] addr;
        assign sl   = (r0[0] == 1'(rb)) ? s0 : s1;
        assign col  = (c0[0] == 1'(cb)) ? c0 : c1;
        assign addr = RAW'((32'(sl) >> 1) * HW + (32'(col) >> 1));
        logic [7:0] mem [RDEP];
        always_ff @(posedge clk_i) begin
          if (en_i && rw_q && rw_bank_q == {1'(rb), 1'(cb)}) mem[rw_addr_q] <= c == 0 ? rw_l_q : rw_r_q;
        end
        always_ff @(posedge clk_i) begin
          if (en_i) tap_q[4*c + 2*rb + cb] <= mem[addr];
        end
      end
    end

    always_ff @(posedge clk_i) begin
      if (en_i) begin
        ax_q[c]  <= 5'(sx);
        ay_q[c]  <= 5'(sy);
        par_q[c] <= {r1[0], r0[0], c1[0], c0[0]};
      end
    end
  end

  // ---- steps t+3, t+4: bilinear sampling ----
  logic [7:0]  raw_l, raw_r;
  stereo_delay #(.W(16), .N(5)) u_raw (
    .clk_i, .en_i, .d_i({pix_l_i, pix_r_i}), .q_o({raw_l, raw_r})
  );

  logic [7:0] pix_q [2];
  for (genvar c = 0; c < 2; c++) begin : g_sample
    logic [7:0] p00, p10, p01, p11;
    assign p00 = tap_q[4*c + {30'd0, par_q[c][2], par_q[c][0]}];
    assign p10 = tap_q[4*c + {30'd0, par_q[c][2], par_q[c][1]}];
    assign p01 = tap_q[4*c + {30'd0, par_q[c][3], par_q[c][0]}];
    assign p11 = tap_q[4*c + {30'd0, par_q[c][3], par_q[c][1]}];

    logic signed [14:0] h0_d, h1_d, h0_q, h1_q;
    logic signed [14:0] ax_s;
    assign ax_s = 15'(ax_q[c]);
    assign h0_d = (15'(p00) <<< 5) + ax_s * (15'(p10) - 15'(p00));
    assign h1_d = (15'(p01) <<< 5) + ax_s * (15'(p11) - 15'(p01));
    logic [4:0] ay_q2;
    always_ff @(posedge clk_i) begin
      if (en_i) begin
        h0_q  <= h0_d;
        h1_q  <= h1_d;
        ay_q2 <= ay_q[c];
      end
    end

    logic signed [19:0] v_s, ay_s;
    assign ay_s = 20'(ay_q2);
    assign v_s  = (20'(h0_q) <<< 5) + ay_s * (20'(h1_q) - 20'(h0_q)) + 20'sd512;
    always_ff @(posedge clk_i) begin
      if (en_i) pix_q[c] <= 8'(v_s >>> 10);
    end
  end

  // The frame's configuration also selects for the first 5 steps of a frame: their pixels belong
  // to positions before the frame, which no word uses.
  assign pix_l_o = rect_en ? pix_q[0] : raw_l;
  assign pix_r_o = rect_en ? pix_q[1] : raw_r;

`ifndef SYNTHESIS
  // The host checks a table against the ring and node memories (glasses::rtl::rect_schedule);
  // here the invariants of the design and of the configuration.
  initial begin
    assert (RROWS >= 4 && RROWS % 2 == 0) else $error("RROWS must be even and at least 4");
    assert (MIN_GS >= 3 && MIN_GS <= 6) else $error("MIN_GS must be in 3..6");
  end
  always_ff @(posedge clk_i) begin
    if (en_i && rect_en) begin
      assert (gs >= 3'(MIN_GS) && gs <= 3'd6) else $error("grid shift outside the build's range");
      // K >= 2: row 0's interpolation values are made in raw row K - 1 >= 1, never in the start
      // step (which still sees the previous frame's configuration).
      assert (lag >= 6'd2) else $error("rectify lag below 2 rows");
    end
    if (en_i) assert (row == row_info(ys_i, YW'(lag), gs)) else $error("rectify row values are not the step's row's");
  end
`endif
endmodule

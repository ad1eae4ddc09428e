// SPDX-License-Identifier: Apache-2.0
// The streaming stereo pipeline (docs/stereo-pipeline.md): rectify, census, costs, aggregate,
// select, subpixel, median, output.
//
// Timing (rtl/README.md): the pipeline moves in "steps"; all per-pixel registers advance together
// (en). With folding (F > 1) a step is F consecutive clocks ("ticks"): en in the first, and the
// folded stages (costs, aggregate, select) work on one group of D/F disparities per tick.
// A frame is W*H input steps (one left+right pixel pair each) followed by LAT flush steps, with
//   LAT = (RY + 1 + K) * W + RX + D + 15 + ceil(6 / F),   RX = CWIN / 2, RY = CHIN / 2,
// K = the rectify lag in rows when rectification is on, else 0 (F = 1: + 21).
// Output word k (raster order) is pushed in step k + LAT and is on out_data_o from the next
// clock. A step is taken in a clock that is not one of the F-1 later clocks of a step when the
// output FIFO holds fewer than two words and, for an input step, in_valid_i is high. There is no per-row overhead; in_ready_o is low during the
// flush. A start-of-frame beat always begins a new frame (a truncated frame is dropped).
module stereo_top
#(
  parameter int MAX_W = 1280,
  parameter int MAX_H = 512,
  parameter int D     = 64,
  parameter int CWIN  = 9,
  parameter int CHIN  = 7,
  parameter int RROWS = 32,  // raw rows per camera in the rectify ring (even)
  parameter int MIN_GS = 4,  // smallest rectify grid shift the node memories hold (3..6)
  parameter int F     = 1    // folding: D/F disparity lanes, F clocks per pixel (1, 2, 4, ...; D/F >= 2)
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  // register interface (word addresses, writes take effect at the next start of frame)
  input  logic        reg_we_i,
  input  logic [3:0]  reg_addr_i,
  input  logic [31:0] reg_wdata_i,
  output logic [31:0] reg_rdata_o,
  // input stream: one left + right pixel pair per beat
  input  logic        in_valid_i,
  output logic        in_ready_o,
  input  logic [7:0]  in_left_i,
  input  logic [7:0]  in_right_i,
  input  logic        in_sof_i,
  input  logic        in_eol_i,
  // output stream: one disparity word per beat
  output logic        out_valid_o,
  input  logic        out_ready_i,
  output logic [15:0] out_data_o,
  output logic        out_sof_o,
  output logic        out_eol_o
);
  `include "stereo_local.svh"

  localparam int RX = CWIN / 2;
  localparam int RY = CHIN / 2;
  localparam int NB = CWIN * CHIN - 1;
  // Largest P2 (spec section 5, P2 <= 255 - N): it keeps every path value within 8 bits
  // (stereo_pkg::LW). A write of a larger P2 stores this (rtl/README.md, register 0x4).
  localparam int P2_MAX = 255 - NB;
  localparam int IW = $clog2(D);
  localparam int RL = 5;                // rectify stage delay (steps)
  // Ticks from the census output to the select input (costs 2 + aggregate 3 + 1): F ticks are one
  // step, so folding shortens this part of LAT to ceil(FOLD_TICKS / F) steps (rtl/README.md).
  localparam int FOLD_TICKS = 6;
  localparam int LAT_C = RX + D + 16 + RL - FOLD_TICKS + (FOLD_TICKS + F - 1) / F;
  localparam int GW = (F > 1) ? $clog2(F) : 1;
  localparam int SLW = $clog2(RROWS);

  // ---- registers ----
  logic [CFGW-1:0]        regs_q, cfg_q;
  logic [2:0]  sticky_q;      // {dropped beat, truncated frame, end-of-line flag mismatch}
  logic [15:0] frames_q;
  logic        run_q;

  // Reset values: the specification's defaults (stereo_pkg::DEF_*: P1 12, P2 120, E 8, U 0, T 3,
  // median on, equiangular fit; rectify off with grid 16 and lag 2), WIDTH = MAX_W, HEIGHT = MAX_H.
  localparam logic [CFGW-1:0] CFG_RESET = {
    RECT_KW'(stereo_pkg::DEF_RECT_K), RECT_SW'(stereo_pkg::DEF_RECT_S), stereo_pkg::DEF_RECT_EN,
    XW'(MAX_W), (YW-1)'(MAX_H), P1W'(stereo_pkg::DEF_P1), P2W'(stereo_pkg::DEF_P2),
    EDGEW'(stereo_pkg::DEF_EDGE), UNIQW'(stereo_pkg::DEF_UNIQ), LR_TOLW'(stereo_pkg::DEF_LR_TOL),
    stereo_pkg::DEF_LR_EN, stereo_pkg::DEF_MEDIAN, stereo_pkg::DEF_PARABOLA};

  logic set_eol_err, set_trunc, set_drop, frame_done;
  logic start;  // (step sequencer) this clock takes step 0 of a new frame

  // Rectify table writes: node selection {camera, row j, column n}, x latched, write with y.
  localparam int NSW = stereo_pkg::NODE_CAM_BIT + 1;
  localparam int NCW = stereo_pkg::NODE_COLW;
  localparam int NRW = stereo_pkg::NODE_ROWW;
  logic [NSW-1:0] node_sel_q;
  logic [31:0] node_x_q;
  logic        tw;
  assign tw = reg_we_i && reg_addr_i == stereo_pkg::REG_NODE_Y;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      regs_q     <= CFG_RESET;
      sticky_q   <= '0;
      frames_q   <= '0;
      node_sel_q <= '0;
      node_x_q   <= '0;
    end else begin
      if (reg_we_i) begin
        unique case (reg_addr_i)
          stereo_pkg::REG_WIDTH:  regs_q[C_WIDTH +: XW]      <= reg_wdata_i[XW-1:0];
          stereo_pkg::REG_HEIGHT: regs_q[C_HEIGHT +: (YW-1)] <= reg_wdata_i[YW-2:0];
          stereo_pkg::REG_P1:     regs_q[C_P1 +: P1W]        <= reg_wdata_i[P1W-1:0];
          stereo_pkg::REG_P2:     regs_q[C_P2 +: P2W]        <= (reg_wdata_i[P2W-1:0] > P2W'(P2_MAX))
                                                                ? P2W'(P2_MAX) : reg_wdata_i[P2W-1:0];
          stereo_pkg::REG_EDGE:   regs_q[C_EDGE +: EDGEW]    <= reg_wdata_i[EDGEW-1:0];
          stereo_pkg::REG_UNIQ:   regs_q[C_UNIQ +: UNIQW]    <= reg_wdata_i[UNIQW-1:0];
          stereo_pkg::REG_LR: begin
            regs_q[C_LR_TOL +: LR_TOLW] <= reg_wdata_i[LR_TOLW-1:0];
            regs_q[C_LR_EN]             <= reg_wdata_i[stereo_pkg::LR_EN_BIT];
          end
          stereo_pkg::REG_CTRL: begin
            regs_q[C_MEDIAN]   <= reg_wdata_i[stereo_pkg::CTRL_MEDIAN_BIT];
            regs_q[C_PARABOLA] <= reg_wdata_i[stereo_pkg::CTRL_PARABOLA_BIT];
          end
          stereo_pkg::REG_RECT: begin
            regs_q[C_RECT_S +: RECT_SW] <= reg_wdata_i[RECT_SW-1:0];
            regs_q[C_RECT_K +: RECT_KW] <= reg_wdata_i[stereo_pkg::RECT_K_LSB +: RECT_KW];
            regs_q[C_RECT_EN]           <= reg_wdata_i[stereo_pkg::RECT_EN_BIT];
          end
          stereo_pkg::REG_NODE_SEL: node_sel_q <= reg_wdata_i[NSW-1:0];
          stereo_pkg::REG_NODE_X:   node_x_q   <= reg_wdata_i;
          stereo_pkg::REG_NODE_Y:   node_sel_q[NCW-1:0] <= node_sel_q[NCW-1:0] + NCW'(1);  // next column
          default: ;
        endcase
      end
      if (reg_we_i && reg_addr_i == stereo_pkg::REG_STATUS) sticky_q <= '0;
      else sticky_q <= sticky_q | {set_drop, set_trunc, set_eol_err};
      if (frame_done) frames_q <= frames_q + 16'd1;
    end
  end

  // LATENCY: LAT = lat_rows * W + LAT_C of the frame that started last (cfg_q), without a
  // multiplier: in the 8 clocks after the clock of a start step, lat_q = 2 * lat_q + (bit ? W : 0)
  // over the 7 bits of lat_rows (MSB first), then + LAT_C. The register reads 0 in those 8 clocks
  // (LAT is never 0) and the frame's LAT from then on until the next start step; after reset, the
  // reset configuration's LAT (rtl/README.md, register 0xA).
  localparam int LRW = RECT_KW + 1;  // lat_rows = RY + 1 + K < 2^LRW
  localparam int LTW = XW + LRW + 1;
  localparam int LAT_RESET = (RY + 1) * MAX_W + LAT_C;  // elaboration-time constant
  logic [LTW-1:0] lat_q;
  logic [3:0]     lat_cnt_q;  // clocks of the computation still to go (8 .. 1), 0 = done
  logic [LRW-1:0] lat_rows;
  logic           lat_bit;
  assign lat_rows = LRW'(RY + 1) + (cfg_q[C_RECT_EN] ? LRW'(cfg_q[C_RECT_K +: RECT_KW]) : LRW'(0));
  assign lat_bit  = lat_rows[3'(lat_cnt_q - 4'd2)];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      lat_q     <= LTW'(LAT_RESET);
      lat_cnt_q <= '0;
    end else if (start) begin
      lat_q     <= '0;
      lat_cnt_q <= 4'(LRW + 1);
    end else if (lat_cnt_q > 4'd1) begin
      lat_q     <= {lat_q[LTW-2:0], 1'b0} + (lat_bit ? LTW'(cfg_q[C_WIDTH +: XW]) : LTW'(0));
      lat_cnt_q <= lat_cnt_q - 4'd1;
    end else if (lat_cnt_q == 4'd1) begin
      lat_q     <= lat_q + LTW'(LAT_C);
      lat_cnt_q <= '0;
    end
  end

  always_comb begin
    reg_rdata_o = '0;
    unique case (reg_addr_i)
      stereo_pkg::REG_ID:
        reg_rdata_o = {stereo_pkg::ID_MAGIC, 4'(CHIN), 4'(CWIN), 8'(D), stereo_pkg::ID_VERSION};
      stereo_pkg::REG_WIDTH:  reg_rdata_o = 32'(regs_q[C_WIDTH +: XW]);
      stereo_pkg::REG_HEIGHT: reg_rdata_o = 32'(regs_q[C_HEIGHT +: (YW-1)]);
      stereo_pkg::REG_P1:     reg_rdata_o = 32'(regs_q[C_P1 +: P1W]);
      stereo_pkg::REG_P2:     reg_rdata_o = 32'(regs_q[C_P2 +: P2W]);
      stereo_pkg::REG_EDGE:   reg_rdata_o = 32'(regs_q[C_EDGE +: EDGEW]);
      stereo_pkg::REG_UNIQ:   reg_rdata_o = 32'(regs_q[C_UNIQ +: UNIQW]);
      stereo_pkg::REG_LR:
        reg_rdata_o = 32'(regs_q[C_LR_TOL +: LR_TOLW]) | (32'(regs_q[C_LR_EN]) << stereo_pkg::LR_EN_BIT);
      stereo_pkg::REG_CTRL:
        reg_rdata_o = (32'(regs_q[C_MEDIAN]) << stereo_pkg::CTRL_MEDIAN_BIT) |
                      (32'(regs_q[C_PARABOLA]) << stereo_pkg::CTRL_PARABOLA_BIT);
      stereo_pkg::REG_STATUS:
        reg_rdata_o = 32'(run_q) | (32'(sticky_q) << stereo_pkg::STATUS_STICKY_LSB) |
                      (32'(frames_q) << stereo_pkg::STATUS_FRAMES_LSB);
      stereo_pkg::REG_LATENCY: reg_rdata_o = lat_cnt_q == '0 ? 32'(lat_q) : '0;
      stereo_pkg::REG_MAX:     reg_rdata_o = {16'(MAX_H), 16'(MAX_W)};
      stereo_pkg::REG_RECT:
        reg_rdata_o = 32'(regs_q[C_RECT_S +: RECT_SW]) |
                      (32'(regs_q[C_RECT_K +: RECT_KW]) << stereo_pkg::RECT_K_LSB) |
                      (32'(regs_q[C_RECT_EN]) << stereo_pkg::RECT_EN_BIT) |
                      (32'(MIN_GS) << stereo_pkg::RECT_MIN_GS_LSB) |
                      (32'(RROWS) << stereo_pkg::RECT_RROWS_LSB);
      stereo_pkg::REG_NODE_SEL: reg_rdata_o = 32'(node_sel_q);
      default: reg_rdata_o = '0;
    endcase
  end

  // ---- step sequencer ----
  logic [XW-1:0]        xs_q;
  logic signed [YW-1:0] ys_q;
  logic [SLW-1:0]       slot_q;   // rectify ring slot of row ys_q (ys_q mod RROWS)
  logic                 room;
  logic                 input_step;   // the current step consumes a pixel pair
  logic                 en;           // this clock takes a step
  logic                 push;
  logic [PW-1:0]                 out_pos;

  // Folding: a step is F clocks (ticks); busy in its F-1 later clocks, which always follow.
  logic                 busy;
  logic                 tick;         // a clock of a step: the folded stages advance
  logic [GW-1:0]        grp;          // group of the census output the folded stages take
  if (F == 1) begin : g_nofold
    assign busy = 1'b0;
    assign grp  = '0;
  end else begin : g_fold
    logic [GW-1:0] ph_q;              // clock of the step (0: a step may start)
    always_ff @(posedge clk_i or negedge rst_ni) begin
      if (!rst_ni) ph_q <= '0;
      else if (tick) ph_q <= (ph_q == GW'(F - 1)) ? '0 : ph_q + GW'(1);
    end
    assign busy = ph_q != '0;
    // The census output of step s is seen in the F ticks after its en: groups 0 .. F-1.
    assign grp = ph_q - GW'(1);
  end
  assign tick = en || busy;

  assign input_step = run_q && (ys_q < $signed({1'b0, cfg_q[C_HEIGHT +: (YW-1)]}));
  assign in_ready_o = room && (!run_q || input_step) && !busy;
  assign start      = room && in_valid_i && in_sof_i && (!run_q || input_step) && !busy;
  assign en         = start || (room && run_q && (!input_step || in_valid_i) && !busy);
  logic take;         // the step consumes the input beat (step 0 included)
  assign take       = start || (input_step && en);
  assign set_drop   = room && in_valid_i && !in_sof_i && !run_q && !busy;
  assign set_trunc  = start && run_q;
  assign set_eol_err = en && input_step && !start &&
                       (in_eol_i != ({1'b0, xs_q} + (XW+1)'(1) == {1'b0, cfg_q[C_WIDTH +: XW]}));

  // Image width of the step being taken: the new frame's register in its start step. Only the
  // step sequencer uses it; the stages get cfg_q, the previous frame's configuration, in the start
  // step: everything they compute in that step belongs to entries the step clears (clr_i = start
  // tags them POS_NONE), so no output word depends on it, and the stages' logic then depends on
  // registers only (a simulator need not re-evaluate it when the inputs change within a clock).
  logic [XW-1:0] step_width;
  assign step_width = start ? regs_q[C_WIDTH +: XW] : cfg_q[C_WIDTH +: XW];
  logic [PW-1:0] step_pos;
  assign step_pos = start ? {1'b1, XW'(0), YW'(0)} : {1'b1, xs_q, ys_q};
  logic [SLW-1:0] step_slot;
  assign step_slot = start ? '0 : slot_q;
  logic step_wrap;    // the step is its row's last: the next one is column 0 of the next row
  assign step_wrap = {1'b0, step_pos[YW +: XW]} + (XW+1)'(1) == {1'b0, step_width};

  assign frame_done = push && out_pos[YW +: XW] + XW'(1) == cfg_q[C_WIDTH +: XW] &&
                      $signed(out_pos[0 +: YW]) + YW'(1) == $signed({1'b0, cfg_q[C_HEIGHT +: (YW-1)]});

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      run_q <= 1'b0;
      xs_q  <= '0;
      ys_q  <= '0;
      slot_q <= '0;
      cfg_q <= CFG_RESET;
    end else if (en) begin
      if (start) cfg_q <= regs_q;
      if (frame_done && !start) begin
        run_q <= 1'b0;
      end else begin
        run_q <= 1'b1;
      end
      if (step_wrap) begin
        xs_q <= '0;
        ys_q <= $signed(step_pos[0 +: YW]) + YW'(1);
        slot_q <= step_slot == SLW'(RROWS - 1) ? '0 : step_slot + SLW'(1);
      end else begin
        xs_q <= step_pos[YW +: XW] + XW'(1);
        ys_q <= $signed(step_pos[0 +: YW]);
        slot_q <= step_slot;
      end
    end
  end

  // ---- stages ----
  logic [NB-1:0] code_l, code_r;
  logic [3:0]    edge_c, edge_k;
  logic [PW-1:0]          pos_c, pos_k, pos_a, pos_s, pos_p, pos_m;
  logic [(D/F)*CW-1:0] cost;
  logic [(D/F)*SW-1:0] sum;
  logic [IW-1:0] dstar;
  logic          sel_valid;
  logic [SW-1:0] sm, s0, sp;
  logic [WW-1:0] word_p, word_m;

  // Rectified pixel entering census in this step (rect_pos): RL steps and, with rectification, K
  // rows behind the step's raw position; the census window's centre (cen_pos) RY rows and RX + 2
  // steps behind that: pos_back(step_pos, K, RL) and pos_back(rect_pos, RY, RX + 2) with the
  // step's width and cfg_q's K. Both are fixed raster offsets of step_pos, so they advance like it
  // (pos_next) and are kept in registers (rect_q, cen_q: the values of the step after the last
  // one) instead of being computed from xs_q, ys_q in the step; a start step takes the values of
  // (0, 0) (cfg_q's K: the previous frame's, as step_pos would give) and loads the next step's
  // from the new frame's registers (regs_q, which become cfg_q in that step).
  logic [7:0]    rect_l, rect_r;
  logic [PW-1:0] rect_pos, cen_pos;
  logic [PW-1:0] rect_q, cen_q;
  logic [PW-1:0] rect_start, cen_start, rect_first, cen_first;
  logic [5:0]    rect_rows, rect_rows_new;
  logic [XW-1:0] width_new;
  assign rect_rows     = cfg_q[C_RECT_EN] ? cfg_q[C_RECT_K +: 6] : 6'd0;
  assign rect_rows_new = regs_q[C_RECT_EN] ? regs_q[C_RECT_K +: 6] : 6'd0;
  assign width_new     = regs_q[C_WIDTH +: XW];
  assign rect_start = pos_back({1'b1, XW'(0), YW'(0)}, 32'(rect_rows), RL, width_new);
  assign cen_start  = pos_back(rect_start, RY, RX + 2, width_new);
  assign rect_first = pos_back(pos_next({1'b1, XW'(0), YW'(0)}, width_new), 32'(rect_rows_new), RL,
                               width_new);
  assign cen_first  = pos_back(rect_first, RY, RX + 2, width_new);
  assign rect_pos   = start ? rect_start : rect_q;
  assign cen_pos    = start ? cen_start : cen_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      rect_q <= '0;
      cen_q  <= '0;
    end else if (en) begin
      rect_q <= start ? rect_first : pos_next(rect_q, cfg_q[C_WIDTH +: XW]);
      cen_q  <= start ? cen_first : pos_next(cen_q, cfg_q[C_WIDTH +: XW]);
    end
  end

  stereo_rectify #(.MAX_W(MAX_W), .MAX_H(MAX_H), .RROWS(RROWS), .MIN_GS(MIN_GS)) u_rectify (
    .clk_i, .en_i(en), .cfg_i(cfg_q), .wr_i(take),
    .pix_l_i(take ? in_left_i : 8'd0), .pix_r_i(take ? in_right_i : 8'd0),
    .xs_i(step_pos[YW +: XW]), .ys_i(step_pos[0 +: YW]), .slot_i(step_slot),
    .start_i(start), .yr_i(ys_q), .nrow_i(step_wrap), .start_lag_i(regs_q[C_RECT_K +: 6]),
    .start_gs_i(regs_q[C_RECT_S +: 3]),
    .tw_i(tw), .tw_cam_i(node_sel_q[stereo_pkg::NODE_CAM_BIT]), .tw_j_i(node_sel_q[NCW +: NRW]),
    .tw_n_i(node_sel_q[NCW-1:0]),
    .tw_x_i(node_x_q), .tw_y_i(reg_wdata_i), .pix_l_o(rect_l), .pix_r_o(rect_r)
  );

  stereo_census #(.MAX_W(MAX_W), .CWIN(CWIN), .CHIN(CHIN)) u_census (
    .clk_i, .en_i(en), .clr_i(start), .cfg_i(cfg_q), .xs_i(rect_pos[YW +: XW]),
    .pix_l_i(rect_l), .pix_r_i(rect_r),
    .pos_i(cen_pos),
    .code_l_o(code_l), .code_r_o(code_r), .edge_o(edge_c), .pos_o(pos_c)
  );

  // Folded stages: one token (pixel, group of D/F disparities) per tick.
  logic [GW-1:0] grp_k, grp_kah, grp_a;
  stereo_costs #(.D(D), .NB(NB), .F(F)) u_costs (
    .clk_i, .en_i(tick), .clr_i(start), .code_l_i(code_l), .code_r_i(code_r), .edge_i(edge_c),
    .pos_i(pos_c), .grp_i(grp), .cost_o(cost), .edge_o(edge_k), .pos_o(pos_k), .grp_o(grp_k),
    .grp_ah_o(grp_kah)
  );

  stereo_aggregate #(.MAX_W(MAX_W), .D(D), .NB(NB), .F(F)) u_aggregate (
    .clk_i, .en_i(tick), .clr_i(start), .cfg_i(cfg_q), .cost_i(cost), .edge_i(edge_k),
    .pos_i(pos_k), .grp_i(grp_k), .grp_ah_i(grp_kah), .sum_o(sum),
    .pos_o(pos_a), .grp_o(grp_a)
  );

  stereo_select #(.D(D), .F(F)) u_select (
    .clk_i, .en_i(tick), .clr_i(start), .cfg_i(cfg_q), .sum_i(sum), .pos_i(pos_a), .grp_i(grp_a),
    .dstar_o(dstar), .valid_o(sel_valid), .sm_o(sm), .s0_o(s0), .sp_o(sp), .pos_o(pos_s)
  );

  stereo_subpixel #(.D(D)) u_subpixel (
    .clk_i, .en_i(en), .clr_i(start), .cfg_i(cfg_q), .dstar_i(dstar), .valid_i(sel_valid),
    .sm_i(sm), .s0_i(s0), .sp_i(sp), .pos_i(pos_s), .word_o(word_p), .pos_o(pos_p)
  );

  stereo_median #(.MAX_W(MAX_W)) u_median (
    .clk_i, .en_i(en), .clr_i(start), .cfg_i(cfg_q), .word_i(word_p), .pos_i(pos_p),
    .word_o(word_m), .pos_o(pos_m)
  );

  assign out_pos = pos_m;
  assign push    = en && !start && pos_in_frame(pos_m, cfg_q[C_HEIGHT +: (YW-1)]);

  stereo_output u_output (
    .clk_i, .rst_ni, .clr_i(1'b0), .push_i(push), .word_i(word_m),
    .sof_i(pos_m[YW +: XW] == '0 && $signed(pos_m[0 +: YW]) == '0),
    .eol_i({1'b0, pos_m[YW +: XW]} + (XW+1)'(1) == {1'b0, cfg_q[C_WIDTH +: XW]}),
    .room_o(room), .valid_o(out_valid_o), .ready_i(out_ready_i), .data_o(out_data_o),
    .sof_o(out_sof_o), .eol_o(out_eol_o)
  );

`ifndef SYNTHESIS
  // Stream stability: a beat that is not taken stays unchanged (input: checks the source).
  logic        in_hold_q, out_hold_q;
  logic [17:0] in_beat_q;
  logic [17:0] out_beat_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      in_hold_q  <= 1'b0;
      out_hold_q <= 1'b0;
      in_beat_q  <= '0;
      out_beat_q <= '0;
    end else begin
      in_hold_q  <= in_valid_i && !in_ready_o;
      out_hold_q <= out_valid_o && !out_ready_i;
      in_beat_q  <= {in_sof_i, in_eol_i, in_left_i, in_right_i};
      out_beat_q <= {out_sof_o, out_eol_o, out_data_o};
    end
  end
  always_ff @(posedge clk_i) begin
    if (rst_ni) begin
      assert (!in_hold_q || (in_valid_i && in_beat_q == {in_sof_i, in_eol_i, in_left_i, in_right_i}))
        else $error("input beat changed while stalled");
      assert (!out_hold_q || (out_valid_o && out_beat_q == {out_sof_o, out_eol_o, out_data_o}))
        else $error("output beat changed while stalled");
      assert (!(out_valid_o && out_data_o > 16'(8 * (D - 1)))) else $error("word out of range");
      assert (!push || pos_m[YW +: XW] < cfg_q[C_WIDTH +: XW]) else $error("output column out of range");
      // The registered positions are the fixed raster offsets of the step's position.
      if (en && step_width >= XW'(RX + 2 > RL ? RX + 2 : RL)) begin
        assert (rect_pos == pos_back(step_pos, 32'(rect_rows), RL, step_width))
          else $error("rectify position is not the step's position %0d rows, %0d steps back", rect_rows, RL);
        assert (cen_pos == pos_back(rect_pos, RY, RX + 2, step_width))
          else $error("census centre is not the rectify position %0d rows, %0d steps back", RY, RX + 2);
      end
    end
  end
`endif
endmodule

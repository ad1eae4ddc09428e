// SPDX-License-Identifier: Apache-2.0
// The glasses' FPGA board logic around the stereo pipeline (hw/glasses/README.md): two MT9V034
// receivers (PIXCLK domains) -> CDC FIFOs -> pair aligner -> stereo_top -> framer -> link FIFO
// -> FX2LP slave-FIFO writer (IFCLK domain); the sensor trigger and microsecond clock; the
// sensor-bus I2C master with its initialisation table; the bridge's register bus (I2C slave) and
// the board registers. No inout ports: the I2C lines are split into line inputs and pull-low
// enables (glasses_board_top adds the pads). This is the Verilator system test's top level.
module glasses_board #(
  parameter int          MAX_W       = 752,
  parameter int          MAX_H       = 480,
  parameter int          D           = 64,
  parameter int          CWIN        = 9,
  parameter int          CHIN        = 7,
  parameter int          RROWS       = 42,
  // stereo_top's folding: D/F disparity lanes, F clocks per pixel. clk_sys is then the pipeline
  // clock and must be at least F times the pixel rate the sensors deliver (rtl/README.md "Clock and
  // rate table"); at 33.333 MHz, F = 2 takes 752x480 at 30 frames/s with spread rows.
  parameter int          F           = 1,
  parameter logic [31:0] BUILD_ID    = 32'h0,
  parameter int          SYS_CLK_KHZ = 33333,   // clk_sys in kHz (microsecond clock, I2C rate)
  parameter int          SENSOR_FIFO_DEPTH = 1024,
  parameter int          LINK_FIFO_DEPTH   = 4096,
  parameter bit          IMAGE_SLOT        = 1'b0,   // 0 golden (factory) image, 1 update image
  parameter int          FLASH_POLL_GAP    = 1024    // clocks between READ STATUS polls
) (
  input  logic        osc_i,
  input  logic        rst_ni,
  // sensors: clock, trigger, configuration bus (open drain)
  output logic        sensor_sysclk_o,
  output logic        sensor_trigger_o,
  output logic        sensor_scl_oe_o,
  output logic        sensor_sda_oe_o,
  input  logic        sensor_scl_i,
  input  logic        sensor_sda_i,
  // left sensor's parallel output
  input  logic        sl_pixclk_i,
  input  logic        sl_lv_i,
  input  logic        sl_fv_i,
  input  logic [9:0]  sl_data_i,
  // right sensor's parallel output
  input  logic        sr_pixclk_i,
  input  logic        sr_lv_i,
  input  logic        sr_fv_i,
  input  logic [9:0]  sr_data_i,
  // FX2LP slave FIFO
  input  logic        fx2_ifclk_i,
  output logic [15:0] fx2_fd_o,
  output logic [1:0]  fx2_fifoadr_o,
  output logic        fx2_slwr_no,
  output logic        fx2_pktend_no,
  output logic        fx2_sloe_no,
  output logic        fx2_slrd_no,
  input  logic        fx2_flaga_i,
  input  logic        fx2_flagb_i,
  // FX2LP register bus (I2C, open drain)
  input  logic        fx2_scl_i,
  input  logic        fx2_sda_i,
  output logic        fx2_sda_oe_o,
  output logic        fx2_scl_oe_o,
  // SPI flash on the FPGA's configuration pins (user I/O after configuration)
  output logic        flash_sck_o,
  output logic        flash_cs_no,
  output logic        flash_mosi_o,
  input  logic        flash_miso_i,
  output logic        flash_wp_no,
  // ICAP pins (simulation; in synthesis ICAP_SPARTAN6 sits inside glasses_icap_if)
  output logic        icap_clk_o,
  output logic        icap_ce_no,
  output logic        icap_write_no,
  output logic [15:0] icap_i_o,
  input  logic [15:0] icap_o_i,
  input  logic        icap_busy_i,
  output logic [1:0]  led_o
);
  `include "link_protocol.svh"

  localparam int I2C_QUARTER = (SYS_CLK_KHZ + 1599) / 1600;   // 400 kHz or a little slower
  localparam int LINK_AW = $clog2(LINK_FIFO_DEPTH);

  // ---- clocks and resets ----
  logic clk_sys, locked, rst_board_n, ifclk, ifclk_locked, rst_ifclk_n;
  logic rst_sys_n, rst_l_n, rst_r_n, rst_if_n;

  glasses_clocks u_clocks (
    .osc_i, .fx2_ifclk_i, .clk_sys_o(clk_sys), .sensor_sysclk_o, .locked_o(locked),
    .ifclk_o(ifclk), .ifclk_locked_o(ifclk_locked)
  );
  assign rst_board_n = rst_ni && locked;
  assign rst_ifclk_n = rst_board_n && ifclk_locked;

  glasses_reset_sync u_rst_sys (.clk_i(clk_sys),     .rst_ni(rst_board_n), .rst_no(rst_sys_n));
  glasses_reset_sync u_rst_l   (.clk_i(sl_pixclk_i), .rst_ni(rst_board_n), .rst_no(rst_l_n));
  glasses_reset_sync u_rst_r   (.clk_i(sr_pixclk_i), .rst_ni(rst_board_n), .rst_no(rst_r_n));
  glasses_reset_sync u_rst_if  (.clk_i(ifclk),       .rst_ni(rst_ifclk_n), .rst_no(rst_if_n));

  // ---- register bus and board registers ----
  logic        bus_we, bus_re;
  logic [7:0]  bus_addr;
  logic [31:0] bus_wdata, bus_rdata, flash_rdata;

  glasses_i2c_slave u_i2c_slave (
    .clk_i(clk_sys), .rst_ni(rst_sys_n),
    .scl_i(fx2_scl_i), .sda_i(fx2_sda_i), .sda_oe_o(fx2_sda_oe_o), .scl_oe_o(fx2_scl_oe_o),
    .reg_we_o(bus_we), .reg_addr_o(bus_addr), .reg_wdata_o(bus_wdata), .reg_rdata_i(bus_rdata),
    .reg_re_o(bus_re)
  );

  logic        pipe_we;
  logic [3:0]  pipe_addr;
  logic [31:0] pipe_wdata, pipe_rdata;
  logic [11:0] width, height;
  logic        stream_en, sensor_run, mode_320;
  logic [1:0]  format;
  logic [3:0]  divider;
  logic [31:0] config_id, frame_period, exposure;
  logic        sreg_go, sreg_read, sreg_busy, sreg_nack;
  logic [1:0]  sreg_sensors;
  logic [7:0]  sreg_addr;
  logic [15:0] sreg_wdata, sreg_rdata;
  logic        sinit_go, sinit_done, sinit_failed;
  logic [31:0] cnt_frames, cnt_dropped, cnt_aborted, cnt_sensor_errors, cnt_misaligned;
  logic [31:0] cnt_overflows, cnt_i2c_errors, time_us, frame_time;
  logic        cnt_clear;

  glasses_regs #(.MAX_W(MAX_W), .MAX_H(MAX_H), .BUILD_ID(BUILD_ID)) u_regs (
    .clk_i(clk_sys), .rst_ni(rst_sys_n),
    .we_i(bus_we), .addr_i(bus_addr), .wdata_i(bus_wdata), .rdata_o(bus_rdata),
    .pipe_we_o(pipe_we), .pipe_addr_o(pipe_addr), .pipe_wdata_o(pipe_wdata), .pipe_rdata_i(pipe_rdata),
    .width_o(width), .height_o(height),
    .stream_en_o(stream_en), .format_o(format), .divider_o(divider), .config_id_o(config_id),
    .sensor_run_o(sensor_run), .mode_320_o(mode_320), .frame_period_o(frame_period),
    .exposure_o(exposure),
    .sensor_reg_go_o(sreg_go), .sensor_reg_read_o(sreg_read), .sensor_reg_sensors_o(sreg_sensors),
    .sensor_reg_addr_o(sreg_addr), .sensor_reg_wdata_o(sreg_wdata), .sensor_reg_busy_i(sreg_busy),
    .sensor_reg_nack_i(sreg_nack), .sensor_reg_rdata_i(sreg_rdata),
    .sensor_init_o(sinit_go), .sensor_init_done_i(sinit_done), .sensor_init_failed_i(sinit_failed),
    .cnt_frames_i(cnt_frames), .cnt_dropped_i(cnt_dropped), .cnt_aborted_i(cnt_aborted),
    .cnt_sensor_errors_i(cnt_sensor_errors), .cnt_misaligned_i(cnt_misaligned),
    .cnt_overflows_i(cnt_overflows), .cnt_i2c_errors_i(cnt_i2c_errors), .cnt_clear_o(cnt_clear),
    .time_us_i(time_us), .flash_rdata_i(flash_rdata)
  );

  // ---- SPI flash, boot logic, ICAP (registers 0x30..0x39) ----
  glasses_flash #(
    .POLL_GAP(FLASH_POLL_GAP), .CLOCKS_PER_SECOND(32'(SYS_CLK_KHZ) * 32'd1000)
  ) u_flash (
    .clk_i(clk_sys), .rst_ni(rst_sys_n), .image_slot_i(IMAGE_SLOT),
    .we_i(bus_we), .re_i(bus_re), .addr_i(bus_addr), .wdata_i(bus_wdata), .rdata_o(flash_rdata),
    .flash_sck_o, .flash_cs_no, .flash_mosi_o, .flash_miso_i, .flash_wp_no,
    .icap_clk_o, .icap_ce_no, .icap_write_no, .icap_i_o, .icap_o_i, .icap_busy_i
  );

  // ---- sensor bus ----
  glasses_sensor_init #(.QUARTER(I2C_QUARTER)) u_sensor_init (
    .clk_i(clk_sys), .rst_ni(rst_sys_n),
    .mode_320_i(mode_320), .init_i(sinit_go), .init_done_o(sinit_done), .init_failed_o(sinit_failed),
    .reg_go_i(sreg_go), .reg_read_i(sreg_read), .reg_sensors_i(sreg_sensors), .reg_addr_i(sreg_addr),
    .reg_wdata_i(sreg_wdata), .reg_busy_o(sreg_busy), .reg_nack_o(sreg_nack), .reg_rdata_o(sreg_rdata),
    .cnt_clear_i(cnt_clear), .i2c_errors_o(cnt_i2c_errors),
    .scl_oe_o(sensor_scl_oe_o), .sda_oe_o(sensor_sda_oe_o), .scl_i(sensor_scl_i), .sda_i(sensor_sda_i)
  );

  glasses_sensor_trigger #(.SYS_CLK_KHZ(SYS_CLK_KHZ)) u_trigger (
    .clk_i(clk_sys), .rst_ni(rst_sys_n),
    .run_i(sensor_run), .period_us_i(frame_period), .exposure_us_i(exposure), .fv_left_i(sl_fv_i),
    .trigger_o(sensor_trigger_o), .time_us_o(time_us), .frame_time_o(frame_time)
  );

  // ---- sensor receivers and their FIFOs ----
  logic [23:0] size_l, size_r;
  glasses_sync #(.WIDTH(24)) u_size_l (.clk_i(sl_pixclk_i), .rst_ni(rst_l_n), .d_i({width, height}), .q_o(size_l));
  glasses_sync #(.WIDTH(24)) u_size_r (.clk_i(sr_pixclk_i), .rst_ni(rst_r_n), .d_i({width, height}), .q_o(size_r));

  logic        l_wvalid, l_wready, r_wvalid, r_wready;
  logic [10:0] l_wbeat, r_wbeat;
  logic        l_valid, l_ready, r_valid, r_ready;
  logic [10:0] l_beat, r_beat;

  glasses_sensor_rx u_rx_l (
    .pixclk_i(sl_pixclk_i), .rst_ni(rst_l_n), .lv_i(sl_lv_i), .fv_i(sl_fv_i), .data_i(sl_data_i),
    .width_i(size_l[23:12]), .height_i(size_l[11:0]),
    .beat_valid_o(l_wvalid), .beat_ready_i(l_wready), .beat_o(l_wbeat)
  );
  glasses_sensor_rx u_rx_r (
    .pixclk_i(sr_pixclk_i), .rst_ni(rst_r_n), .lv_i(sr_lv_i), .fv_i(sr_fv_i), .data_i(sr_data_i),
    .width_i(size_r[23:12]), .height_i(size_r[11:0]),
    .beat_valid_o(r_wvalid), .beat_ready_i(r_wready), .beat_o(r_wbeat)
  );

  glasses_cdc_fifo #(.WIDTH(11), .DEPTH(SENSOR_FIFO_DEPTH)) u_fifo_l (
    .wclk_i(sl_pixclk_i), .wrst_ni(rst_l_n), .wvalid_i(l_wvalid), .wready_o(l_wready), .wdata_i(l_wbeat),
    .wlevel_o(),
    .rclk_i(clk_sys), .rrst_ni(rst_sys_n), .rvalid_o(l_valid), .rready_i(l_ready), .rdata_o(l_beat)
  );
  glasses_cdc_fifo #(.WIDTH(11), .DEPTH(SENSOR_FIFO_DEPTH)) u_fifo_r (
    .wclk_i(sr_pixclk_i), .wrst_ni(rst_r_n), .wvalid_i(r_wvalid), .wready_o(r_wready), .wdata_i(r_wbeat),
    .wlevel_o(),
    .rclk_i(clk_sys), .rrst_ni(rst_sys_n), .rvalid_o(r_valid), .rready_i(r_ready), .rdata_o(r_beat)
  );

  // ---- pair aligner and the pipeline ----
  logic        in_valid, in_ready, in_sof, in_eol, frame_start;
  logic [7:0]  in_left, in_right;
  logic [31:0] frame_no;

  glasses_pair_align u_align (
    .clk_i(clk_sys), .rst_ni(rst_sys_n), .cnt_clear_i(cnt_clear),
    .l_valid_i(l_valid), .l_ready_o(l_ready), .l_beat_i(l_beat),
    .r_valid_i(r_valid), .r_ready_o(r_ready), .r_beat_i(r_beat),
    .out_valid_o(in_valid), .out_ready_i(in_ready), .out_left_o(in_left), .out_right_o(in_right),
    .out_sof_o(in_sof), .out_eol_o(in_eol),
    .frame_start_o(frame_start), .frame_no_o(frame_no),
    .sensor_errors_o(cnt_sensor_errors), .misaligned_o(cnt_misaligned)
  );

  logic        out_valid, out_sof, out_eol;
  logic [15:0] out_data;

  stereo_top #(
    .MAX_W(MAX_W), .MAX_H(MAX_H), .D(D), .CWIN(CWIN), .CHIN(CHIN), .RROWS(RROWS), .MIN_GS(4), .F(F)
  ) u_stereo (
    .clk_i(clk_sys), .rst_ni(rst_sys_n),
    .reg_we_i(pipe_we), .reg_addr_i(pipe_addr), .reg_wdata_i(pipe_wdata), .reg_rdata_o(pipe_rdata),
    .in_valid_i(in_valid), .in_ready_o(in_ready), .in_left_i(in_left), .in_right_i(in_right),
    .in_sof_i(in_sof), .in_eol_i(in_eol),
    .out_valid_o(out_valid), .out_ready_i(1'b1), .out_data_o(out_data), .out_sof_o(out_sof),
    .out_eol_o(out_eol)
  );

  // ---- framer, link FIFO, FX2 writer ----
  logic        link_wvalid, link_wready;
  logic [16:0] link_wdata, link_rdata;
  logic [LINK_AW:0] link_level;
  logic        link_rvalid, link_rready;

  glasses_framer u_framer (
    .clk_i(clk_sys), .rst_ni(rst_sys_n),
    .stream_en_i(stream_en), .format_i(format), .divider_i(divider), .config_id_i(config_id),
    .start_i(frame_start), .frame_no_i(frame_no), .time_i(frame_time), .width_i(width), .height_i(height),
    .pipe_valid_i(out_valid), .pipe_data_i(out_data), .pipe_sof_i(out_sof),
    .raw_valid_i(in_valid && in_ready), .raw_left_i(in_left), .raw_right_i(in_right), .raw_sof_i(in_sof),
    .sensor_errors_i(cnt_sensor_errors), .misaligned_i(cnt_misaligned), .cnt_clear_i(cnt_clear),
    .fifo_valid_o(link_wvalid), .fifo_ready_i(link_wready), .fifo_data_o(link_wdata),
    .fifo_level_i(13'(link_level)),
    .cnt_frames_o(cnt_frames), .cnt_dropped_o(cnt_dropped), .cnt_aborted_o(cnt_aborted),
    .cnt_overflows_o(cnt_overflows)
  );

  glasses_cdc_fifo #(.WIDTH(17), .DEPTH(LINK_FIFO_DEPTH)) u_fifo_link (
    .wclk_i(clk_sys), .wrst_ni(rst_sys_n), .wvalid_i(link_wvalid), .wready_o(link_wready),
    .wdata_i(link_wdata), .wlevel_o(link_level),
    .rclk_i(ifclk), .rrst_ni(rst_if_n), .rvalid_o(link_rvalid), .rready_i(link_rready),
    .rdata_o(link_rdata)
  );

  glasses_fx2_writer u_fx2 (
    .ifclk_i(ifclk), .rst_ni(rst_if_n),
    .fifo_valid_i(link_rvalid), .fifo_ready_o(link_rready), .fifo_data_i(link_rdata),
    .fd_o(fx2_fd_o), .fifoadr_o(fx2_fifoadr_o), .slwr_no(fx2_slwr_no), .pktend_no(fx2_pktend_no),
    .sloe_no(fx2_sloe_no), .slrd_no(fx2_slrd_no), .flaga_i(fx2_flaga_i), .flagb_i(fx2_flagb_i)
  );

  // ---- LEDs: 0 toggles with every frame sent whole, 1 = the sensors are configured ----
  assign led_o = {sinit_done && !sinit_failed, cnt_frames[0]};

`ifndef SYNTHESIS
  initial begin
    assert (LINK_FIFO_DEPTH == 32'(LP_LINK_FIFO_WORDS)) else $error("link FIFO depth differs from the protocol");
  end
`endif
endmodule

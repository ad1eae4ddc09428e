// SPDX-License-Identifier: Apache-2.0
// Synthesis top of the glasses board (XC6SLX75, pins in hw/glasses/glasses.ucf): glasses_board
// plus the pads of the two open-drain I2C buses. In synthesis (SYNTHESIS defined) each line is an
// IOBUF whose output is tied low and enabled by the pull-low request (T = 0 drives); otherwise a
// behavioural tri-state with the same meaning. The other pins map one to one (synth_xilinx inserts
// their IBUF/OBUF).
module glasses_board_top #(
  parameter int          MAX_W    = 752,
  parameter int          MAX_H    = 480,
  parameter int          D        = 64,
  parameter int          CWIN     = 9,
  parameter int          CHIN     = 7,
  parameter int          RROWS    = 42,
  parameter int          F        = 1,     // stereo_top's folding (rtl/README.md "Folding")
  parameter logic [31:0] BUILD_ID = 32'h0,
  parameter bit          IMAGE_SLOT = 1'b0   // 0 golden (factory) image, 1 update image
) (
  input  logic        osc_i,
  input  logic        rst_ni,
  output logic        sensor_sysclk_o,
  output logic        sensor_trigger_o,
  inout  wire         sensor_scl_io,
  inout  wire         sensor_sda_io,
  input  logic        sl_pixclk_i,
  input  logic        sl_lv_i,
  input  logic        sl_fv_i,
  input  logic [9:0]  sl_data_i,
  input  logic        sr_pixclk_i,
  input  logic        sr_lv_i,
  input  logic        sr_fv_i,
  input  logic [9:0]  sr_data_i,
  input  logic        fx2_ifclk_i,
  output logic [15:0] fx2_fd_o,
  output logic [1:0]  fx2_fifoadr_o,
  output logic        fx2_slwr_no,
  output logic        fx2_pktend_no,
  output logic        fx2_sloe_no,
  output logic        fx2_slrd_no,
  input  logic        fx2_flaga_i,
  input  logic        fx2_flagb_i,
  inout  wire         fx2_scl_io,
  inout  wire         fx2_sda_io,
  output logic        flash_sck_o,    // IO_L1P_CCLK_2 (CCLK)
  output logic        flash_cs_no,    // IO_L65N_CSO_B_2 (CSO_B)
  output logic        flash_mosi_o,   // IO_L3N_MOSI_CSI_B_MISO0_2 (MOSI)
  input  logic        flash_miso_i,   // IO_L3P_D0_DIN_MISO_MISO1_2 (DIN)
  output logic        flash_wp_no,    // the flash's W#
  output logic [1:0]  led_o
);
  logic sensor_scl_oe, sensor_sda_oe, sensor_scl, sensor_sda;
  logic fx2_scl_oe, fx2_sda_oe, fx2_scl, fx2_sda;

`ifdef SYNTHESIS
  IOBUF u_pad_sensor_scl (.I(1'b0), .T(!sensor_scl_oe), .O(sensor_scl), .IO(sensor_scl_io));
  IOBUF u_pad_sensor_sda (.I(1'b0), .T(!sensor_sda_oe), .O(sensor_sda), .IO(sensor_sda_io));
  IOBUF u_pad_fx2_scl    (.I(1'b0), .T(!fx2_scl_oe),    .O(fx2_scl),    .IO(fx2_scl_io));
  IOBUF u_pad_fx2_sda    (.I(1'b0), .T(!fx2_sda_oe),    .O(fx2_sda),    .IO(fx2_sda_io));
`else
  assign sensor_scl_io = sensor_scl_oe ? 1'b0 : 1'bz;
  assign sensor_sda_io = sensor_sda_oe ? 1'b0 : 1'bz;
  assign fx2_scl_io    = fx2_scl_oe ? 1'b0 : 1'bz;
  assign fx2_sda_io    = fx2_sda_oe ? 1'b0 : 1'bz;
  assign sensor_scl    = sensor_scl_io;
  assign sensor_sda    = sensor_sda_io;
  assign fx2_scl       = fx2_scl_io;
  assign fx2_sda       = fx2_sda_io;
`endif

  // The ICAP pins of glasses_board are for simulation: in synthesis ICAP_SPARTAN6 is inside
  // glasses_icap_if and these are unused.
  logic        icap_clk, icap_ce_n, icap_write_n;
  logic [15:0] icap_i;
  logic        unused_icap;
  assign unused_icap = ^{icap_clk, icap_ce_n, icap_write_n, icap_i};

  glasses_board #(
    .MAX_W(MAX_W), .MAX_H(MAX_H), .D(D), .CWIN(CWIN), .CHIN(CHIN), .RROWS(RROWS), .F(F), .BUILD_ID(BUILD_ID),
    .IMAGE_SLOT(IMAGE_SLOT)
  ) u_board (
    .osc_i, .rst_ni,
    .sensor_sysclk_o, .sensor_trigger_o,
    .sensor_scl_oe_o(sensor_scl_oe), .sensor_sda_oe_o(sensor_sda_oe),
    .sensor_scl_i(sensor_scl), .sensor_sda_i(sensor_sda),
    .sl_pixclk_i, .sl_lv_i, .sl_fv_i, .sl_data_i,
    .sr_pixclk_i, .sr_lv_i, .sr_fv_i, .sr_data_i,
    .fx2_ifclk_i, .fx2_fd_o, .fx2_fifoadr_o, .fx2_slwr_no, .fx2_pktend_no, .fx2_sloe_no, .fx2_slrd_no,
    .fx2_flaga_i, .fx2_flagb_i,
    .fx2_scl_i(fx2_scl), .fx2_sda_i(fx2_sda), .fx2_sda_oe_o(fx2_sda_oe), .fx2_scl_oe_o(fx2_scl_oe),
    .flash_sck_o, .flash_cs_no, .flash_mosi_o, .flash_miso_i, .flash_wp_no,
    .icap_clk_o(icap_clk), .icap_ce_no(icap_ce_n), .icap_write_no(icap_write_n), .icap_i_o(icap_i),
    .icap_o_i(16'h0000), .icap_busy_i(1'b0),
    .led_o
  );
endmodule

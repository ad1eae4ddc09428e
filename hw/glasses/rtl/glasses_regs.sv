// SPDX-License-Identifier: Apache-2.0
// The board registers 0x10..0x28 (docs/protocol.md, "Board registers"; 0x30..0x39 come from
// glasses_flash) on the register bus of
// glasses_i2c_slave; 0x00..0x0F pass to stereo_top's register port (pipe_*). The pipeline's WIDTH
// (0x1) and HEIGHT (0x2) writes are also kept here (same fields and reset values as stereo_top)
// for the framer's header and the sensor receivers' line checks. Reads are combinational.
module glasses_regs #(
  parameter int          MAX_W       = 752,
  parameter int          MAX_H       = 480,
  parameter logic [31:0] BUILD_ID    = 32'h0,
  parameter logic [7:0]  BOARD_REV   = 8'h01,
  parameter logic [7:0]  TOP_VERSION = 8'h01
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  // register bus
  input  logic        we_i,
  input  logic [7:0]  addr_i,
  input  logic [31:0] wdata_i,
  output logic [31:0] rdata_o,
  // stereo_top's register port
  output logic        pipe_we_o,
  output logic [3:0]  pipe_addr_o,
  output logic [31:0] pipe_wdata_o,
  input  logic [31:0] pipe_rdata_i,
  output logic [11:0] width_o,
  output logic [11:0] height_o,
  // configuration
  output logic        stream_en_o,
  output logic [1:0]  format_o,
  output logic [3:0]  divider_o,
  output logic [31:0] config_id_o,
  output logic        sensor_run_o,
  output logic        mode_320_o,
  output logic [31:0] frame_period_o,
  output logic [31:0] exposure_o,
  // sensor bus
  output logic        sensor_reg_go_o,
  output logic        sensor_reg_read_o,
  output logic [1:0]  sensor_reg_sensors_o,
  output logic [7:0]  sensor_reg_addr_o,
  output logic [15:0] sensor_reg_wdata_o,
  input  logic        sensor_reg_busy_i,
  input  logic        sensor_reg_nack_i,
  input  logic [15:0] sensor_reg_rdata_i,
  output logic        sensor_init_o,
  input  logic        sensor_init_done_i,
  input  logic        sensor_init_failed_i,
  // counters
  input  logic [31:0] cnt_frames_i,
  input  logic [31:0] cnt_dropped_i,
  input  logic [31:0] cnt_aborted_i,
  input  logic [31:0] cnt_sensor_errors_i,
  input  logic [31:0] cnt_misaligned_i,
  input  logic [31:0] cnt_overflows_i,
  input  logic [31:0] cnt_i2c_errors_i,
  output logic        cnt_clear_o,
  input  logic [31:0] time_us_i,
  // the flash and boot block (glasses_flash) decodes 0x30..0x39 itself; its read data
  input  logic [31:0] flash_rdata_i
);
  `include "link_protocol.svh"

  logic [11:0] width_q, height_q;
  logic        stream_en_q;
  logic [1:0]  format_q;
  logic [3:0]  divider_q;
  logic [31:0] config_id_q, frame_period_q, exposure_q;
  logic        run_q, mode_320_q;

  logic pipe_sel;
  assign pipe_sel     = addr_i <= 8'(LP_REG_PIPELINE_LAST);
  assign pipe_we_o    = we_i && pipe_sel;
  assign pipe_addr_o  = addr_i[3:0];
  assign pipe_wdata_o = wdata_i;

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      width_q        <= 12'(MAX_W);
      height_q       <= 12'(MAX_H);
      stream_en_q    <= 1'b0;
      format_q       <= 2'(LP_FORMAT_DISPARITY);
      divider_q      <= '0;
      config_id_q    <= '0;
      run_q          <= 1'b0;
      mode_320_q     <= MAX_W < 752;
      frame_period_q <= 32'd33333;
      exposure_q     <= 32'd5000;
    end else if (we_i) begin
      unique case (addr_i)
        // stereo_pkg::REG_WIDTH, REG_HEIGHT (literals here: GlassesBoard.I2cSlaveRegisters compiles
        // this file without rtl/stereo_pkg.sv)
        8'h01: width_q <= wdata_i[11:0];
        8'h02: height_q <= wdata_i[11:0];
        8'(LP_REG_STREAM): begin
          stream_en_q <= wdata_i[0];
          format_q    <= wdata_i[3:2];
          divider_q   <= wdata_i[11:8];
        end
        8'(LP_REG_CONFIG_ID): config_id_q <= wdata_i;
        8'(LP_REG_SENSOR_CTRL): begin
          run_q      <= wdata_i[0];
          mode_320_q <= wdata_i[1];
        end
        8'(LP_REG_FRAME_PERIOD): frame_period_q <= wdata_i;
        8'(LP_REG_EXPOSURE): exposure_q <= wdata_i;
        default: ;
      endcase
    end
  end

  assign sensor_reg_go_o      = we_i && addr_i == 8'(LP_REG_SENSOR_REG) && wdata_i[5'(LP_SENSOR_REG_GO)];
  assign sensor_reg_read_o    = wdata_i[5'(LP_SENSOR_REG_READ)];
  assign sensor_reg_sensors_o = wdata_i[29:28];
  assign sensor_reg_addr_o    = wdata_i[23:16];
  assign sensor_reg_wdata_o   = wdata_i[15:0];
  assign sensor_init_o        = we_i && addr_i == 8'(LP_REG_SENSOR_INIT);
  assign cnt_clear_o          = we_i && addr_i == 8'(LP_REG_CNT_CLEAR);

  always_comb begin
    if (pipe_sel) begin
      rdata_o = pipe_rdata_i;
    end else begin
      unique case (addr_i)
        8'(LP_REG_BOARD_ID):      rdata_o = {16'(LP_BOARD_ID_MAGIC), BOARD_REV, TOP_VERSION};
        8'(LP_REG_BUILD_ID):      rdata_o = BUILD_ID;
        8'(LP_REG_PROTOCOL):      rdata_o = 32'(LP_PROTOCOL_VERSION);
        8'(LP_REG_STREAM):        rdata_o = {20'd0, divider_q, 4'd0, format_q, 1'b0, stream_en_q};
        8'(LP_REG_CONFIG_ID):     rdata_o = config_id_q;
        8'(LP_REG_SENSOR_CTRL):   rdata_o = {30'd0, mode_320_q, run_q};
        8'(LP_REG_FRAME_PERIOD):  rdata_o = frame_period_q;
        8'(LP_REG_EXPOSURE):      rdata_o = exposure_q;
        8'(LP_REG_SENSOR_REG):    rdata_o = {sensor_reg_busy_i, sensor_reg_nack_i, 14'd0, sensor_reg_rdata_i};
        8'(LP_REG_SENSOR_INIT):   rdata_o = {30'd0, sensor_init_failed_i, sensor_init_done_i};
        8'(LP_REG_CNT_FRAMES):    rdata_o = cnt_frames_i;
        8'(LP_REG_CNT_DROPPED):   rdata_o = cnt_dropped_i;
        8'(LP_REG_CNT_ABORTED):   rdata_o = cnt_aborted_i;
        8'(LP_REG_CNT_SENSOR_ERRORS): rdata_o = cnt_sensor_errors_i;
        8'(LP_REG_CNT_MISALIGNED): rdata_o = cnt_misaligned_i;
        8'(LP_REG_CNT_OVERFLOWS): rdata_o = cnt_overflows_i;
        8'(LP_REG_CNT_I2C_ERRORS): rdata_o = cnt_i2c_errors_i;
        8'(LP_REG_TIME_US):       rdata_o = time_us_i;
        8'(LP_REG_FLASH_CMD), 8'(LP_REG_FLASH_ADDR), 8'(LP_REG_FLASH_LEN), 8'(LP_REG_FLASH_DATA),
        8'(LP_REG_FLASH_STATUS), 8'(LP_REG_FLASH_JEDEC), 8'(LP_REG_FLASH_UNLOCK), 8'(LP_REG_BOOT_STATUS),
        8'(LP_REG_BOOT_CTRL), 8'(LP_REG_BOOT_TIMEOUT): rdata_o = flash_rdata_i;
        default:                  rdata_o = '0;
      endcase
    end
  end

  assign width_o        = width_q;
  assign height_o       = height_q;
  assign stream_en_o    = stream_en_q;
  assign format_o       = format_q;
  assign divider_o      = divider_q;
  assign config_id_o    = config_id_q;
  assign sensor_run_o   = run_q;
  assign mode_320_o     = mode_320_q;
  assign frame_period_o = frame_period_q;
  assign exposure_o     = exposure_q;
endmodule

// SPDX-License-Identifier: Apache-2.0
// Parameters and types of the streaming stereo pipeline (docs/stereo-pipeline.md).
// Positions: every stage knows which pixel it works on as (x, y); y is signed so that positions
// before the frame (y < 0) and after it (y >= H, the flush) are representable. Plain vectors, no
// structs: Debian's yosys 0.23 and iverilog 11 do not handle package structs in ports.
// Functions and local aliases are in stereo_local.svh, included by every module (Debian's
// yosys 0.23 cannot import packages nor call package functions).
package stereo_pkg;

  // Widths of the run-time image size and of positions (synthesis maximum 4095 x 2047).
  localparam int XW = 12;
  localparam int YW = 13;  // signed

  // A position is {v, x, y}: v = defined (cleared at a frame start), x column, y signed row.
  localparam int PW = XW + YW + 1;


  // ---- Register map (word addresses of stereo_top's register port; rtl/README.md, "Parameters
  // (synthesis) and registers (run time)"; the host's copy is link::pipeline_reg in
  // host/link/include/glasses/link/pipeline_registers.hpp, compared by tests/rtl).
  localparam logic [3:0] REG_ID       = 4'h0;  // ro
  localparam logic [3:0] REG_WIDTH    = 4'h1;
  localparam logic [3:0] REG_HEIGHT   = 4'h2;
  localparam logic [3:0] REG_P1       = 4'h3;
  localparam logic [3:0] REG_P2       = 4'h4;
  localparam logic [3:0] REG_EDGE     = 4'h5;
  localparam logic [3:0] REG_UNIQ     = 4'h6;
  localparam logic [3:0] REG_LR       = 4'h7;
  localparam logic [3:0] REG_CTRL     = 4'h8;
  localparam logic [3:0] REG_STATUS   = 4'h9;  // a write clears the sticky bits
  localparam logic [3:0] REG_LATENCY  = 4'hA;  // ro
  localparam logic [3:0] REG_MAX      = 4'hB;  // ro
  localparam logic [3:0] REG_RECT     = 4'hC;
  localparam logic [3:0] REG_NODE_SEL = 4'hD;
  localparam logic [3:0] REG_NODE_X   = 4'hE;  // wo
  localparam logic [3:0] REG_NODE_Y   = 4'hF;  // wo

  // Register fields: widths (from bit 0 unless a _LSB/_BIT is given) and bit positions.
  localparam int P1W = 7;               // P1[6:0]
  localparam int P2W = 8;               // P2[7:0], a write above 255 - N stores 255 - N
  localparam int EDGEW = 8;             // EDGE[7:0]
  localparam int UNIQW = 7;             // UNIQ[6:0]
  localparam int LR_TOLW = 3;           // LR[2:0] tolerance T
  localparam int LR_EN_BIT = 8;         // LR[8] check enabled
  localparam int CTRL_MEDIAN_BIT = 0;   // CTRL[0]
  localparam int CTRL_PARABOLA_BIT = 1; // CTRL[1]
  localparam int RECT_SW = 3;           // RECT[2:0] grid shift s
  localparam int RECT_KW = 6;           // RECT[13:8] lag K in rows
  localparam int RECT_K_LSB = 8;
  localparam int RECT_EN_BIT = 16;      // RECT[16] rectify on
  localparam int RECT_MIN_GS_LSB = 20;  // RECT[23:20] (ro) MIN_GS
  localparam int RECT_RROWS_LSB = 24;   // RECT[31:24] (ro) RROWS
  localparam int STATUS_STICKY_LSB = 1; // STATUS[3:1] sticky flags, STATUS[0] busy
  localparam int STATUS_FRAMES_LSB = 16;// STATUS[31:16] frames completed
  localparam int NODE_COLW = 12;        // NODE_SEL[11:0] node column n
  localparam int NODE_ROWW = 12;        // NODE_SEL[23:12] node row j
  localparam int NODE_CAM_BIT = 24;     // NODE_SEL[24] camera
  localparam logic [7:0] ID_MAGIC = 8'h5e;    // ID[31:24]
  localparam logic [7:0] ID_VERSION = 8'h02;  // ID[7:0]

  // Reset values of the run-time registers: the specification's defaults (docs/stereo-pipeline.md,
  // section 1; glasses::stereo::StereoConfig), rectification off (grid 16, lag 2). WIDTH and
  // HEIGHT reset to MAX_W and MAX_H.
  localparam int DEF_P1 = 12;
  localparam int DEF_P2 = 120;
  localparam int DEF_EDGE = 8;
  localparam int DEF_UNIQ = 0;
  localparam int DEF_LR_TOL = 3;
  localparam logic DEF_LR_EN = 1'b1;
  localparam logic DEF_MEDIAN = 1'b1;
  localparam logic DEF_PARABOLA = 1'b0;  // equiangular fit
  localparam int DEF_RECT_S = 4;
  localparam int DEF_RECT_K = 2;
  localparam logic DEF_RECT_EN = 1'b0;

  // Run-time configuration, latched at every start of frame, as one vector (MSB first): rectify
  // lag K, grid shift, rectify enable, width, height, P1, P2, edge threshold, uniqueness, LR
  // tolerance, LR enable, median enable, parabola. C_* are the offsets of the fields' LSBs.
  localparam int C_PARABOLA = 0;
  localparam int C_MEDIAN = 1;
  localparam int C_LR_EN = 2;
  localparam int C_LR_TOL = 3;
  localparam int C_UNIQ = C_LR_TOL + LR_TOLW;
  localparam int C_EDGE = C_UNIQ + UNIQW;
  localparam int C_P2 = C_EDGE + EDGEW;
  localparam int C_P1 = C_P2 + P2W;
  localparam int C_HEIGHT = C_P1 + P1W;
  localparam int C_WIDTH = C_HEIGHT + YW - 1;
  localparam int C_RECT_EN = C_WIDTH + XW;
  localparam int C_RECT_S = C_RECT_EN + 1;
  localparam int C_RECT_K = C_RECT_S + RECT_SW;
  localparam int CFGW = C_RECT_K + RECT_KW;

  // Bit widths of the costs (spec section 5). Path values fit 8 bits exactly because P2 <= 255 - N
  // (N = the census code length, 62 for 9x7): L <= N + P2 <= 255; the P2 register clamps a larger
  // write to 255 - N (stereo_top), so no configuration the design can hold overflows them.
  localparam int CW = 6;   // C in 0..62
  localparam int LW = 8;   // path value in 0..255
  localparam int SW = 10;  // aggregated sum in 0..1020 (4 x 255)
  localparam int WW = 10;  // output word 0..1016 (upper bits of the 16-bit word are 0)

endpackage

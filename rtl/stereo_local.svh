// SPDX-License-Identifier: Apache-2.0
// Included inside every stereo module (after its port list): local names for the package's
// constants, the field offsets of positions and of the configuration, and the position helpers.
// Every module gets all of these names and uses a subset of them.
/* verilator lint_off UNUSEDPARAM */
localparam int XW = stereo_pkg::XW;
localparam int YW = stereo_pkg::YW;
localparam int PW = stereo_pkg::PW;
localparam int CFGW = stereo_pkg::CFGW;
localparam int CW = stereo_pkg::CW;
localparam int LW = stereo_pkg::LW;
localparam int SW = stereo_pkg::SW;
localparam int WW = stereo_pkg::WW;
localparam logic [PW-1:0] POS_NONE = '0;  // v = 0
// Configuration fields: offset of the least significant bit.
localparam int C_PARABOLA = 0;
localparam int C_MEDIAN = 1;
localparam int C_LR_EN = 2;
localparam int C_LR_TOL = 3;   // 3 bits
localparam int C_UNIQ = 6;     // 7 bits
localparam int C_EDGE = 13;    // 8 bits
localparam int C_P2 = 21;      // 8 bits
localparam int C_P1 = 29;      // 7 bits
localparam int C_HEIGHT = 36;  // YW-1 bits
localparam int C_WIDTH = 36 + YW - 1;  // XW bits
localparam int C_RECT_EN = C_WIDTH + XW;
localparam int C_RECT_S = C_RECT_EN + 1;  // 3 bits: grid shift
localparam int C_RECT_K = C_RECT_S + 3;   // 6 bits: rectify lag in rows
/* verilator lint_on UNUSEDPARAM */

// Position of the pixel `rows` rows and `cols` columns (cols < width) before p in raster order.
function automatic logic [PW-1:0] pos_back(logic [PW-1:0] pb_p, int pb_rows, int pb_cols,
                                           logic [XW-1:0] pb_width);
  logic [XW:0] xd;
  logic [XW-1:0] rx;
  logic [YW-1:0] ry;
  xd = {1'b0, pb_p[YW +: XW]} - (XW+1)'(pb_cols);
  if (xd[XW]) begin
    rx = XW'({1'b0, pb_p[YW +: XW]} + {1'b0, pb_width} - (XW+1)'(pb_cols));
    ry = pb_p[0 +: YW] - YW'(pb_rows) - YW'(1);
  end else begin
    rx = xd[XW-1:0];
    ry = pb_p[0 +: YW] - YW'(pb_rows);
  end
  pos_back = {pb_p[PW-1], rx, ry};
endfunction

// Pixel p lies inside the W x H frame.
function automatic logic pos_in_frame(logic [PW-1:0] pf_p, logic [YW-2:0] pf_height);
  pos_in_frame = pf_p[PW-1] && !pf_p[YW-1] && (pf_p[YW-2:0] < pf_height);
endfunction

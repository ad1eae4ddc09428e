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
// Widths of the run-time register fields.
localparam int P1W = stereo_pkg::P1W;
localparam int P2W = stereo_pkg::P2W;
localparam int EDGEW = stereo_pkg::EDGEW;
localparam int UNIQW = stereo_pkg::UNIQW;
localparam int LR_TOLW = stereo_pkg::LR_TOLW;
localparam int RECT_SW = stereo_pkg::RECT_SW;
localparam int RECT_KW = stereo_pkg::RECT_KW;
// Configuration fields: offset of the least significant bit (stereo_pkg: the widths, the register
// map and the reset values).
localparam int C_PARABOLA = stereo_pkg::C_PARABOLA;
localparam int C_MEDIAN = stereo_pkg::C_MEDIAN;
localparam int C_LR_EN = stereo_pkg::C_LR_EN;
localparam int C_LR_TOL = stereo_pkg::C_LR_TOL;   // 3 bits
localparam int C_UNIQ = stereo_pkg::C_UNIQ;       // 7 bits
localparam int C_EDGE = stereo_pkg::C_EDGE;       // 8 bits
localparam int C_P2 = stereo_pkg::C_P2;           // 8 bits
localparam int C_P1 = stereo_pkg::C_P1;           // 7 bits
localparam int C_HEIGHT = stereo_pkg::C_HEIGHT;   // YW-1 bits
localparam int C_WIDTH = stereo_pkg::C_WIDTH;     // XW bits
localparam int C_RECT_EN = stereo_pkg::C_RECT_EN;
localparam int C_RECT_S = stereo_pkg::C_RECT_S;   // 3 bits: grid shift
localparam int C_RECT_K = stereo_pkg::C_RECT_K;   // 6 bits: rectify lag in rows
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

// Position of the pixel after p in raster order (p's column < width).
function automatic logic [PW-1:0] pos_next(logic [PW-1:0] pn_p, logic [XW-1:0] pn_width);
  if ({1'b0, pn_p[YW +: XW]} + (XW+1)'(1) == {1'b0, pn_width}) begin
    pos_next = {pn_p[PW-1], XW'(0), pn_p[0 +: YW] + YW'(1)};
  end else begin
    pos_next = {pn_p[PW-1], pn_p[YW +: XW] + XW'(1), pn_p[0 +: YW]};
  end
endfunction

// Pixel p lies inside the W x H frame.
function automatic logic pos_in_frame(logic [PW-1:0] pf_p, logic [YW-2:0] pf_height);
  pos_in_frame = pf_p[PW-1] && !pf_p[YW-1] && (pf_p[YW-2:0] < pf_height);
endfunction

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


  // Run-time configuration, latched at every start of frame, as one vector (MSB first): rectify
  // lag K, grid shift, rectify enable, width, height, P1, P2, edge threshold, uniqueness, LR
  // tolerance, LR enable, median enable, parabola.
  localparam int CFGW = 6 + 3 + 1 + XW + (YW - 1) + 7 + 8 + 8 + 7 + 3 + 3;

  // Bit widths of the costs (spec section 5).
  localparam int CW = 6;   // C in 0..62
  localparam int LW = 9;   // path value in 0..317
  localparam int SW = 11;  // aggregated sum in 0..1268
  localparam int WW = 10;  // output word 0..1016 (upper bits of the 16-bit word are 0)

endpackage

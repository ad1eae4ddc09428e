// SPDX-License-Identifier: Apache-2.0
// Building the compressed rectification table (docs/stereo-pipeline.md, section 2) from a
// calibration without calib3d: OpenCV's camera model evaluated exactly at the grid nodes, and the
// table's streaming needs (line buffer rows, memory).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "glasses/calib/calibration.hpp"
#include "glasses/stereo/rect_table.hpp"

namespace glasses::calib {

/// The raw-image point (x = column, y = row, pixel centres at integers) that rectified pixel (u, v)
/// of this camera comes from, computed exactly as cv::initUndistortRectifyMap does (in double):
/// ray = (P(3x3) R)^-1 (u, v, 1) = R^T P(3x3)^-1 (u, v, 1), then OpenCV's distortion of D
/// (radial k1..k6, tangential p1 p2, thin prism s1..s4, sensor tilt tx ty), then K.
cv::Point2d raw_source_point(const CameraModel& cam, double u, double v);

/// The table of both cameras at spacing G = 2^grid_shift (3..6): node value = round(64 *
/// coordinate) (half away from zero). Throws glasses::Error when the calibration is not rectified,
/// is invalid, or maps a node far outside the image (beyond the range RectTable::validate accepts).
stereo::RectTable build_rect_table(const StereoCalibration& calib, int grid_shift);

/// Which raw rows the rectification stage needs when the output rows of both images are produced
/// in order, together (docs/stereo-pipeline.md, "Line buffer").
struct LineBufferStats {
  /// Per camera (0 = left, 1 = right) and output row y: lowest and highest raw row read,
  /// lo = clamp(min over x of iy, 0, H-1), hi = clamp(max over x of iy + 1, 0, H-1).
  std::vector<int> lo[2];
  std::vector<int> hi[2];
  /// ready[y] = max over both cameras and y' <= y of hi(y'): output row y can be produced once
  /// raw row ready[y] has arrived.
  std::vector<int> ready;
  /// keep[c][y] = min over y'' >= y of lo[c](y''): rows below it are no longer needed.
  std::vector<int> keep[2];
  int rows_camera[2] = {0, 0};  ///< R_c = max over y of ready[y] - keep[c][y] + 1
  int rows = 0;                 ///< R = max(R_left, R_right)
  int max_lead = 0;             ///< max over y of ready[y] - y (rows of latency; may be < 0)
  int min_lead = 0;             ///< min over y of ready[y] - y
};
LineBufferStats line_buffer_stats(const stereo::RectTable& table);

/// On-chip memory of the table and of the raw-row buffers.
struct TableMemory {
  long nodes_per_camera = 0;  ///< nodes_x * nodes_y
  int coord_bits = 0;         ///< signed bits that hold every node value of this table
  long table_bits = 0;        ///< 2 cameras * nodes * 2 coordinates * coord_bits
  long line_buffer_bits = 0;  ///< 2 cameras * rows * width * 8
};
TableMemory table_memory(const stereo::RectTable& table, int line_buffer_rows);

}  // namespace glasses::calib

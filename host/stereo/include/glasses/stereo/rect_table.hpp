// SPDX-License-Identifier: Apache-2.0
// The compressed rectification table (docs/stereo-pipeline.md, "Rectification"): a coarse grid of
// fixed-point source coordinates per camera, bilinear interpolation of the coordinates, bilinear
// sampling of the pixels. Built from a calibration by glasses::calib; applied here, bit-exactly.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace glasses::stereo {

/// Source coordinates (in pixels of the raw image, x = column, y = row) at the grid nodes,
/// in fixed point with kNodeFracBits fractional bits, row-major nodes_y x nodes_x.
struct RectGrid {
  std::vector<std::int32_t> x;
  std::vector<std::int32_t> y;
};

struct RectTable {
  static constexpr int kNodeFracBits = 6;    ///< node coordinates in 1/64 pixel
  static constexpr int kSampleFracBits = 5;  ///< interpolated coordinates in 1/32 pixel
  static constexpr int kMinGridShift = 3;
  static constexpr int kMaxGridShift = 6;

  int width = 0;       ///< output (and input) image width
  int height = 0;      ///< output (and input) image height
  int grid_shift = 4;  ///< node spacing G = 2^grid_shift pixels
  int nodes_x = 0;     ///< ((width - 1) >> grid_shift) + 2
  int nodes_y = 0;     ///< ((height - 1) >> grid_shift) + 2
  RectGrid left;
  RectGrid right;

  /// A table whose nodes are their own coordinates: rectification is then an exact copy.
  static RectTable identity(int width, int height, int grid_shift = 4);
  /// Empty when the table is consistent (sizes, node counts, coordinate range), else a message.
  [[nodiscard]] std::string validate() const;
  [[nodiscard]] bool is_identity() const;
};

/// Interpolated source coordinate of output pixel (x, y) in 1/32 pixel (kSampleFracBits).
struct SourcePoint {
  std::int32_t x;
  std::int32_t y;
};
SourcePoint rect_source_point(const RectTable& table, const RectGrid& grid, int x, int y);

/// Rectify one 8-bit image with one camera's grid; dst becomes CV_8UC1 of the table's size.
void rectify(const RectTable& table, const RectGrid& grid, const cv::Mat& src, cv::Mat& dst);

}  // namespace glasses::stereo

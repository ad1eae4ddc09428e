// SPDX-License-Identifier: Apache-2.0
// Development-machine part of the calibration library (target glasses_calib_dev, uses calib3d):
// cv::stereoRectify, OpenCV's full rectification maps, the measured error of the compressed
// table, and the generator of the shipped default calibrations.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "glasses/calib/calibration.hpp"
#include "glasses/stereo/rect_table.hpp"

namespace glasses::calib {

/// Computes R1, R2, P1, P2, Q with cv::stereoRectify (alpha 0, CALIB_ZERO_DISPARITY, output size =
/// image size) and sets `rectified`. Throws glasses::Error when the result is not a horizontal rig.
void stereo_rectify(StereoCalibration& calib);

/// read_calibration, and stereo_rectify when the file has no R1/R2/P1/P2.
StereoCalibration load_calibration_or_rectify(const std::string& path);

/// OpenCV's full float maps (cv::initUndistortRectifyMap, CV_32FC1), index 0 = left, 1 = right.
struct FullMaps {
  cv::Mat x[2];
  cv::Mat y[2];
};
FullMaps opencv_maps(const StereoCalibration& calib);

/// Error of a compressed table against the full maps, both cameras, every pixel.
struct TableError {
  double node_max_px = 0;    ///< exact node evaluation vs the float map, nodes inside the image
  double coord_max_px = 0;   ///< |interpolated 1/32-px source point - map|, Euclidean, max
  double coord_mean_px = 0;  ///< likewise, mean
  int pixel_max = 0;         ///< |stereo::rectify - cv::remap(INTER_LINEAR, BORDER_REPLICATE)|, max
  double pixel_mean = 0;     ///< likewise, mean grey levels
  double pixel_over1 = 0;    ///< fraction of pixels that differ by more than 1 grey level
};
/// `images` are the raw left and right test images (8-bit, the calibration's size).
TableError measure_table_error(const StereoCalibration& calib, const stereo::RectTable& table,
                               const FullMaps& maps, const cv::Mat images[2]);

/// A deterministic textured 8-bit test image (smoothed noise at several scales, plus edges).
cv::Mat test_pattern(int width, int height, unsigned seed);

/// The shipped default glasses calibration (docs/calibration.md) for 320x240 or 752x480,
/// rectified with stereo_rectify. Throws glasses::Error for other sizes.
StereoCalibration make_default_calibration(int width, int height);

}  // namespace glasses::calib

namespace glasses::calib {

/// Reads an image file as 8-bit grey and resizes it (INTER_AREA) to width x height; for
/// measuring the pixel error on real pictures. Throws glasses::Error.
cv::Mat load_grey_image(const std::string& path, int width, int height);

}  // namespace glasses::calib

// SPDX-License-Identifier: Apache-2.0
// The stereo calibration of the glasses (docs/calibration.md): both cameras' intrinsics and lens
// distortion, the rig's extrinsics, the rectification (R1, R2, P1, P2, Q) and the mounting on the
// head. Read from and written to OpenCV FileStorage files (YAML, XML or JSON) with OpenCV core
// only.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace glasses::calib {

/// One camera: OpenCV's pinhole model with distortion, plus its rectification.
struct CameraModel {
  cv::Matx33d K = cv::Matx33d::eye();  ///< intrinsics [fx 0 cx; 0 fy cy; 0 0 1] (no skew)
  std::vector<double> D;  ///< distortion, OpenCV order k1 k2 p1 p2 [k3 [k4 k5 k6 [s1..s4 [tx ty]]]]
  cv::Matx33d R = cv::Matx33d::eye();    ///< rectification rotation (R1 or R2 of cv::stereoRectify)
  cv::Matx34d P = cv::Matx34d::zeros();  ///< rectified projection (P1 or P2)
};

/// The numbers of the rectified pair that the host needs (depth = f * B / disparity).
struct RectifiedGeometry {
  int width = 0;  ///< image size (raw and rectified images have the same size)
  int height = 0;
  double f = 0;   ///< rectified focal length in pixels (P1(0,0) = P1(1,1))
  double cx = 0;  ///< rectified principal point in pixels (the same in both cameras)
  double cy = 0;
  double baseline_m = 0;      ///< B = -P2(0,3) / P2(0,0), in metres (the unit of T)
  double mount_height_m = 0;  ///< height of the rig above the ground
  double mount_tilt_deg = 0;  ///< downward tilt of the optical axes, degrees (0 = level)
};

/// Distortion vector lengths accepted (those of OpenCV's camera model).
bool is_supported_distortion_length(std::size_t n);

struct StereoCalibration {
  int image_width = 0;
  int image_height = 0;
  CameraModel left;                    ///< camera 1 of OpenCV's stereo calibration: K1, D1, R1, P1
  CameraModel right;                   ///< camera 2: K2, D2, R2, P2
  cv::Matx33d R = cv::Matx33d::eye();  ///< rotation from left to right camera coordinates
  cv::Vec3d T{0, 0, 0};                ///< translation likewise, metres: X_right = R X_left + T
  double mount_height_m = 0;
  double mount_tilt_deg = 0;
  bool rectified = false;        ///< left/right R and P hold a rectification (read or computed)
  std::optional<cv::Matx44d> Q;  ///< disparity-to-depth matrix of cv::stereoRectify, if known

  /// Empty when every field is usable, otherwise a one-line message naming the bad field. The
  /// rectification (R1, R2, P1, P2, Q) is checked only when `rectified`.
  [[nodiscard]] std::string validate() const;
  /// The rectified geometry; throws glasses::Error when the calibration is not rectified.
  [[nodiscard]] RectifiedGeometry geometry() const;
  /// Q computed from P1 and P2 (the matrix cv::stereoRectify returns with CALIB_ZERO_DISPARITY).
  [[nodiscard]] cv::Matx44d q_from_projections() const;
};

/// Reads a FileStorage file. R1, R2, P1, P2 (and Q) are optional: when all are absent the result
/// has `rectified == false`. Throws glasses::Error (one line naming the key) on a missing or bad
/// field, or when the file cannot be read.
StereoCalibration read_calibration(const std::string& path);

/// read_calibration, then refuses a calibration without R1/R2/P1/P2: the device has no calib3d to
/// compute them (run `glasses calib rectify` on a development machine).
StereoCalibration load_calibration(const std::string& path);

/// Writes every field (rectification and Q only when `rectified`). The format follows the file's
/// extension: .yaml/.yml, .xml or .json. Written to a temporary file first and renamed, so a failed
/// write never leaves a half-written file. Throws glasses::Error.
void write_calibration(const std::string& path, const StereoCalibration& calib);

/// A calibration for images that are already rectified: no distortion, identity rotations,
/// P1 = [K | 0], P2 = [K | (-f B, 0, 0)].
StereoCalibration rectified_calibration(int width, int height, double f, double cx, double cy,
                                        double baseline_m, double mount_height_m,
                                        double mount_tilt_deg);

}  // namespace glasses::calib

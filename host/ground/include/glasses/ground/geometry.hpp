// SPDX-License-Identifier: Apache-2.0
// Camera geometry of the ground stage and the v-disparity line of a flat ground plane
// (docs/ground.md).
#pragma once

namespace glasses::ground {

/// Rectified left camera as seen by the ground stage (the app fills it from the calibration file).
/// Camera axes: x right, y down, z forward. The camera stands height_m above a flat ground and its
/// optical axis is tilted down by tilt_rad (0 = horizontal, positive = looking down).
struct CameraGeometry {
  double focal_px = 0;
  double cx = 0;
  double cy = 0;
  double baseline_m = 0;
  double height_m = 0;
  double tilt_rad = 0;
  int width = 0;
  int height = 0;

  /// Throws glasses::Error naming the first bad field.
  void validate() const;
};

/// Ground line in the v-disparity domain: d = a * v + b (d in pixels, v image row of the
/// roll-compensated frame).
struct GroundLine {
  double a = 0;
  double b = 0;
  double at(double v) const { return a * v + b; }
};

/// The line of a flat ground plane for a camera at height h tilted down by theta:
///   d(v) = (B / h) * ((v - cy) * cos(theta) + f * sin(theta)),
/// i.e. a = B cos(theta) / h and b = B (f sin(theta) - cy cos(theta)) / h.
GroundLine nominal_ground_line(const CameraGeometry& geometry);

/// Inverse of nominal_ground_line: the camera height and tilt that a line implies.
/// Returns false when the line cannot come from a ground plane below the camera (a <= 0).
bool plane_from_line(const GroundLine& line, const CameraGeometry& geometry, double& height_m,
                     double& tilt_rad);

}  // namespace glasses::ground

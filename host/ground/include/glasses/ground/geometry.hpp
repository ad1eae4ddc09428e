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

/// Depression of the ray through image row v of the centre column below the horizontal (radians,
/// positive = below): tilt + atan((v - cy) / f).
double ray_depression_rad(const CameraGeometry& geometry, double v);

/// Horizontal distances from the camera (along its heading, centre column) at which a point at
/// height_above_ground_m lies within image rows [v_top, v_bottom] (docs/rig-geometry.md).
/// far_m is +infinity when the rows reach the point's level at every larger distance; an empty
/// range (far_m <= near_m) means the height is never seen by those rows.
struct DistanceRange {
  double near_m = 0;
  double far_m = 0;
  [[nodiscard]] bool empty() const { return !(far_m > near_m); }
};
DistanceRange visible_distances(const CameraGeometry& geometry, double height_above_ground_m,
                                double v_top, double v_bottom);

/// Heights above the ground seen at a horizontal distance by image rows [v_top, v_bottom]
/// (centre column, the ground hides what is below it): [lowest_m, highest_m]; visible is false
/// when the ground at that distance is above the top row (nothing there is seen).
struct HeightBand {
  bool visible = false;
  double lowest_m = 0;
  double highest_m = 0;
};
HeightBand visible_heights(const CameraGeometry& geometry, double distance_m, double v_top,
                           double v_bottom);

}  // namespace glasses::ground

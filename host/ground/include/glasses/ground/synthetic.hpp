// SPDX-License-Identifier: Apache-2.0
// Synthetic disparity frames of a flat ground with boxes, drop-offs and walls, ray-cast from a
// CameraGeometry (tests, benchmarks, simulator). Not used on the device.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "glasses/ground/geometry.hpp"
#include "glasses/ground/robust.hpp"

namespace glasses::ground::synthetic {

/// World frame: origin at the camera centre, x right, y up, z forward along the ground; the ground
/// is y = -height_m. Heights below are above the ground.
struct Box {
  double x0, x1;       ///< lateral extent (m)
  double z0, z1;       ///< forward extent (m)
  double bottom, top;  ///< height above the ground (m); bottom > 0 is a hanging object
};

struct Hole {
  double x0, x1, z0, z1;  ///< footprint on the ground (m)
  double depth_m;         ///< how far the floor of the hole is below the ground
};

struct Scene {
  std::vector<Box> boxes;
  std::vector<Hole> holes;
  double wall_z = 0;  ///< > 0: a wall across the view at this forward distance
  double roll_rad =
      0;  ///< camera roll about the optical axis (iso-disparity lines v = tan(roll) u + c)
  double noise_px = 0;            ///< Gaussian disparity noise (px)
  double dropout = 0;             ///< share of pixels made invalid at random
  std::vector<cv::Rect> invalid;  ///< image rectangles made invalid
  std::uint64_t seed = 1;
};

/// The glasses' camera: 320x240, f = 260 px, B = 6 cm, 1.6 m above the ground, tilted down 45 deg.
CameraGeometry glasses_geometry();

/// Renders a CV_16UC1 frame (round(8 d), 0 where nothing is hit within 50 m or invalid).
void render(const CameraGeometry& geometry, const Scene& scene, cv::Mat& disparity);

/// Points for line-estimator experiments, shaped like v-disparity cells: x = integer row in
/// [0, rows), inliers y = a x + b + N(0, sigma); outliers half uniform clutter in [0, y_max], half
/// on three vertical segments (constant y over a range of rows, like obstacles). Unit weights.
struct LineData {
  std::vector<WeightedPoint> points;
  double a = 0, b = 0;
  int inliers = 0;
};
LineData make_line_data(int n, double inlier_ratio, double a, double b, double sigma, int rows,
                        double y_max, Rng& rng);

/// Largest |(a x + b) - (a0 x + b0)| over x in [0, rows).
double line_error(double a, double b, double a0, double b0, int rows);

}  // namespace glasses::ground::synthetic

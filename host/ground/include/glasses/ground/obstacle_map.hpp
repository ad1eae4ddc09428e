// SPDX-License-Identifier: Apache-2.0
// The obstacle map: what the ground stage hands to the feedback stage for each disparity frame.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "glasses/ground/geometry.hpp"

namespace glasses::ground {

/// Per-pixel label of the obstacle map.
enum class Label : std::uint8_t {
  kOutside = 0,  ///< not in the analysed region of the image (above the far limit)
  kGround = 1,   ///< on the ground line within the height tolerance
  kObstacle =
      2,  ///< higher above the ground than the tolerance, or inside a large invalid near-field area
  kDropOff = 3,  ///< clearly below the ground (stairs down, curb, hole)
  kUnknown = 4,  ///< invalid disparity in a small hole: neither ground nor obstacle
};

struct ObstacleMap {
  cv::Mat labels;   ///< CV_8UC1, same size as the disparity frame, values of Label
  cv::Mat depth_m;  ///< CV_32FC1, Z = f * B / d in metres where the disparity is valid in the
                    ///< analysed region (rows >= region_top), else 0
  /// CV_8UC1, same size: the disparity's local support (DisparityConfidence, docs/ground.md
  /// "Confidence"), 255 x the share of agreeing samples, in rows >= region_top; 0 for invalid
  /// pixels, outside and above. Empty when ObstacleConfig::support_radius_px is 0.
  cv::Mat confidence;
  int region_top = 0;  ///< first image row of the map (GroundDetector::map_top(), the far region)
  /// labels and depth_m are in the roll-compensated frame: the input frame rotated by roll_rad
  /// about the principal point when `rotated` (pixels from outside the input are kOutside), else
  /// the input.
  bool rotated = false;
  double roll_rad = 0;
  /// The camera of depth_m in the compensated frame: the calibration's intrinsics and baseline, and
  /// height_m and tilt_rad of the ground plane the labels were built against (plane_from_line of
  /// the line used). With it a pixel (u, v) at depth Z is the point X = (u - cx) Z / f,
  /// Y = (v - cy) Z / f, Z, whose horizontal distance from the point on the ground below the camera
  /// is hypot(X, Z cos(tilt) - Y sin(tilt)). focal_px 0: not filled (a map made by hand).
  CameraGeometry camera{};
};

}  // namespace glasses::ground

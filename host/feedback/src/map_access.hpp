// SPDX-License-Identifier: Apache-2.0
// Internal to glasses_feedback: the checks and region arithmetic every reader of an obstacle map
// in this library shares (count_regions, centre distances, HazardFinder).
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "glasses/ground/obstacle_map.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::feedback::detail {

/// A region fraction f of n pixels, rounded down and clamped to [0, n] (config.hpp, Region).
inline int scale(double f, int n) {
  return std::clamp(static_cast<int>(std::floor(f * n)), 0, n);
}

/// Throws glasses::Error when the labels are not CV_8UC1 or depth_m is neither empty nor CV_32FC1
/// of the labels' size.
inline void check_map(const ground::ObstacleMap& map) {
  const cv::Mat& labels = map.labels;
  if (labels.type() != CV_8UC1) {
    throw Error(
        fmt::format("feedback: obstacle map labels must be CV_8UC1, not type {}", labels.type()));
  }
  const cv::Mat& depth = map.depth_m;
  if (!depth.empty() && (depth.type() != CV_32FC1 || depth.size() != labels.size())) {
    throw Error(fmt::format("feedback: obstacle map depth must be empty or CV_32FC1 {}x{}",
                            labels.cols, labels.rows));
  }
}

}  // namespace glasses::feedback::detail

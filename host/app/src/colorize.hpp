// SPDX-License-Identifier: Apache-2.0
// A colour picture of a disparity frame with a legend (metres when the rig geometry is known,
// otherwise pixels of disparity). OpenCV core + imgproc only.
#pragma once

#include <opencv2/core.hpp>
#include <optional>

namespace glasses::app {

struct DepthScale {
  double focal_px = 0;    ///< rectified focal length
  double baseline_m = 0;  ///< stereo baseline
};

/// words: CV_16UC1 pipeline words; disparities: the search range D. Invalid pixels are black.
/// Returns a BGR image: the colour-mapped frame with a legend bar on its right.
cv::Mat colorize_disparity(const cv::Mat& words, int disparities,
                           const std::optional<DepthScale>& scale);

}  // namespace glasses::app

// SPDX-License-Identifier: Apache-2.0
// One frame of the annotated video (seed 001, Figure 5): the reference image (or the coloured
// disparity) above, the obstacle map below — ground white, obstacles black, drop-offs blue, unknown
// grey — with the three regions drawn green (clear) or red (alarm) and the centre distance.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <optional>

#include "glasses/feedback/config.hpp"
#include "glasses/ground/obstacle_map.hpp"

namespace glasses::app {

struct Annotation {
  std::array<bool, 3> motors{};
  std::optional<double> center_distance_m;
  double roll_deg = 0;
  const char* ground_source = "";
};

/// top: CV_8UC1 reference image or CV_8UC3 picture of the frame's size. out: BGR, twice as high.
void annotate_frame(const cv::Mat& top, const ground::ObstacleMap& map,
                    const feedback::FeedbackConfig& regions, const Annotation& a, cv::Mat& out);

}  // namespace glasses::app

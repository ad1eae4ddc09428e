// SPDX-License-Identifier: Apache-2.0
// A small hand-made frame for the evaluation's tests (evaluate_metrics_test,
// evaluate_distance_test): a 30x20 image, all ground, a fitted line, 100 analysed pixels per
// region; each test adds its own step() that sets the truth and the decision of one frame.
#pragma once

#include <array>

#include "glasses/eval/aid_eval.hpp"

namespace glasses::eval::testing {

inline constexpr int kW = 30, kH = 20;

struct EvalFrameFixture {
  sim::SimFrame frame;
  ground::ObstacleMap map;
  ground::GroundResult ground;
  cv::Mat words{kH, kW, CV_16UC1, cv::Scalar(0)};
  std::array<feedback::RegionCounts, 3> counts{};
  feedback::FeedbackConfig config;
  ground::CameraGeometry geometry{.focal_px = 100,
                                  .cx = 15,
                                  .cy = 10,
                                  .baseline_m = 0.06,
                                  .height_m = 1.5,
                                  .tilt_rad = 0.5,
                                  .width = kW,
                                  .height = kH};
  EvalFrameFixture() {
    frame.left = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0));
    frame.disparity = cv::Mat(kH, kW, CV_32FC1, cv::Scalar(0));
    frame.object_ids = cv::Mat(kH, kW, CV_16UC1, cv::Scalar(0));
    map.labels = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(1));  // ground
    for (auto& c : counts) c.analysed = 100;
    ground.source = ground::LineSource::kFit;
  }
};

}  // namespace glasses::eval::testing

// SPDX-License-Identifier: Apache-2.0
// Cost of one Feedback::update on a 320x240 obstacle map (the paper's camera resolution).
#include <benchmark/benchmark.h>

#include "glasses/feedback/feedback.hpp"

namespace {

/// with_camera false: a map without camera (no centre distance), the regions and motors alone.
void feedback_update(benchmark::State& state, bool with_camera) {
  using glasses::ground::Label;
  glasses::ground::ObstacleMap m;
  m.labels = cv::Mat(240, 320, CV_8UC1, cv::Scalar(static_cast<int>(Label::kGround)));
  m.labels.rowRange(0, 120).setTo(static_cast<int>(Label::kOutside));
  m.depth_m = cv::Mat(240, 320, CV_32FC1, cv::Scalar(3.0f));
  m.labels(cv::Rect(100, 150, 120, 90)).setTo(static_cast<int>(Label::kObstacle));
  m.labels(cv::Rect(10, 200, 30, 40)).setTo(static_cast<int>(Label::kDropOff));
  // The 45-degree rig: the centre distance (horizontal distances of 9,630 centre hazard pixels,
  // their 10th percentile and the filter) is computed in every frame.
  m.camera.focal_px = 246.8;
  m.camera.cx = 159.5;
  m.camera.cy = 119.5;
  m.camera.tilt_rad = 0.7854;
  if (!with_camera) m.camera.focal_px = 0;
  glasses::feedback::Feedback fb(glasses::feedback::FeedbackConfig{});
  double t = 0.0;
  for (auto _ : state) {
    glasses::feedback::Decision d = fb.update(m, t);
    benchmark::DoNotOptimize(d);
    t += 50.0;
  }
}
void BM_FeedbackUpdate(benchmark::State& state) {
  feedback_update(state, true);
}
void BM_FeedbackUpdateWithoutDistance(benchmark::State& state) {
  feedback_update(state, false);
}
BENCHMARK(BM_FeedbackUpdate);
BENCHMARK(BM_FeedbackUpdateWithoutDistance);

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// Cost of one Feedback::update on a 320x240 obstacle map (the paper's camera resolution) and on
// the same scene at 752x480 (the sensor's native size).
#include <benchmark/benchmark.h>

#include "glasses/feedback/feedback.hpp"

namespace {

/// with_camera false: a map without camera (no centre distance, no hazards in metres: the
/// fraction rule), the regions and motors alone. scale 1: 320x240; 2.35: 752x480.
void feedback_update(benchmark::State& state, bool with_camera, double scale = 1.0) {
  using glasses::ground::Label;
  const auto px = [scale](int v) { return static_cast<int>(v * scale); };
  const int w = scale == 1.0 ? 320 : 752, h = scale == 1.0 ? 240 : 480;
  glasses::ground::ObstacleMap m;
  m.labels = cv::Mat(h, w, CV_8UC1, cv::Scalar(static_cast<int>(Label::kGround)));
  m.labels.rowRange(0, h / 2).setTo(static_cast<int>(Label::kOutside));
  m.depth_m = cv::Mat(h, w, CV_32FC1, cv::Scalar(3.0f));
  m.labels(cv::Rect(px(100), px(150), px(120), h - px(150)))
      .setTo(static_cast<int>(Label::kObstacle));
  m.labels(cv::Rect(px(10), px(200), px(30), h - px(200))).setTo(static_cast<int>(Label::kDropOff));
  // A floor of 2-pixel speckles (300 per 320x240 frame): components the size rule rejects.
  for (int s = 0; s < px(300); ++s)
    m.labels(cv::Rect((s * 37) % (w - 2), h / 2 + (s * 53) % (h / 2), 2, 1))
        .setTo(static_cast<int>(Label::kObstacle));
  // The 45-degree rig: the centre distance (horizontal distances of 9,630 centre hazard pixels,
  // their 10th percentile and the filter) is computed in every frame.
  m.camera.focal_px = 246.8 * scale;
  m.camera.cx = 0.5 * w - 0.5;
  m.camera.cy = 0.5 * h - 0.5;
  m.camera.tilt_rad = 0.7854;
  m.camera.baseline_m = 0.06;
  m.camera.height_m = 1.6;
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
void BM_FeedbackUpdate752x480(benchmark::State& state) {
  feedback_update(state, true, 752.0 / 320.0);
}
BENCHMARK(BM_FeedbackUpdate);
BENCHMARK(BM_FeedbackUpdate752x480);
BENCHMARK(BM_FeedbackUpdateWithoutDistance);

}  // namespace

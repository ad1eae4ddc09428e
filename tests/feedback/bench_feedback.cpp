// SPDX-License-Identifier: Apache-2.0
// Cost of one Feedback::update on a 320x240 obstacle map (the paper's camera resolution).
#include <benchmark/benchmark.h>

#include "glasses/feedback/feedback.hpp"

namespace {

void BM_FeedbackUpdate(benchmark::State& state) {
  using glasses::ground::Label;
  glasses::ground::ObstacleMap m;
  m.labels = cv::Mat(240, 320, CV_8UC1, cv::Scalar(static_cast<int>(Label::kGround)));
  m.labels.rowRange(0, 120).setTo(static_cast<int>(Label::kOutside));
  m.depth_m = cv::Mat(240, 320, CV_32FC1, cv::Scalar(3.0f));
  m.labels(cv::Rect(100, 150, 120, 90)).setTo(static_cast<int>(Label::kObstacle));
  m.labels(cv::Rect(10, 200, 30, 40)).setTo(static_cast<int>(Label::kDropOff));
  glasses::feedback::Feedback fb(glasses::feedback::FeedbackConfig{});
  double t = 0.0;
  for (auto _ : state) {
    glasses::feedback::Decision d = fb.update(m, t);
    benchmark::DoNotOptimize(d);
    t += 50.0;
  }
}
BENCHMARK(BM_FeedbackUpdate);

}  // namespace

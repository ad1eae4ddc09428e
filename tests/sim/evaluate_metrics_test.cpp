// SPDX-License-Identifier: Apache-2.0
// The evaluation's bookkeeping on hand-made frames: false alarms and their +-0.5 s window,
// obstacle-free time, warnings, object-level detection, the targets' PASS/MISS.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "glasses/eval/aid_eval.hpp"

namespace {

using glasses::eval::EvalCounts;
using glasses::eval::ScenarioEvaluator;

constexpr int kW = 30, kH = 20;

struct Fixture {
  glasses::sim::SimFrame frame;
  glasses::ground::ObstacleMap map;
  glasses::ground::GroundResult ground;
  cv::Mat words{kH, kW, CV_16UC1, cv::Scalar(0)};
  std::array<glasses::feedback::RegionCounts, 3> counts{};
  glasses::feedback::FeedbackConfig config;
  glasses::ground::CameraGeometry geometry{.focal_px = 100,
                                           .cx = 15,
                                           .cy = 10,
                                           .baseline_m = 0.06,
                                           .height_m = 1.5,
                                           .tilt_rad = 0.5,
                                           .width = kW,
                                           .height = kH};
  Fixture() {
    frame.left = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0));
    frame.disparity = cv::Mat(kH, kW, CV_32FC1, cv::Scalar(0));
    frame.object_ids = cv::Mat(kH, kW, CV_16UC1, cv::Scalar(0));
    map.labels = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(1));  // ground
    for (auto& c : counts) c.analysed = 10 * 10;
    ground.source = glasses::ground::LineSource::kFit;
  }
  void step(ScenarioEvaluator& e, int index, std::array<bool, 3> truth, std::array<bool, 3> motors,
            std::optional<std::array<bool, 3>> raw = std::nullopt) {
    frame.truth.frame = index;
    frame.truth.t_s = index / 20.0;
    frame.truth.region_alarm = truth;
    glasses::feedback::Decision d;
    d.motors = motors;
    d.raw_alarm = raw.value_or(motors);
    e.add(frame, words, ground, map, kH / 2, d, counts);
  }
};

TEST(EvaluateMetrics, TurnOnWithoutTruthWithinHalfASecondIsAFalseAlarm) {
  Fixture f;
  ScenarioEvaluator e("t", f.geometry, 20, 200, f.config, 64);
  // Truth alarm in the centre for frames 100..119; the centre motor turns on at 92 (8 frames =
  // 0.4 s early: not false) and the left motor at 30 (no truth anywhere: false, free stretch).
  for (int i = 0; i < 200; ++i) {
    const bool truth = i >= 100 && i < 120;
    f.step(e, i, {false, truth, false}, {i >= 30 && i < 34, i >= 92 && i < 122, false});
  }
  const EvalCounts c = e.finish();
  EXPECT_EQ(c.turn_ons, 2);
  EXPECT_EQ(c.false_alarms, 1);
  EXPECT_EQ(c.false_alarms_free, 1);
  // Free time: 200 frames minus 20 alarm frames and 10 frames either side.
  EXPECT_NEAR(c.free_seconds, (200 - 40) / 20.0, 1e-9);
  EXPECT_EQ(c.regions[1].tp, 20);
  EXPECT_EQ(c.regions[1].fp, 10);
  EXPECT_EQ(c.regions[0].fp, 4);
  // The false-alarm target is measured on free walks only (scenarios without any truth alarm).
  EXPECT_EQ(c.free_walk_seconds, 0.0);
  const auto find_fa = [](const std::vector<glasses::eval::TargetResult>& targets) {
    return std::find_if(targets.begin(), targets.end(), [](const auto& t) {
      return t.name.find("false alarms") != std::string::npos;
    });
  };
  const auto targets = glasses::eval::evaluate_targets(c, 0);
  ASSERT_NE(find_fa(targets), targets.end());
  EXPECT_FALSE(find_fa(targets)->has_data);

  // A free walk of 200 frames with one turn-on: 1 false alarm in 10 s = 6 per minute.
  ScenarioEvaluator walk("walk", f.geometry, 20, 200, f.config, 64);
  for (int i = 0; i < 200; ++i)
    f.step(walk, i, {false, false, false}, {false, i >= 50 && i < 60, false});
  EvalCounts w = walk.finish();
  EXPECT_EQ(w.false_alarms_free_walk, 1);
  EXPECT_NEAR(w.free_walk_seconds, 10.0, 1e-9);
  w += c;
  const auto merged = glasses::eval::evaluate_targets(w, 0);
  const auto fa = find_fa(merged);
  ASSERT_NE(fa, merged.end());
  EXPECT_NEAR(fa->value, 6.0, 1e-9);
  EXPECT_FALSE(fa->pass);
}

TEST(EvaluateMetrics, ObjectDetectionNeedsItsOwnHazardPixelsAndWarningsTrackTheMotor) {
  Fixture f;
  ScenarioEvaluator e("t", f.geometry, 20, 100, f.config, 64);
  glasses::sim::ObjectTruth box;
  box.id = 0;
  box.name = "box";
  box.kind = "box";
  box.height_m = 0.3;
  box.region_pixels = {0, 40, 0};
  box.in_range = true;
  // The box covers centre-region pixels (rows 10..13, columns 10..19 -> 40 pixels).
  f.frame.object_ids(cv::Rect(10, 10, 10, 4)).setTo(1);
  for (int i = 0; i < 10; ++i) {
    box.distance_m = 2.5 - 0.05 * i;
    f.frame.truth.objects = {box};
    // Frames 0-1: the centre alarms from hazard pixels elsewhere (not the box): not detected.
    // Frames 2-9: the host marks the box's pixels: detected; the motor turns on at frame 3.
    f.map.labels.setTo(1);
    if (i < 2) {
      f.map.labels(cv::Rect(10, 16, 10, 4)).setTo(2);
    } else {
      f.map.labels(cv::Rect(10, 10, 10, 4)).setTo(2);
    }
    f.step(e, i, {false, true, false}, {false, i >= 3, false}, {{false, true, false}});
  }
  const EvalCounts c = e.finish();
  // Standing 0.30-0.50 m at 2-3 m: the centre alarms before persistence in every frame, but only
  // frames 2..9 owe it to the box.
  const auto& r = c.standing[4][2];
  EXPECT_EQ(r.total, 10);
  EXPECT_EQ(r.hits, 8);
  EXPECT_EQ(c.standing_020_1to3.total, 10);
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_TRUE(c.warnings[0].signalled);
  EXPECT_NEAR(c.warnings[0].warning_s, 3 / 20.0, 1e-9);
  EXPECT_NEAR(c.warnings[0].signal_distance_m, 2.35, 1e-9);
  EXPECT_NEAR(c.warnings[0].warning_m, 0.15, 1e-9);
}

TEST(EvaluateMetrics, GroundLineErrorIsTheMeanOverTheAnalysedRows) {
  Fixture f;
  ScenarioEvaluator e("t", f.geometry, 20, 10, f.config, 64);
  f.frame.truth.ground_a = 0.1;
  f.frame.truth.ground_b = 1.0;
  f.ground.a = 0.1;
  f.ground.b = 1.5;  // 0.5 px off on every row
  f.step(e, 0, {}, {});
  f.ground.source = glasses::ground::LineSource::kNominal;  // not scored
  f.step(e, 1, {}, {});
  const EvalCounts c = e.finish();
  ASSERT_EQ(c.ground_error_px.size(), 1u);
  EXPECT_NEAR(c.ground_error_px[0], 0.5, 1e-12);
  EXPECT_EQ(c.ground_nominal_frames, 1);
}

}  // namespace

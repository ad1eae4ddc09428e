// SPDX-License-Identifier: Apache-2.0
// The evaluation's bookkeeping on hand-made frames: false alarms and their +-0.5 s window,
// obstacle-free time, warnings, object-level detection, the targets' PASS/MISS.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "eval_fixture.hpp"
#include "glasses/eval/aid_eval.hpp"

namespace {

using glasses::eval::EvalCounts;
using glasses::eval::ScenarioEvaluator;

using glasses::eval::testing::kH;
using glasses::eval::testing::kW;

struct Fixture : glasses::eval::testing::EvalFrameFixture {
  void step(ScenarioEvaluator& e, int index, std::array<bool, 3> truth, std::array<bool, 3> motors,
            std::optional<std::array<bool, 3>> raw = std::nullopt) {
    frame.truth.frame = index;
    frame.truth.t_s = index / 20.0;
    frame.truth.region_alarm = truth;
    glasses::feedback::Decision d;
    d.motors = motors;
    d.raw_alarm = raw.value_or(motors);
    d.cannot_see = cannot_see;
    if (speech_kind != glasses::feedback::SpeechKind::kNone) {
      d.speech = "message";
      d.speech_kind = speech_kind;
      d.center_distance_m = 2.0;
    }
    e.add(frame, words, ground, map, kH / 2, d, counts);
  }
  std::array<bool, 3> cannot_see{};  ///< the next steps' cue (Decision::cannot_see)
  glasses::feedback::SpeechKind speech_kind = glasses::feedback::SpeechKind::kNone;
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

const glasses::eval::TargetResult* find_target(
    const std::vector<glasses::eval::TargetResult>& targets, const std::string& name) {
  for (const auto& t : targets)
    if (t.name.find(name) != std::string::npos) return &t;
  return nullptr;
}

TEST(EvaluateMetrics, MotorTimeInObstacleFreeStretchesAndCannotSeeAreCountedPerRegion) {
  Fixture f;
  ScenarioEvaluator e("t", f.geometry, 20, 200, f.config, 64);
  // Truth in the centre for frames 100..119: frames 90..129 are not obstacle-free (160 are).
  // Left motor on 30..59; centre on 95..125 (not free time); all three on 150..154; the
  // cannot-see cue in the right region in frames 150..169 and in the centre in 85..94 (5 of them
  // free); the ground line is the nominal fallback in 160..169 (counted apart, not the cue).
  for (int i = 0; i < 200; ++i) {
    const bool all = i >= 150 && i < 155;
    f.ground.source = i >= 160 && i < 170 ? glasses::ground::LineSource::kNominal
                                          : glasses::ground::LineSource::kFit;
    f.cannot_see = {false, i >= 85 && i < 95, i >= 150 && i < 170};
    f.step(e, i, {false, i >= 100 && i < 120, false},
           {(i >= 30 && i < 60) || all, (i >= 95 && i < 126) || all, all});
  }
  const EvalCounts c = e.finish();
  EXPECT_EQ(c.free_frames, 160);
  EXPECT_EQ(c.free_motor_frames[0], 35);
  EXPECT_EQ(c.free_motor_frames[1], 5);
  EXPECT_EQ(c.free_motor_frames[2], 5);
  EXPECT_EQ(c.free_any_motor_frames, 35);
  EXPECT_EQ(c.free_all_motor_frames, 5);
  EXPECT_EQ(c.false_alarms_free_region[0], 2);
  EXPECT_EQ(c.false_alarms_free_region[1], 1);
  EXPECT_EQ(c.false_alarms_free_region[2], 1);
  EXPECT_EQ(c.cannot_see_frames, 30);
  EXPECT_EQ(c.cannot_see_region_frames[0], 0);
  EXPECT_EQ(c.cannot_see_region_frames[1], 10);
  EXPECT_EQ(c.cannot_see_region_frames[2], 20);
  EXPECT_EQ(c.cannot_see_free_frames, 25);
  EXPECT_EQ(c.cannot_see_free_region_frames[1], 5);
  EXPECT_EQ(c.cannot_see_free_region_frames[2], 20);
  EXPECT_EQ(c.ground_nominal_frames, 10);
  EXPECT_EQ(c.all_three_without_cause_frames, 5);
  EXPECT_EQ(c.unseen_walks, 0) << "not a walk where the ground cannot be seen";
  EXPECT_EQ(c.free_walk_frames, 0);  // truth alarms: not a free walk
  const auto none = glasses::eval::evaluate_targets(c, 0);
  ASSERT_NE(find_target(none, "motor on, free walk"), nullptr);
  EXPECT_FALSE(find_target(none, "motor on, free walk")->has_data);

  // A free walk of 100 frames: the left motor on in 10 of them, the ground not seen in 6.
  ScenarioEvaluator walk("walk", f.geometry, 20, 100, f.config, 64);
  f.ground.source = glasses::ground::LineSource::kFit;
  for (int i = 0; i < 100; ++i) {
    f.cannot_see = {false, i < 6, i < 3};
    f.step(walk, i, {false, false, false}, {i >= 40 && i < 50, false, false});
  }
  EvalCounts w = walk.finish();
  EXPECT_EQ(w.free_walk_frames, 100);
  EXPECT_EQ(w.free_walk_motor_frames[0], 10);
  EXPECT_EQ(w.free_walk_cannot_see_frames, 6);
  w += c;
  EXPECT_EQ(w.free_frames, 260);
  EXPECT_EQ(w.free_motor_frames[0], 45);
  const auto targets = glasses::eval::evaluate_targets(w, 0);
  const auto* on = find_target(targets, "motor on, free walk");
  ASSERT_NE(on, nullptr);
  EXPECT_NEAR(on->value, 0.10, 1e-12);
  EXPECT_FALSE(on->pass);
  const auto* blind = find_target(targets, "cannot see");
  ASSERT_NE(blind, nullptr);
  EXPECT_NEAR(blind->value, 0.06, 1e-12);
  EXPECT_FALSE(blind->pass);
}

TEST(EvaluateMetrics, VisibilityDistanceFollowsTheRigGeometry) {
  Fixture f;
  glasses::ground::CameraGeometry g = f.geometry;  // 1.5 m high, tilted 0.5 rad, cy 10, f 100
  // Top analysed row 10 = the principal row: its ray is depressed by the tilt alone.
  auto v = glasses::eval::visibility_distance(g, 10, 0.3);
  EXPECT_NEAR(v.rows_m, 1.2 / std::tan(0.5), 1e-9);
  EXPECT_NEAR(v.disparity_m, (8 * 100 * 0.06 - 1.2 * std::sin(0.5)) / std::cos(0.5), 1e-9);
  EXPECT_NEAR(v.distance_m, v.rows_m, 1e-12);
  // Row 15: 5 px below the axis.
  v = glasses::eval::visibility_distance(g, 15, 0.0);
  EXPECT_NEAR(v.rows_m, 1.5 / std::tan(0.5 + std::atan(0.05)), 1e-9);
  // A point at or above the camera is never below the top row's ray.
  EXPECT_EQ(glasses::eval::visibility_distance(g, 10, 1.5).distance_m, 0.0);
  // A tiny baseline: the smallest disparity word (1/8 px) ends the range first.
  g.baseline_m = 0.001;
  v = glasses::eval::visibility_distance(g, 10, 0.3);
  EXPECT_NEAR(v.distance_m, (0.8 - 1.2 * std::sin(0.5)) / std::cos(0.5), 1e-9);
  EXPECT_LT(v.distance_m, v.rows_m);
  // Reference points: the top of a low box, the lowest hazard point of a pole taller than the
  // camera, a hanging object's bottom, a drop-off's edge.
  EXPECT_EQ(glasses::eval::visibility_point_height(false, false, 0.3, 1.6, 0.1), 0.3);
  EXPECT_EQ(glasses::eval::visibility_point_height(false, false, 2.5, 1.6, 0.1), 0.1);
  EXPECT_EQ(glasses::eval::visibility_point_height(true, false, 1.0, 1.6, 0.1), 1.0);
  EXPECT_EQ(glasses::eval::visibility_point_height(false, true, 0.3, 1.6, 0.1), 0.0);

  // Through the evaluator: a 0.30 m box signalled at 1.8 m (analysed rows from 10: visible from
  // 2.196 m -> 82 %) and a pole never signalled (0 %).
  ScenarioEvaluator e("t", f.geometry, 20, 20, f.config, 64);
  glasses::sim::ObjectTruth box;
  box.id = 0, box.name = "box", box.kind = "box", box.height_m = 0.3, box.in_range = true;
  box.region_pixels = {0, 40, 0};
  glasses::sim::ObjectTruth pole = box;
  pole.id = 1, pole.name = "pole", pole.kind = "pole", pole.height_m = 2.5;
  pole.region_pixels = {40, 0, 0};
  for (int i = 0; i < 10; ++i) {
    box.distance_m = 2.0 - 0.1 * i;
    pole.distance_m = 2.0 - 0.1 * i;
    f.frame.truth.objects = {box, pole};
    f.step(e, i, {true, true, false}, {false, i >= 2, false});
  }
  const EvalCounts c = e.finish();
  ASSERT_EQ(c.warnings.size(), 2u);
  EXPECT_NEAR(c.warnings[0].visibility_m, 1.2 / std::tan(0.5), 1e-9);
  EXPECT_NEAR(c.warnings[0].signal_distance_m, 1.8, 1e-9);
  EXPECT_NEAR(c.warnings[1].visibility_m, 1.4 / std::tan(0.5), 1e-9);
  EXPECT_FALSE(c.warnings[1].signalled);
  const auto targets = glasses::eval::evaluate_targets(c, 0);
  const auto* at_90 = find_target(targets, "90 % of visibility");
  ASSERT_NE(at_90, nullptr);
  EXPECT_EQ(at_90->measured, "0 of 2");
  EXPECT_FALSE(at_90->pass);
  const auto* at_2m = find_target(targets, "signalled at >= 2 m");
  ASSERT_NE(at_2m, nullptr);
  EXPECT_EQ(at_2m->measured, "0 of 2");
}

}  // namespace

namespace {

TEST(EvaluateMetrics, GroundNotVisibleWalksNeedTheCueAndNeverAllThreeMotors) {
  Fixture f;
  glasses::eval::EvalOptions unseen;
  unseen.ground_not_visible = true;
  // 100 frames: the cue in the centre in 20..89 (70 %), in the left in 20..39; the centre speaks
  // "Ground not visible" once (not a distance message).
  ScenarioEvaluator e("plain", f.geometry, 20, 100, f.config, 64, unseen);
  for (int i = 0; i < 100; ++i) {
    f.cannot_see = {i >= 20 && i < 40, i >= 20 && i < 90, false};
    f.speech_kind =
        i == 22 ? glasses::feedback::SpeechKind::kCannotSee : glasses::feedback::SpeechKind::kNone;
    f.step(e, i, {false, false, false}, {false, false, false});
  }
  const EvalCounts c = e.finish();
  EXPECT_EQ(c.unseen_walks, 1);
  EXPECT_EQ(c.unseen_frames, 100);
  EXPECT_EQ(c.unseen_cue_frames, 70);
  EXPECT_EQ(c.unseen_cue_region_frames[0], 20);
  EXPECT_EQ(c.unseen_cue_region_frames[1], 70);
  EXPECT_EQ(c.cannot_see_messages, 1);
  EXPECT_TRUE(c.speech.empty()) << "the cue's phrase is no distance message";
  auto targets = glasses::eval::evaluate_targets(c, 0);
  const auto* t = find_target(targets, "ground not visible");
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->has_data);
  EXPECT_NEAR(t->value, 0.70, 1e-12);
  EXPECT_TRUE(t->pass) << t->measured;

  // The same walk with all three motors on (no truth) in 3 frames: missed.
  ScenarioEvaluator alarmed("plain", f.geometry, 20, 100, f.config, 64, unseen);
  f.speech_kind = glasses::feedback::SpeechKind::kNone;
  for (int i = 0; i < 100; ++i) {
    const bool all = i >= 95 && i < 98;
    f.cannot_see = {false, i >= 20 && i < 90, false};
    f.step(alarmed, i, {false, false, false}, {all, all, all});
  }
  EvalCounts a = alarmed.finish();
  EXPECT_EQ(a.unseen_all_three_frames, 3);
  targets = glasses::eval::evaluate_targets(a, 0);
  EXPECT_FALSE(find_target(targets, "ground not visible")->pass);

  // Too little cue (40 %): missed; and a walk that is not "ground not visible" gives no data.
  ScenarioEvaluator faint("plain", f.geometry, 20, 100, f.config, 64, unseen);
  for (int i = 0; i < 100; ++i) {
    f.cannot_see = {false, i < 40, false};
    f.step(faint, i, {false, false, false}, {false, false, false});
  }
  targets = glasses::eval::evaluate_targets(faint.finish(), 0);
  EXPECT_FALSE(find_target(targets, "ground not visible")->pass);
  ScenarioEvaluator seen("tiles", f.geometry, 20, 100, f.config, 64);
  for (int i = 0; i < 100; ++i) f.step(seen, i, {false, false, false}, {false, false, false});
  targets = glasses::eval::evaluate_targets(seen.finish(), 0);
  EXPECT_FALSE(find_target(targets, "ground not visible")->has_data);
}

}  // namespace

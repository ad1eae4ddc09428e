// SPDX-License-Identifier: Apache-2.0
// The evaluation's centre-distance and speech scoring on hand-made frames: the logged distance's
// error against the true horizontal distance, spoken values within their rounding, repeats while
// the true distance hardly moved, and the three targets' PASS/MISS.
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "eval_fixture.hpp"
#include "glasses/eval/aid_eval.hpp"

namespace {

using glasses::eval::EvalCounts;
using glasses::eval::ScenarioEvaluator;

using glasses::eval::testing::kH;
using glasses::eval::testing::kW;

struct Frames : glasses::eval::testing::EvalFrameFixture {
  /// One frame with the centre motor on: the logged distance, the true one, a message or none.
  void step(ScenarioEvaluator& e, int index, std::optional<double> logged,
            std::optional<double> truth, bool speak) {
    frame.truth.frame = index;
    frame.truth.t_s = index / 20.0;
    frame.truth.region_alarm = {false, true, false};
    frame.truth.centre_distance_m = truth;
    glasses::feedback::Decision d;
    d.motors = {false, true, false};
    d.raw_alarm = d.motors;
    d.center_distance_m = logged;
    if (speak) {
      d.speech = "message";
      d.speech_kind = glasses::feedback::SpeechKind::kDistance;
    }
    e.add(frame, words, ground, map, kH / 2, d, counts);
  }
};

const glasses::eval::TargetResult& find(const std::vector<glasses::eval::TargetResult>& t,
                                        const std::string& prefix) {
  for (const auto& r : t)
    if (r.name.rfind(prefix, 0) == 0) return r;
  static const glasses::eval::TargetResult none;
  ADD_FAILURE() << "no target " << prefix;
  return none;
}

TEST(EvaluateDistance, LoggedErrorSpokenRoundingAndNoiseRepeats) {
  Frames f;
  ScenarioEvaluator e("t", f.geometry, 20, 100, f.config, 64);
  // Errors 0.05, 0.05, 0.30 m while the motor is on; one frame without truth.
  f.step(e, 0, 2.45, 2.4, true);  // spoken 2 for 2.4: within (+-0.5)
  f.step(e, 1, 2.35, 2.3, false);
  f.step(e, 2, 2.0, 2.3, false);
  f.step(e, 3, 2.0, std::nullopt, false);
  f.step(e, 4, 1.2, 2.1, true);  // a repeat with the truth moved 0.3 m: noise; spoken 1 for 2.1
  f.step(e, 5, 0.9, 1.3, true);  // truth moved 0.8 m since the last message: not noise
  const EvalCounts c = e.finish();
  ASSERT_EQ(c.distance_error_m.size(), 5u);
  EXPECT_NEAR(c.distance_error_m[0], 0.05, 1e-9);
  EXPECT_NEAR(c.distance_error_m[3], 0.9, 1e-9);
  EXPECT_EQ(c.distance_without_truth, 1);
  ASSERT_EQ(c.speech.size(), 3u);
  EXPECT_TRUE(c.speech[0].within_rounding);
  EXPECT_FALSE(c.speech[1].within_rounding);  // "1" for 2.1 m
  EXPECT_TRUE(c.speech[2].within_rounding);   // "1" for 1.3 m
  EXPECT_FALSE(c.speech[0].repeat);
  EXPECT_TRUE(c.speech[1].noise_repeat);
  EXPECT_TRUE(c.speech[2].repeat);
  EXPECT_FALSE(c.speech[2].noise_repeat);
  const auto targets = glasses::eval::evaluate_targets(c, 0);
  const auto& median = find(targets, "median centre distance error");
  EXPECT_NEAR(median.value, 0.30, 1e-9);  // median of 0.05, 0.05, 0.3, 0.4, 0.9
  EXPECT_FALSE(median.pass);
  EXPECT_FALSE(find(targets, "spoken distance within its rounding").pass);  // 2 of 3
  EXPECT_FALSE(find(targets, "repeats with the true distance moved").pass);
}

TEST(EvaluateDistance, TargetsPassOnGoodDistances) {
  Frames f;
  ScenarioEvaluator e("t", f.geometry, 20, 100, f.config, 64);
  for (int k = 0; k < 40; ++k) {
    const double truth = 3.0 - 0.05 * k;
    f.step(e, k, truth + 0.04, truth, k == 0 || k == 20);
  }
  const EvalCounts c = e.finish();
  const auto targets = glasses::eval::evaluate_targets(c, 0);
  EXPECT_TRUE(find(targets, "median centre distance error").pass);
  const auto& within = find(targets, "spoken distance within its rounding");
  EXPECT_TRUE(within.pass) << within.measured;
  EXPECT_TRUE(find(targets, "repeats with the true distance moved").pass);
  // A truth below half a step is spoken as the smallest step ("1 metre"): within its rounding.
  ScenarioEvaluator near("n", f.geometry, 20, 10, f.config, 64);
  f.step(near, 0, 0.3, 0.35, true);
  EXPECT_TRUE(near.finish().speech.at(0).within_rounding);
}

}  // namespace

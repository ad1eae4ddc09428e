// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <vector>

#include "glasses/feedback/speech_policy.hpp"

namespace glasses::feedback {
namespace {

struct Frame {
  bool alarm;
  std::optional<double> d;
};

/// Runs frames 50 ms apart; returns (frame index, message) for every message.
std::vector<std::pair<int, std::string>> run(SpeechPolicy& p, const std::vector<Frame>& frames,
                                             double t0 = 0.0) {
  std::vector<std::pair<int, std::string>> out;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (auto m = p.update(frames[i].alarm, frames[i].d, t0 + 50.0 * static_cast<double>(i))) {
      out.emplace_back(static_cast<int>(i), *m);
    }
  }
  return out;
}

TEST(SpeechPolicy, MessagesAndRounding) {
  FeedbackConfig c;
  SpeechPolicy p(c);
  EXPECT_EQ(p.message(2.0), "Obstacle, 2 metres");
  EXPECT_EQ(p.message(2.49), "Obstacle, 2 metres");
  EXPECT_EQ(p.message(2.5), "Obstacle, 3 metres") << "half up";
  EXPECT_EQ(p.message(1.2), "Obstacle, 1 metre");
  EXPECT_EQ(p.message(0.3), "Obstacle, 1 metre") << "never zero";
  c.speech_resolution_m = 0.5;
  c.phrase = "Ostacolo, {} metri";
  c.phrase_one = "Ostacolo, {} metro";
  SpeechPolicy it(c);
  EXPECT_EQ(it.message(1.3), "Ostacolo, 1.5 metri");
  EXPECT_EQ(it.message(0.9), "Ostacolo, 1 metro");
  EXPECT_EQ(it.message(0.1), "Ostacolo, 0.5 metri");
}

TEST(SpeechPolicy, ApproachSpeaksEveryMetre) {
  SpeechPolicy p{FeedbackConfig{}};
  std::vector<Frame> f;
  // 4.25 m down to 1.0 m in exact binary steps of 0.25 m.
  for (int k = 0; k <= 13; ++k) f.push_back({true, 4.25 - 0.25 * k});
  const auto said = run(p, f);
  ASSERT_EQ(said.size(), 4u);
  EXPECT_EQ(said[0], (std::pair<int, std::string>{0, "Obstacle, 4 metres"}));
  EXPECT_EQ(said[1], (std::pair<int, std::string>{4, "Obstacle, 3 metres"}));  // moved 1.0 m
  EXPECT_EQ(said[2], (std::pair<int, std::string>{8, "Obstacle, 2 metres"}));
  EXPECT_EQ(said[3], (std::pair<int, std::string>{12, "Obstacle, 1 metre"}));
}

TEST(SpeechPolicy, NoiseAroundARoundingBoundaryStaysQuiet) {
  SpeechPolicy p{FeedbackConfig{}};
  std::vector<Frame> f;
  for (int k = 0; k < 40; ++k) f.push_back({true, k % 2 == 0 ? 2.45 : 2.55});  // "2" vs "3"
  const auto said = run(p, f);
  ASSERT_EQ(said.size(), 1u) << "compared unrounded: 0.1 m of jitter is not a 1 m change";
  EXPECT_EQ(said[0].second, "Obstacle, 2 metres");
}

TEST(SpeechPolicy, MovingAwayAlsoCounts) {
  SpeechPolicy p{FeedbackConfig{}};
  const auto said = run(p, {{true, 2.0}, {true, 2.6}, {true, 2.99}, {true, 3.0}, {true, 3.5}});
  ASSERT_EQ(said.size(), 2u);
  EXPECT_EQ(said[1], (std::pair<int, std::string>{3, "Obstacle, 3 metres"}));
}

TEST(SpeechPolicy, ShortDropoutIsTheSameObstacleLongOneIsNew) {
  FeedbackConfig c;
  c.speech_rearm_ms = 1500;
  SpeechPolicy p(c);
  std::vector<Frame> f = {{true, 2.0}};
  for (int k = 0; k < 10; ++k) f.push_back({false, std::nullopt});  // 500 ms clear
  f.push_back({true, 2.2});                                         // same obstacle: quiet
  for (int k = 0; k < 40; ++k) f.push_back({false, std::nullopt});  // 2 s clear
  f.push_back({true, 2.1});                                         // new obstacle: spoken
  const auto said = run(p, f);
  ASSERT_EQ(said.size(), 2u);
  EXPECT_EQ(said[0].first, 0);
  EXPECT_EQ(said[1].first, 52);
  EXPECT_EQ(said[1].second, "Obstacle, 2 metres");
}

TEST(SpeechPolicy, WaitsForADistanceAndIgnoresDistancesWithoutAlarm) {
  SpeechPolicy p{FeedbackConfig{}};
  const auto said =
      run(p, {{false, 3.0}, {true, std::nullopt}, {true, std::nullopt}, {true, 3.2}, {true, 3.1}});
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0], (std::pair<int, std::string>{3, "Obstacle, 3 metres"}));
  p.reset();
  EXPECT_TRUE(p.update(true, 3.1, 1000.0).has_value()) << "reset starts a new episode";
}

}  // namespace
}  // namespace glasses::feedback

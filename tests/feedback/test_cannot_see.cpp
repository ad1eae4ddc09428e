// SPDX-License-Identifier: Apache-2.0
// The "cannot see" cue (docs/feedback.md, "Cannot see"): the unknown share of each region, its own
// persistence, a confirmed obstacle winning in its region, and "Ground not visible" spoken once.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "glasses/feedback/feedback.hpp"

namespace glasses::feedback {
namespace {

using ground::Label;
using ground::ObstacleMap;

constexpr int kW = 90;
constexpr int kH = 60;

/// A 90x60 map: upper half outside, lower half ground; the default regions are 30x30 each.
ObstacleMap ground_map() {
  ObstacleMap m;
  m.labels = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(static_cast<int>(Label::kGround)));
  m.labels.rowRange(0, kH / 2).setTo(static_cast<int>(Label::kOutside));
  m.region_top = kH / 2;
  return m;
}

/// Region i (0 left, 1 centre, 2 right) with its first `rows` of 30 rows unknown.
void unknown_rows(ObstacleMap& m, int region, int rows) {
  m.labels(cv::Rect(30 * region, kH / 2, 30, rows)).setTo(static_cast<int>(Label::kUnknown));
}

std::array<RegionCounts, 3> counts_with_unknown(std::array<int, 3> unknown) {
  std::array<RegionCounts, 3> c{};
  for (std::size_t i = 0; i < 3; ++i) c[i] = {.analysed = 100, .hazard = 0, .unknown = unknown[i]};
  return c;
}

FeedbackConfig immediate() {
  FeedbackConfig c;
  c.cannot_see_on_frames = 1;
  c.cannot_see_off_frames = 1;
  return c;
}

TEST(CannotSee, RegionCountsCountUnknownPixels) {
  ObstacleMap m = ground_map();
  unknown_rows(m, 1, 12);
  std::array<RegionCounts, 3> counts;
  count_regions(FeedbackConfig{}, m, counts);
  EXPECT_EQ(counts[0].unknown, 0);
  EXPECT_EQ(counts[1].unknown, 12 * 30);
  EXPECT_EQ(counts[1].analysed, 900);
  EXPECT_NEAR(counts[1].unknown_fraction(), 0.4, 1e-12);
  EXPECT_EQ(counts[1].hazard, 0) << "unknown is never a hazard";
}

TEST(CannotSee, AMostlyUnknownRegionGivesTheCueAfterItsPersistenceAndNoAlarm) {
  Feedback fb(FeedbackConfig{});  // defaults: on after 3 frames, off after 5
  ObstacleMap blind = ground_map();
  unknown_rows(blind, 1, 30);  // the centre sees nothing
  const ObstacleMap clear = ground_map();
  std::string cues;
  for (int f = 0; f < 12; ++f) {
    const Decision d = fb.update(f < 6 ? blind : clear, 50.0 * f);
    EXPECT_EQ(d.motors, (std::array<bool, 3>{false, false, false})) << "frame " << f;
    EXPECT_FALSE(d.cannot_see[0] || d.cannot_see[2]) << "frame " << f;
    EXPECT_NEAR(d.unknown_fraction[1], f < 6 ? 1.0 : 0.0, 1e-12);
    cues += d.cannot_see[1] ? '1' : '0';
  }
  // On at the third blind frame, off at the fifth clear one.
  EXPECT_EQ(cues, "001111111100");
}

TEST(CannotSee, TheUnknownShareThresholdIsInclusive) {
  FeedbackConfig c = immediate();
  c.unknown_fraction = 0.5;
  CannotSeeCue cue(c);
  Decision d;
  cue.update(counts_with_unknown({49, 50, 100}), 0, d);
  EXPECT_EQ(d.cannot_see, (std::array<bool, 3>{false, true, true}));
  EXPECT_EQ(d.cannot_see_bits(), 6);
  EXPECT_TRUE(d.any_cannot_see());
  // A region with no analysed pixel (all outside) is not "cannot see".
  Decision e;
  std::array<RegionCounts, 3> none{};
  CannotSeeCue fresh(c);
  fresh.update(none, 0, e);
  EXPECT_FALSE(e.any_cannot_see());
}

TEST(CannotSee, AConfirmedObstacleWinsInItsRegion) {
  CannotSeeCue cue(immediate());
  Decision d;
  d.motors = {false, true, false};  // the centre alarms on the part it can see
  cue.update(counts_with_unknown({80, 80, 80}), 0, d);
  EXPECT_EQ(d.cannot_see, (std::array<bool, 3>{true, false, true}));
  // When the obstacle's alarm ends the cue shows again.
  Decision next;
  cue.update(counts_with_unknown({80, 80, 80}), 50, next);
  EXPECT_EQ(next.cannot_see, (std::array<bool, 3>{true, true, true}));
}

/// The centre region: its upper `unknown` rows kUnknown, the next `obstacle` rows kObstacle.
ObstacleMap centre_map(int unknown, int obstacle) {
  ObstacleMap m = ground_map();
  unknown_rows(m, 1, unknown);
  if (obstacle > 0) {
    m.labels(cv::Rect(30, kH / 2 + unknown, 30, obstacle))
        .setTo(static_cast<int>(Label::kObstacle));
  }
  return m;
}

/// The centre motor over a pattern of frames ('1': the map with hazards, '0': without).
std::string centre_motor(const FeedbackConfig& c, int unknown, const std::string& pattern) {
  Feedback fb(c);
  const ObstacleMap with = centre_map(unknown, 2), without = centre_map(unknown, 0);
  std::string out;
  for (std::size_t f = 0; f < pattern.size(); ++f) {
    const Decision d = fb.update(pattern[f] == '1' ? with : without, 50.0 * static_cast<double>(f));
    out += d.motors[1] ? '1' : '0';
  }
  return out;
}

TEST(CannotSee, AlarmBurstsWhereTheGroundIsUnseenNeedTheLongerOnDelay) {
  // The corridor's end wall (README): the centre 80-90 % unknown, the trusted islands of the plain
  // floor crossing the 5 % fraction for one or two frames at a time. 24 of 30 rows unknown (80 %)
  // and 2 rows of obstacle (6.7 % of the region) in the burst frames.
  const FeedbackConfig c;  // on_frames 2, cannot_see_alarm_on_frames 3, unknown_fraction 0.5
  const std::string bursts = "0110110101100000";
  EXPECT_EQ(centre_motor(c, 24, bursts), std::string(bursts.size(), '0'))
      << "bursts of two frames in a region that cannot see do not turn the motor on";
  FeedbackConfig old = c;
  old.cannot_see_alarm_on_frames = 1;  // the rule before: on_frames alone
  EXPECT_EQ(centre_motor(old, 24, bursts), "0011111111111100");
  // A hazard that persists (a real wall, a box) still turns the motor on, one frame later.
  EXPECT_EQ(centre_motor(c, 24, "0111111000000"), "0001111111000");
  // Where the ground is seen (12 rows unknown: 40 %) the on-delay stays on_frames.
  EXPECT_EQ(centre_motor(c, 12, bursts), "0011111111111100");
  // Never shorter than on_frames.
  FeedbackConfig slow = c;
  slow.on_frames = 4;
  EXPECT_EQ(centre_motor(slow, 24, "0111111000000"), "0000111111000");
}

TEST(CannotSee, DropOffsWhereTheGroundIsUnseenAreNoHazard) {
  // A plain floor (README, the sweep's plain walks): 24 of 30 rows of the centre unknown, and
  // 3 rows (10 %) of "drop-off" islands, the low mismatches of the floor that is not seen.
  ObstacleMap m = centre_map(24, 0);
  m.labels(cv::Rect(30, kH / 2 + 24, 30, 3)).setTo(static_cast<int>(Label::kDropOff));
  const FeedbackConfig c = immediate();
  std::array<RegionCounts, 3> counts;
  count_regions(c, m, counts);
  EXPECT_EQ(counts[1].dropoff, 90);
  EXPECT_EQ(counts[1].reference_dropoff, 90);
  EXPECT_EQ(counts[1].hazard, 0) << "a band that cannot see its ground has no drop-off hazard";
  EXPECT_FALSE(band_visibility(counts[1], c.unknown_fraction).near);
  Feedback fb(c);
  Decision d;
  for (int f = 0; f < 6; ++f) d = fb.update(m, 50.0 * f);
  EXPECT_FALSE(d.motors[1]);
  EXPECT_TRUE(d.cannot_see[1]) << "the region gives the cue instead";
  // Obstacles there still alarm (something stands in front of the unseen ground).
  ObstacleMap standing = centre_map(24, 3);
  count_regions(c, standing, counts);
  EXPECT_EQ(counts[1].hazard, 90);
  Feedback fb2(c);
  for (int f = 0; f < 6; ++f) d = fb2.update(standing, 50.0 * f);
  EXPECT_TRUE(d.motors[1]);
  // Where the ground is seen (12 rows unknown: 40 %) the same drop-offs are hazards.
  ObstacleMap seen = centre_map(12, 0);
  seen.labels(cv::Rect(30, kH / 2 + 12, 30, 3)).setTo(static_cast<int>(Label::kDropOff));
  count_regions(c, seen, counts);
  EXPECT_EQ(counts[1].hazard, 90);
  EXPECT_TRUE(band_visibility(counts[1], c.unknown_fraction).near);
  Feedback fb3(c);
  for (int f = 0; f < 6; ++f) d = fb3.update(seen, 50.0 * f);
  EXPECT_TRUE(d.motors[1]);
}

TEST(CannotSee, EachDistanceBandJudgesItsOwnDropOffs) {
  // Full-height regions (the far region on): rows 0-29 the far band, 30-59 the near band.
  FeedbackConfig c = immediate();
  for (Region& r : c.regions) r.y0 = 0.0;
  ObstacleMap m = ground_map();
  m.labels.rowRange(0, kH / 2).setTo(static_cast<int>(Label::kGround));
  m.region_top = 0;
  // The far band a plain floor with drop-off islands, the near band seen with a drop-off edge.
  m.labels(cv::Rect(30, 0, 30, 24)).setTo(static_cast<int>(Label::kUnknown));
  m.labels(cv::Rect(30, 24, 30, 3)).setTo(static_cast<int>(Label::kDropOff));
  m.labels(cv::Rect(30, 50, 30, 2)).setTo(static_cast<int>(Label::kDropOff));
  std::array<RegionCounts, 3> counts;
  count_regions(c, m, counts);
  const BandVisibility seen = band_visibility(counts[1], c.unknown_fraction);
  EXPECT_TRUE(seen.near);
  EXPECT_FALSE(seen.far);
  EXPECT_NEAR(counts[1].far_unknown_fraction(), 0.8, 1e-12);
  EXPECT_EQ(counts[1].dropoff, 150);
  EXPECT_EQ(counts[1].reference_hazard, 60);
  EXPECT_EQ(counts[1].far_hazard(), 0);
  // The centre distance takes the same pixels: the far band's drop-offs are not among them.
  m.depth_m = cv::Mat(kH, kW, CV_32FC1, cv::Scalar(2.0f));
  m.camera.focal_px = 80;
  m.camera.cx = kW / 2.0;
  m.camera.cy = kH / 2.0;
  std::vector<float> out;
  ASSERT_TRUE(centre_hazard_distances(c, m, out, CentreBand::kWhole, seen));
  EXPECT_EQ(out.size(), 60u);
  ASSERT_TRUE(centre_hazard_distances(c, m, out, CentreBand::kWhole));
  EXPECT_EQ(out.size(), 150u) << "without the visibility every drop-off pixel counts";
}

TEST(CannotSee, GroundNotVisibleIsSpokenOnceWhenTheCueStarts) {
  FeedbackConfig c;
  c.cannot_see_on_frames = 2;
  c.cannot_see_off_frames = 2;
  c.cannot_see_rearm_ms = 1000;
  CannotSeeCue cue(c);
  int spoken = 0;
  std::string when;
  double t = 0;
  const auto run = [&](int frames, bool blind) {
    for (int f = 0; f < frames; ++f, t += 50) {
      Decision d;
      cue.update(counts_with_unknown({blind ? 90 : 0, 0, 0}), t, d);
      if (d.speech) {
        EXPECT_EQ(*d.speech, "Ground not visible");
        EXPECT_EQ(d.speech_kind, SpeechKind::kCannotSee);
        EXPECT_TRUE(d.cannot_see[0]) << "spoken only while the cue is on";
        ++spoken;
        when += std::to_string(static_cast<int>(t)) + " ";
      }
    }
  };
  run(100, true);  // 5 s under the cue: spoken once, at its start (the second frame, 50 ms)
  EXPECT_EQ(spoken, 1);
  EXPECT_EQ(when, "50 ");
  run(10, false);  // off for 400 ms (on until the second clear frame): less than the rearm time
  run(20, true);
  EXPECT_EQ(spoken, 1) << "not again after a short gap";
  run(30, false);  // off for 1.4 s: rearmed
  run(5, true);
  EXPECT_EQ(spoken, 2) << when;
  cue.reset();
  run(3, true);
  EXPECT_EQ(spoken, 3) << "a reset starts afresh";
}

TEST(CannotSee, NeverSpokenInAFrameThatSpeaksADistance) {
  CannotSeeCue cue(immediate());
  Decision d;
  d.motors = {false, true, false};
  d.speech = "Obstacle, 2 metres";
  d.speech_kind = SpeechKind::kDistance;
  cue.update(counts_with_unknown({90, 0, 0}), 0, d);
  EXPECT_TRUE(d.cannot_see[0]);
  EXPECT_EQ(*d.speech, "Obstacle, 2 metres") << "the distance message is kept";
  EXPECT_EQ(d.speech_kind, SpeechKind::kDistance);
  Decision next;  // no distance message this frame: the owed phrase now
  cue.update(counts_with_unknown({90, 0, 0}), 50, next);
  ASSERT_TRUE(next.speech.has_value());
  EXPECT_EQ(*next.speech, "Ground not visible");
  EXPECT_EQ(next.speech_kind, SpeechKind::kCannotSee);
  Decision later;
  cue.update(counts_with_unknown({90, 0, 0}), 100, later);
  EXPECT_FALSE(later.speech.has_value());
}

TEST(CannotSee, FeedbackSpeaksThePhraseOnceThroughUpdate) {
  FeedbackConfig c;
  c.cannot_see_phrase = "Suelo no visible";
  Feedback fb(c);
  ObstacleMap blind = ground_map();
  for (int r = 0; r < 3; ++r) unknown_rows(blind, r, 30);
  int spoken = 0;
  for (int f = 0; f < 60; ++f) {
    const Decision d = fb.update(blind, 50.0 * f);
    EXPECT_EQ(d.motor_bits(), 0) << "an unseen floor is never an obstacle alarm";
    if (f >= 2) {
      EXPECT_EQ(d.cannot_see_bits(), 7) << f;
    }
    if (d.speech) {
      EXPECT_EQ(*d.speech, "Suelo no visible");
      EXPECT_EQ(f, 2);
      ++spoken;
    }
  }
  EXPECT_EQ(spoken, 1);
}

TEST(CannotSee, ConfigKeysAndRanges) {
  FeedbackConfig c;
  EXPECT_EQ(c.cannot_see_phrase, "Ground not visible");
  EXPECT_EQ(c.set("unknown_fraction", "0.7"), "");
  EXPECT_DOUBLE_EQ(c.unknown_fraction, 0.7);
  EXPECT_EQ(c.set("cannot_see_on_frames", "4"), "");
  EXPECT_EQ(c.cannot_see_on_frames, 4);
  EXPECT_EQ(c.set("cannot_see_off_frames", "6"), "");
  EXPECT_EQ(c.cannot_see_off_frames, 6);
  EXPECT_EQ(c.cannot_see_alarm_on_frames, 3);
  EXPECT_EQ(c.set("cannot_see_alarm_on_frames", "5"), "");
  EXPECT_EQ(c.cannot_see_alarm_on_frames, 5);
  EXPECT_EQ(c.set("speech.cannot_see", "Boden nicht sichtbar"), "");
  EXPECT_EQ(c.cannot_see_phrase, "Boden nicht sichtbar");
  EXPECT_EQ(c.set("speech.cannot_see_rearm_ms", "20000"), "");
  EXPECT_DOUBLE_EQ(c.cannot_see_rearm_ms, 20000.0);
  EXPECT_EQ(c.validate(), "");
  EXPECT_NE(c.set("cannot_see_on_frames", "x").find("expected an integer"), std::string::npos);
  c.unknown_fraction = 0;
  EXPECT_NE(c.validate().find("unknown_fraction must be in (0, 1]"), std::string::npos);
  c = {};
  c.cannot_see_off_frames = 0;
  EXPECT_NE(c.validate().find("cannot_see_off_frames must be in 1..100"), std::string::npos);
  c = {};
  c.cannot_see_alarm_on_frames = 0;
  EXPECT_NE(c.validate().find("cannot_see_alarm_on_frames must be in 1..100"), std::string::npos);
  c = {};
  c.cannot_see_rearm_ms = 50;
  EXPECT_NE(c.validate().find("speech.cannot_see_rearm_ms"), std::string::npos);
  c = {};
  c.cannot_see_phrase.clear();
  EXPECT_EQ(c.validate(), "speech.cannot_see must not be empty");
}

}  // namespace
}  // namespace glasses::feedback

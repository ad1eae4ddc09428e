// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cmath>

#include "glasses/feedback/feedback.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::feedback {
namespace {

using ground::Label;
using ground::ObstacleMap;

constexpr int kW = 90;
constexpr int kH = 60;

/// A 90x60 map: upper half outside, lower half ground at 3 m.
ObstacleMap ground_map() {
  ObstacleMap m;
  m.labels = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(static_cast<int>(Label::kGround)));
  m.labels.rowRange(0, kH / 2).setTo(static_cast<int>(Label::kOutside));
  m.depth_m = cv::Mat(kH, kW, CV_32FC1, cv::Scalar(3.0f));
  m.region_top = kH / 2;
  return m;
}

void paint(ObstacleMap& m, cv::Rect r, Label l, float depth) {
  m.labels(r).setTo(static_cast<int>(l));
  m.depth_m(r).setTo(depth);
}

FeedbackConfig no_persistence() {
  FeedbackConfig c;
  c.on_frames = 1;
  c.off_frames = 1;
  c.hazard_confirm_hits = 1;  // maps with a camera: a hazard is confirmed when first seen
  return c;
}

TEST(Regions, DefaultRegionsTileTheLowerHalfExactly) {
  FeedbackConfig c;
  ObstacleMap m = ground_map();
  std::array<RegionCounts, 3> counts;
  count_regions(c, m, counts);
  // 30 columns x 30 rows each, no pixel shared or missed.
  for (const RegionCounts& r : counts) {
    EXPECT_EQ(r.analysed, 30 * 30);
    EXPECT_EQ(r.hazard, 0);
  }
}

TEST(Regions, EachMotorFollowsItsRegion) {
  Feedback fb(no_persistence());
  ObstacleMap m = ground_map();
  paint(m, {0, 40, 10, 10}, Label::kObstacle, 2.0f);  // left: 100 / 900 = 11 %
  Decision d = fb.update(m, 0);
  EXPECT_EQ(d.motors, (std::array<bool, 3>{true, false, false}));
  EXPECT_NEAR(d.fraction[0], 100.0 / 900.0, 1e-12);
  EXPECT_EQ(d.motor_bits(), 1);
  paint(m, {60, 40, 10, 10}, Label::kObstacle, 2.0f);  // right too
  d = fb.update(m, 50);
  EXPECT_EQ(d.motors, (std::array<bool, 3>{true, false, true}));
  EXPECT_EQ(d.motor_bits(), 5);
  EXPECT_FALSE(d.center_distance_m.has_value());
}

TEST(Regions, ThresholdIsStrictFractionOfAnalysedPixels) {
  FeedbackConfig c = no_persistence();
  c.alarm_fraction = 0.1;
  Feedback fb(c);
  ObstacleMap m = ground_map();
  paint(m, {30, 30, 10, 9}, Label::kObstacle, 2.0f);  // exactly 90 / 900 = 10 %: not above
  EXPECT_FALSE(fb.update(m, 0).motors[kCentre]);
  paint(m, {30, 39, 1, 1}, Label::kObstacle, 2.0f);  // 91 / 900
  EXPECT_TRUE(fb.update(m, 50).motors[kCentre]);
  // Outside pixels are not analysed: the same obstacle in a region half outside counts double.
  ObstacleMap half = ground_map();
  half.labels.rowRange(30, 45).setTo(static_cast<int>(Label::kOutside));
  paint(half, {30, 50, 10, 5}, Label::kObstacle, 2.0f);  // 50 / 450 = 11 %
  std::array<RegionCounts, 3> counts;
  count_regions(c, half, counts);
  EXPECT_EQ(counts[kCentre].analysed, 450);
  EXPECT_NEAR(counts[kCentre].fraction(), 50.0 / 450.0, 1e-12);
}

/// A 90x60 map analysed over its full height (the ground stage's far region on): ground at 3 m.
ObstacleMap full_height_map() {
  ObstacleMap m = ground_map();
  m.labels.setTo(static_cast<int>(Label::kGround));
  m.region_top = 0;
  return m;
}

FeedbackConfig full_height_regions() {
  FeedbackConfig c = no_persistence();
  c.regions = {
      {{0.0, 0.0, 1.0 / 3.0, 1.0}, {1.0 / 3.0, 0.0, 2.0 / 3.0, 1.0}, {2.0 / 3.0, 0.0, 1.0, 1.0}}};
  return c;
}

TEST(Regions, AlarmFractionIsJudgedPerDistanceBandWhateverTheRegionsHeight) {
  // A low box near the wearer: 60 hazard pixels, 60 / 900 of the centre region's lower half.
  const cv::Rect low_box{40, 50, 10, 6};
  // Lower-half regions (the default): one band, as before, hazard / analysed pixels.
  FeedbackConfig lower = no_persistence();
  ObstacleMap m = full_height_map();
  paint(m, low_box, Label::kObstacle, 2.0f);
  std::array<RegionCounts, 3> counts;
  count_regions(lower, m, counts);
  EXPECT_EQ(counts[kCentre].analysed, 900);
  EXPECT_EQ(counts[kCentre].reference, 900);
  EXPECT_EQ(counts[kCentre].far_analysed(), 0);
  EXPECT_NEAR(counts[kCentre].fraction(), 60.0 / 900.0, 1e-12);
  EXPECT_TRUE(Feedback(lower).update(m, 0).motors[kCentre]);
  // Full-height regions (far region on): the near band is judged on its own pixels, so the same
  // box still alarms (60 / 1800 = 3.3 % of the whole region would not).
  const FeedbackConfig full = full_height_regions();
  count_regions(full, m, counts);
  EXPECT_EQ(counts[kCentre].analysed, 1800);
  EXPECT_EQ(counts[kCentre].reference, 900);
  EXPECT_EQ(counts[kCentre].far_analysed(), 900);
  EXPECT_EQ(counts[kCentre].hazard, 60);
  EXPECT_EQ(counts[kCentre].reference_hazard, 60);
  EXPECT_NEAR(counts[kCentre].fraction(), 60.0 / 900.0, 1e-12);
  Decision d = Feedback(full).update(m, 0);
  EXPECT_TRUE(d.motors[kCentre]);
  EXPECT_NEAR(d.fraction[kCentre], 60.0 / 900.0, 1e-12);
  EXPECT_NEAR(d.far_fraction[kCentre], 0.0, 1e-12);
  // The far band against its own pixels: 50 of 900 far pixels alarm, 40 do not.
  ObstacleMap far = full_height_map();
  paint(far, {40, 5, 10, 4}, Label::kObstacle, 6.0f);
  EXPECT_FALSE(Feedback(full).update(far, 0).motors[kCentre]);
  paint(far, {40, 9, 10, 1}, Label::kObstacle, 6.0f);
  d = Feedback(full).update(far, 0);
  EXPECT_TRUE(d.motors[kCentre]);
  EXPECT_NEAR(d.far_fraction[kCentre], 50.0 / 900.0, 1e-12);
  // The bands do not add up: 40 near and 40 far pixels (4.4 % of each band) do not alarm, though
  // 80 of the near band's 900 would be 8.9 % (the rule of session 9: 22 false turn-ons).
  ObstacleMap both = full_height_map();
  paint(both, {40, 5, 10, 4}, Label::kObstacle, 6.0f);
  paint(both, {40, 50, 10, 4}, Label::kObstacle, 2.0f);
  EXPECT_FALSE(Feedback(full).update(both, 0).motors[kCentre]);
  // The far band has its own threshold, alarm_fraction_far.
  FeedbackConfig far_low = full;
  EXPECT_EQ(far_low.set("alarm_fraction_far", "0.04"), "");
  EXPECT_TRUE(Feedback(far_low).update(both, 0).motors[kCentre]);
  EXPECT_EQ(far_low.set("alarm_fraction_far", "1"), "");
  EXPECT_NE(far_low.validate().find("alarm_fraction_far must be in [0, 1)"), std::string::npos);
  // The bands are of analysed pixels: outside rows below the reference top shrink the near band.
  ObstacleMap tilted = full_height_map();
  tilted.labels.rowRange(30, 45).setTo(static_cast<int>(Label::kOutside));
  count_regions(full, tilted, counts);
  EXPECT_EQ(counts[kCentre].reference, 450);
  // A region entirely above the reference top is one band.
  FeedbackConfig upper = no_persistence();
  upper.regions[kCentre] = {1.0 / 3.0, 0.0, 2.0 / 3.0, 0.5};
  count_regions(upper, m, counts);
  EXPECT_EQ(counts[kCentre].reference, 900);
  EXPECT_EQ(counts[kCentre].far_analysed(), 0);
  // The band edge is a key; alarm_reference_top 0 makes the whole region one band.
  FeedbackConfig whole = full;
  EXPECT_EQ(whole.set("alarm_reference_top", "0"), "");
  EXPECT_FALSE(Feedback(whole).update(m, 0).motors[kCentre]);
  EXPECT_EQ(whole.set("alarm_reference_top", "1"), "");
  EXPECT_NE(whole.validate().find("alarm_reference_top must be in [0, 1)"), std::string::npos);
}

TEST(Regions, CannotSeeIsJudgedOnTheNearBand) {
  // A plain floor near the wearer (all kUnknown) with a trusted wall in the far rows: the ground
  // the wearer walks on cannot be seen, whatever the far band shows.
  const FeedbackConfig full = full_height_regions();
  ObstacleMap m = full_height_map();
  m.labels.rowRange(30, 60).setTo(static_cast<int>(Label::kUnknown));
  std::array<RegionCounts, 3> counts;
  count_regions(full, m, counts);
  EXPECT_NEAR(counts[kCentre].unknown_fraction(), 1.0, 1e-12);
  // A region with no near band: its own share.
  FeedbackConfig upper = no_persistence();
  upper.regions[kCentre] = {1.0 / 3.0, 0.0, 2.0 / 3.0, 0.5};
  count_regions(upper, m, counts);
  EXPECT_NEAR(counts[kCentre].unknown_fraction(), 0.0, 1e-12);
}

TEST(Regions, DropOffCountsUnlessDisabled) {
  FeedbackConfig c = no_persistence();
  ObstacleMap m = ground_map();
  paint(m, {30, 50, 30, 10}, Label::kDropOff, 4.0f);
  EXPECT_TRUE(Feedback(c).update(m, 0).motors[kCentre]);
  c.dropoff_is_obstacle = false;
  EXPECT_FALSE(Feedback(c).update(m, 0).motors[kCentre]);
  // kUnknown never counts as a hazard, but is analysed.
  ObstacleMap u = ground_map();
  paint(u, {30, 30, 30, 30}, Label::kUnknown, 0.0f);
  std::array<RegionCounts, 3> counts;
  count_regions(c, u, counts);
  EXPECT_EQ(counts[kCentre].hazard, 0);
  EXPECT_EQ(counts[kCentre].analysed, 900);
}

TEST(Regions, ConfigurableRegionsMayOverlap) {
  FeedbackConfig c = no_persistence();
  ASSERT_EQ(c.set("region.centre", "0.25,0.75,0.75,1"), "");
  ObstacleMap m = ground_map();
  paint(m, {25, 45, 10, 15}, Label::kObstacle, 2.0f);  // rows 45..59 -> inside 0.75*60 = 45..59
  std::array<RegionCounts, 3> counts;
  count_regions(c, m, counts);
  // Centre: columns floor(22.5)=22..floor(67.5)=67 -> 45 columns, rows 45..59 -> 15 rows.
  EXPECT_EQ(counts[kCentre].analysed, 45 * 15);
  EXPECT_EQ(counts[kCentre].hazard, 150);
  EXPECT_EQ(counts[kLeft].hazard, 5 * 15);  // columns 25..29 also in the left region
}

TEST(CentreDistance, LowQuantileOfCentreHazardPixelsWithDepth) {
  FeedbackConfig c = no_persistence();
  c.distance_min_pixels = 20;
  Feedback fb(c);
  ObstacleMap m = ground_map();
  // A level camera with a long lens: the horizontal distance is the depth to within 0.02 %.
  m.camera.focal_px = 1000;
  m.camera.cx = 45;
  m.camera.cy = 45;
  m.camera.tilt_rad = 0;
  paint(m, {30, 40, 10, 10}, Label::kObstacle, 2.0f);
  paint(m, {40, 40, 10, 10}, Label::kObstacle, 4.0f);
  paint(m, {50, 40, 10, 10}, Label::kObstacle, 0.0f);  // no depth: not counted
  paint(m, {0, 40, 10, 10}, Label::kObstacle, 1.0f);   // left region: not the centre
  Decision d = fb.update(m, 0);
  ASSERT_TRUE(d.center_distance_m.has_value());
  EXPECT_NEAR(*d.center_distance_m, 2.0, 1e-3);  // the 5th percentile, not the mean (3 m)
  ASSERT_TRUE(d.center_distance_frame_m.has_value());
  EXPECT_NEAR(*d.center_distance_frame_m, 2.0, 1e-3);
  // Too few pixels with depth: no distance.
  ObstacleMap few = ground_map();
  few.camera = m.camera;
  paint(few, {30, 35, 30, 25}, Label::kObstacle, 0.0f);  // 6 x 5 cm at 2 m: a hazard
  paint(few, {30, 40, 19, 1}, Label::kObstacle, 2.0f);
  d = fb.update(few, 50);
  EXPECT_TRUE(d.motors[kCentre]);
  EXPECT_FALSE(d.center_distance_m.has_value());
  // No depth image at all (and no camera height to place it on the ground): the hazard fraction
  // rule, so motors still work.
  few.depth_m.release();
  d = fb.update(few, 100);
  EXPECT_TRUE(d.motors[kCentre]);
  EXPECT_FALSE(d.center_distance_m.has_value());
}

TEST(Persistence, OnAfterNAlarmFramesOffAfterMClearFrames) {
  Persistence p(3, 2);
  const bool in[] = {1, 1, 0, 1, 1, 1, 1, 0, 1, 0, 0, 0};
  const bool want[] = {0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 0, 0};
  for (std::size_t i = 0; i < std::size(in); ++i) {
    EXPECT_EQ(p.update(in[i]), want[i]) << "frame " << i;
  }
}

TEST(Persistence, OnTwoOffFourSuppressesSingleFrameBlips) {
  FeedbackConfig c;  // maps without camera: the fraction rule and persistence alone
  c.on_frames = 2;
  c.off_frames = 4;
  Feedback fb(c);
  ObstacleMap clear = ground_map();
  ObstacleMap blocked = ground_map();
  paint(blocked, {30, 30, 30, 30}, Label::kObstacle, 2.0f);
  EXPECT_FALSE(fb.update(blocked, 0).motors[kCentre]) << "one frame is a blip";
  EXPECT_FALSE(fb.update(clear, 50).motors[kCentre]);
  EXPECT_FALSE(fb.update(blocked, 100).motors[kCentre]);
  EXPECT_TRUE(fb.update(blocked, 150).motors[kCentre]);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(fb.update(clear, 200 + 50 * k).motors[kCentre]);
  EXPECT_FALSE(fb.update(clear, 400).motors[kCentre]);
}

TEST(Feedback, RejectsBadMapsAndConfigs) {
  Feedback fb(FeedbackConfig{});
  ObstacleMap m = ground_map();
  m.depth_m = cv::Mat(10, 10, CV_32FC1, cv::Scalar(1.0f));
  EXPECT_THROW(fb.update(m, 0), Error);
  m.labels = cv::Mat(kH, kW, CV_16UC1, cv::Scalar(0));
  EXPECT_THROW(fb.update(m, 0), Error);
  FeedbackConfig bad;
  bad.alarm_fraction = 1.5;
  EXPECT_NE(bad.validate().find("alarm_fraction"), std::string::npos);
  EXPECT_THROW(Feedback{bad}, Error);
}

TEST(FeedbackConfig, ValidateNamesKeyAndRange) {
  FeedbackConfig c;
  EXPECT_EQ(c.validate(), "");
  EXPECT_EQ(c.set("region.left", "0.5,0.5,0.2,1"), "");
  EXPECT_NE(c.validate().find("region.left"), std::string::npos);
  c = {};
  EXPECT_EQ(c.set("on_frames", "0"), "");
  EXPECT_NE(c.validate().find("on_frames must be in 1..100"), std::string::npos);
  c = {};
  EXPECT_EQ(c.set("speech.phrase", "Obstacle"), "");
  EXPECT_NE(c.validate().find("speech.phrase must contain exactly one {}"), std::string::npos);
  c = {};
  EXPECT_NE(c.set("no.such.key", "1").find("unknown feedback key"), std::string::npos);
  EXPECT_NE(c.set("on_frames", "two").find("on_frames"), std::string::npos);
  EXPECT_NE(c.set("region.right", "1,2,3").find("x0,y0,x1,y1"), std::string::npos);
  EXPECT_EQ(c.set("persistence_frames", "5"), "");
  EXPECT_EQ(c.on_frames, 5);
  EXPECT_EQ(c.off_frames, 5);
  EXPECT_EQ(c.set("dropoff_is_obstacle", "false"), "");
  EXPECT_FALSE(c.dropoff_is_obstacle);
  EXPECT_EQ(c.set("speech.camera_lost", "Telecamera persa"), "");
  EXPECT_EQ(c.camera_lost_phrase, "Telecamera persa");
  EXPECT_EQ(c.set("speech.waiting", "Attendo la telecamera"), "");
  EXPECT_EQ(c.waiting_phrase, "Attendo la telecamera");
  EXPECT_EQ(c.set("distance_percentile", "0.6"), "");
  EXPECT_NE(c.validate().find("distance_percentile must be in (0, 0.5]"), std::string::npos);
  c = {};
  EXPECT_EQ(c.set("distance_filter_frames", "16"), "");
  EXPECT_NE(c.validate().find("distance_filter_frames must be in 1..15"), std::string::npos);
  c = {};
  EXPECT_EQ(c.set("speech.camera_back", "Telecamera di nuovo"), "");
  EXPECT_EQ(c.camera_back_phrase, "Telecamera di nuovo");
  for (std::string_view k : FeedbackConfig::keys()) {
    EXPECT_EQ(c.set(k, "x").find("unknown feedback key"), std::string::npos) << k;
  }
}

}  // namespace
}  // namespace glasses::feedback

// SPDX-License-Identifier: Apache-2.0
// Hazards in metres and over time: the size rule (thin poles pass, speckles do not) and the
// tracker (a blob that jumps faster than a walker never confirms, a steady or walking one does).
#include <gtest/gtest.h>

#include <cmath>

#include "glasses/feedback/feedback.hpp"
#include "glasses/feedback/hazards.hpp"

namespace glasses::feedback {
namespace {

using ground::Label;
using ground::ObstacleMap;

constexpr int kW = 320;
constexpr int kH = 240;
constexpr double kFrameMs = 50.0;

/// The shipped 320x240 rig: f 246.8 px, baseline 0.06 m, 45 degrees down, 1.6 m high.
ground::CameraGeometry rig() {
  ground::CameraGeometry g;
  g.focal_px = 246.81;
  g.cx = 159.5;
  g.cy = 119.5;
  g.baseline_m = 0.0602;
  g.height_m = 1.6;
  g.tilt_rad = 45.0 * M_PI / 180.0;
  g.width = kW;
  g.height = kH;
  return g;
}

ObstacleMap ground_map() {
  ObstacleMap m;
  m.labels = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(static_cast<int>(Label::kGround)));
  m.labels.rowRange(0, kH / 2).setTo(static_cast<int>(Label::kOutside));
  m.depth_m = cv::Mat(kH, kW, CV_32FC1, cv::Scalar(2.0f));
  m.region_top = kH / 2;
  m.camera = rig();
  return m;
}

void paint(ObstacleMap& m, cv::Rect r, Label l, float depth) {
  m.labels(r).setTo(static_cast<int>(l));
  m.depth_m(r).setTo(depth);
}

/// Columns that an object `width_m` wide spans at depth z.
int columns(double width_m, double z) {
  return static_cast<int>(std::lround(width_m * rig().focal_px / z));
}

TEST(HazardSize, ThinPolePassesTheSizeRule) {
  // A 5 cm pole at 2 m depth: 6 columns, 60 rows.
  ObstacleMap m = ground_map();
  paint(m, {150, 160, columns(0.05, 2.0), 60}, Label::kObstacle, 2.0f);
  HazardFinder finder;
  ASSERT_TRUE(finder.find(FeedbackConfig{}, m));
  ASSERT_EQ(finder.blobs().size(), 1u);
  const HazardBlob& b = finder.blobs()[0];
  EXPECT_NEAR(b.width_m, 0.0486, 0.002);
  EXPECT_GE(b.width_m, FeedbackConfig{}.hazard_min_width_m);
  EXPECT_EQ(b.pixels, 6 * 60);
  EXPECT_GT(b.region_pixels[kCentre], 0);
  // 2 m deep, its centroid row 189.5: 1.41 - 0.40 = about 1.0 m ahead.
  EXPECT_NEAR(b.forward_m,
              2.0 * (std::cos(rig().tilt_rad) -
                     (189.5 - rig().cy) / rig().focal_px * std::sin(rig().tilt_rad)),
              1e-3);
}

TEST(HazardSize, SpecklesAndNarrowBlobsAreNotHazards) {
  ObstacleMap m = ground_map();
  paint(m, {40, 150, 2, 1}, Label::kObstacle, 2.0f);    // a 2-pixel speckle
  paint(m, {200, 200, 3, 3}, Label::kObstacle, 1.0f);   // 9 pixels, 1.2 cm at 1 m
  paint(m, {100, 130, 3, 40}, Label::kObstacle, 2.0f);  // 2.4 cm wide at 2 m: thinner than 4 cm
  HazardFinder finder;
  ASSERT_TRUE(finder.find(FeedbackConfig{}, m));
  EXPECT_EQ(finder.components(), 3);
  EXPECT_TRUE(finder.blobs().empty());
  // The size rule is what rejects them: with no minimum all three are kept.
  FeedbackConfig loose;
  loose.hazard_min_pixels = 1;
  loose.hazard_min_width_m = 0;
  loose.hazard_min_extent_m = 0;
  ASSERT_TRUE(finder.find(loose, m));
  EXPECT_EQ(finder.blobs().size(), 3u);
}

TEST(HazardSize, ComponentsAreEightConnectedAndOneClassEach) {
  ObstacleMap m = ground_map();
  paint(m, {100, 150, 10, 10}, Label::kObstacle, 2.0f);
  paint(m, {110, 160, 10, 10}, Label::kObstacle, 2.0f);  // touches diagonally: same component
  paint(m, {200, 150, 10, 10}, Label::kObstacle, 2.0f);
  paint(m, {210, 150, 10, 10}, Label::kDropOff, 3.0f);  // adjacent but another class
  HazardFinder finder;
  ASSERT_TRUE(finder.find(FeedbackConfig{}, m));
  EXPECT_EQ(finder.components(), 3);
  int dropoffs = 0;
  for (const HazardBlob& b : finder.blobs()) dropoffs += b.dropoff ? 1 : 0;
  EXPECT_EQ(dropoffs, 1);
  // Without drop-offs as hazards the drop-off component is not found.
  FeedbackConfig c;
  c.dropoff_is_obstacle = false;
  ASSERT_TRUE(finder.find(c, m));
  EXPECT_EQ(finder.components(), 2);
}

TEST(HazardSize, ComponentWithoutDepthStandsOnTheGround) {
  ObstacleMap m = ground_map();
  paint(m, {120, 180, 80, 60}, Label::kObstacle, 0.0f);  // an invalid near-field area
  HazardFinder finder;
  ASSERT_TRUE(finder.find(FeedbackConfig{}, m));
  ASSERT_EQ(finder.blobs().size(), 1u);
  // Ground depth at its lowest row 239: 1.6 / (sin 45 + (239 - 119.5) / f cos 45).
  const ground::CameraGeometry g = rig();
  const double z =
      g.height_m / (std::sin(g.tilt_rad) + (239 - g.cy) / g.focal_px * std::cos(g.tilt_rad));
  EXPECT_NEAR(finder.blobs()[0].depth_m, z, 1e-9);
  // No camera: nothing can be measured in metres.
  m.camera.focal_px = 0;
  EXPECT_FALSE(finder.find(FeedbackConfig{}, m));
}

/// One tracker frame with one blob of 10x10 pixels at column u, depth z.
std::array<bool, 3> track_frame(HazardFinder& finder, HazardTracker& tracker,
                                const FeedbackConfig& c, int u, float z, double t_ms) {
  ObstacleMap m = ground_map();
  paint(m, {u, 170, 10, 10}, Label::kObstacle, z);
  finder.find(c, m);
  tracker.update(finder.blobs(), t_ms, m.camera);
  return tracker.region_alarms();
}

bool any(const std::array<bool, 3>& a) {
  return a[0] || a[1] || a[2];
}

TEST(HazardTracker, SteadyBlobConfirmsOnTheThirdFrame) {
  const FeedbackConfig c;  // 3 of 5
  HazardFinder finder;
  HazardTracker tracker(c);
  EXPECT_FALSE(any(track_frame(finder, tracker, c, 150, 1.0f, 0)));
  EXPECT_FALSE(any(track_frame(finder, tracker, c, 150, 1.0f, kFrameMs)));
  const std::array<bool, 3> on = track_frame(finder, tracker, c, 150, 1.0f, 2 * kFrameMs);
  EXPECT_EQ(on, (std::array<bool, 3>{false, true, false}));
  // Two missed frames are bridged (3 of the last 5 still seen), the third is not.
  HazardFinder empty_finder;
  ObstacleMap clear = ground_map();
  for (int k = 3; k < 6; ++k) {
    empty_finder.find(c, clear);
    tracker.update(empty_finder.blobs(), k * kFrameMs, clear.camera);
    EXPECT_EQ(any(tracker.region_alarms()), k < 5) << "frame " << k;
  }
}

TEST(HazardTracker, BlobJumpingFasterThanAWalkerNeverConfirms) {
  // One blob per frame, jumping between three places 130 px (0.53 m at 1 m) apart: each place is
  // seen again after 3 frames, so no track gets 3 hits in 5 frames.
  const int places[3] = {20, 150, 280};
  const FeedbackConfig c;
  HazardFinder finder;
  HazardTracker tracker(c);
  for (int k = 0; k < 60; ++k) {
    EXPECT_FALSE(any(track_frame(finder, tracker, c, places[k % 3], 1.0f, k * kFrameMs)))
        << "frame " << k;
  }
  // The gate is what rejects it: a gate of 20 m/s joins the jumps into one track.
  FeedbackConfig fast;
  fast.hazard_max_speed_mps = 20.0;
  HazardTracker loose(fast);
  bool confirmed = false;
  for (int k = 0; k < 10; ++k)
    confirmed =
        any(track_frame(finder, loose, fast, places[k % 3], 1.0f, k * kFrameMs)) || confirmed;
  EXPECT_TRUE(confirmed);
}

TEST(HazardTracker, HazardMovingAtWalkingSpeedConfirms) {
  // A person crossing at 1.5 m/s, 1 m deep: 0.075 m = 18.5 px per frame.
  const FeedbackConfig c;
  HazardFinder finder;
  HazardTracker tracker(c);
  int on = 0;
  for (int k = 0; k < 12; ++k) {
    const int u = 40 + static_cast<int>(std::lround(k * 0.075 * rig().focal_px));
    on += any(track_frame(finder, tracker, c, u, 1.0f, k * kFrameMs)) ? 1 : 0;
  }
  EXPECT_EQ(on, 10) << "confirmed from the third frame on";
}

TEST(HazardFeedback, BoxOfTenCentimetresTurnsTheMotorOnSpecklesDoNot) {
  FeedbackConfig c;
  c.hazard_rule = "metric";  // the default is the fraction rule (docs/feedback.md, "Hazards")
  c.on_frames = 1;
  Feedback fb(c);
  // A 0.10 m box 2 m ahead of the camera's axis: 12 x 8 px at 2.0 m, every frame.
  ObstacleMap box = ground_map();
  paint(box, {154, 150, columns(0.10, 2.0), 8}, Label::kObstacle, 2.0f);
  // A floor of 2-pixel speckles that change every frame.
  std::array<bool, 3> motors{};
  for (int k = 0; k < 6; ++k) motors = fb.update(box, k * kFrameMs).motors;
  EXPECT_EQ(motors, (std::array<bool, 3>{false, true, false}));
  Feedback quiet(c);
  for (int k = 0; k < 40; ++k) {
    ObstacleMap m = ground_map();
    for (int s = 0; s < 200; ++s)
      paint(m, {(s * 37 + k * 11) % (kW - 2), 120 + (s * 53 + k * 7) % (kH / 2), 2, 1},
            Label::kObstacle, 1.5f);
    const Decision d = quiet.update(m, k * kFrameMs);
    ASSERT_FALSE(d.motors[0] || d.motors[1] || d.motors[2]) << "frame " << k;
    ASSERT_GT(d.fraction[kCentre], 0.0);
  }
}

TEST(HazardFeedback, DropOffAlarmsUnlessDisabled) {
  ObstacleMap m = ground_map();
  paint(m, {110, 200, 100, 30}, Label::kDropOff, 2.5f);
  FeedbackConfig c;
  Feedback fb(c);
  bool on = false;
  for (int k = 0; k < 4; ++k) on = fb.update(m, k * kFrameMs).motors[kCentre];
  EXPECT_TRUE(on);
  c.dropoff_is_obstacle = false;
  Feedback off(c);
  for (int k = 0; k < 4; ++k) on = off.update(m, k * kFrameMs).motors[kCentre];
  EXPECT_FALSE(on);
}

}  // namespace
}  // namespace glasses::feedback

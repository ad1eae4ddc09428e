// SPDX-License-Identifier: Apache-2.0
// The centre distance (docs/feedback.md, "Centre distance"): horizontal distance from the wearer's
// feet to the nearest hazard of the centre region on synthetic maps of the 45-degree rig, robust to
// stray pixels, filtered over frames so that noise does not repeat the message.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "glasses/feedback/feedback.hpp"

namespace glasses::feedback {
namespace {

using ground::Label;
using ground::ObstacleMap;

constexpr double kDeg = std::numbers::pi / 180.0;

/// The simulator's default rig: 320x240, f 246.8 px, 6 cm baseline, 1.6 m high.
ground::CameraGeometry rig(double tilt_deg) {
  ground::CameraGeometry g;
  g.focal_px = 246.8;
  g.cx = 159.5;
  g.cy = 119.5;
  g.baseline_m = 0.06;
  g.height_m = 1.6;
  g.tilt_rad = tilt_deg * kDeg;
  g.width = 320;
  g.height = 240;
  return g;
}

/// Flat ground seen by the rig, rows from top_fraction down analysed, and a box face straight
/// ahead: the vertical
/// plane at horizontal distance `distance_m` along the heading, between `bottom_m` and `top_m`
/// above the ground and |lateral| <= half_width_m, labelled kObstacle with its exact depth.
/// Returns the smallest horizontal distance of a face pixel (the truth at pixel resolution).
double face_map(const ground::CameraGeometry& g, double distance_m, double bottom_m, double top_m,
                double half_width_m, ObstacleMap& m, double top_fraction = 0.5) {
  m.labels.create(g.height, g.width, CV_8UC1);
  m.depth_m.create(g.height, g.width, CV_32FC1);
  m.labels.setTo(static_cast<int>(Label::kOutside));
  m.depth_m.setTo(0.0f);
  m.region_top = static_cast<int>(top_fraction * g.height);
  m.camera = g;
  const double c = std::cos(g.tilt_rad), s = std::sin(g.tilt_rad);
  double nearest = 1e9;
  for (int v = m.region_top; v < g.height; ++v) {
    // Per unit depth along the axis: forward and down in the world, lateral.
    const double y = (v - g.cy) / g.focal_px;
    const double forward = c - y * s, down = s + y * c;
    for (int u = 0; u < g.width; ++u) {
      const double lateral = (u - g.cx) / g.focal_px;
      Label label = Label::kGround;
      double z = g.height_m / down;  // ground hit
      if (forward > 0 && distance_m / forward < z) {
        const double zf = distance_m / forward;  // the face's plane
        const double height = g.height_m - zf * down;
        if (height >= bottom_m && height <= top_m && std::abs(zf * lateral) <= half_width_m) {
          label = Label::kObstacle;
          z = zf;
          nearest = std::min(nearest, std::hypot(distance_m, zf * lateral));
        }
      }
      m.labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(label);
      m.depth_m.at<float>(v, u) = static_cast<float>(z);
    }
  }
  return nearest;
}

FeedbackConfig immediate() {
  FeedbackConfig c;
  c.on_frames = 1;
  c.off_frames = 1;
  c.hazard_rule = "metric";   // hazards in metres (the default is the fraction rule)
  c.hazard_confirm_hits = 1;  // a hazard is confirmed when first seen
  return c;
}

/// The lower half of the 45-degree rig sees the ground to 1.6 m only; the walks over several metres
/// use the 30-degree rig with the regions from a quarter of the image down (ground to 5.4 m).
constexpr double kDeepTop = 0.25;
FeedbackConfig deep() {
  FeedbackConfig c = immediate();
  for (Region& r : c.regions) r.y0 = kDeepTop;
  return c;
}

TEST(CentreDistance, HorizontalDistanceOfABoxFaceOnTheTiltedRig) {
  for (const double tilt : {45.0, 30.0}) {
    for (const double distance :
         tilt == 45.0 ? std::vector<double>{0.8, 1.0, 1.3} : std::vector<double>{1.0, 1.8, 2.4}) {
      ObstacleMap m;
      const double truth = face_map(rig(tilt), distance, 0.0, 0.5, 0.3, m);
      ASSERT_LT(truth, distance + 0.01);
      Feedback fb(immediate());
      const Decision d = fb.update(m, 0);
      ASSERT_TRUE(d.motors[kCentre]) << tilt << " deg, " << distance << " m";
      ASSERT_TRUE(d.center_distance_m.has_value());
      EXPECT_NEAR(*d.center_distance_m, distance, 0.03) << tilt << " deg";
      // Along the tilted axis (the old definition) the same face is much farther.
      std::vector<float> z;
      for (int v = m.region_top; v < m.labels.rows; ++v)
        for (int u = 0; u < m.labels.cols; ++u)
          if (m.labels.at<std::uint8_t>(v, u) == static_cast<int>(Label::kObstacle))
            z.push_back(m.depth_m.at<float>(v, u));
      ASSERT_FALSE(z.empty());
      EXPECT_GT(low_quantile(z, 0.5), distance + 0.3) << tilt << " deg";
    }
  }
}

TEST(CentreDistance, TheMapsTiltIsUsed) {
  // The same pixels read with a wrong tilt give a wrong distance: the tilt is not a constant.
  ObstacleMap m;
  face_map(rig(45), 1.2, 0.0, 0.5, 0.3, m);
  std::vector<float> out;
  ASSERT_TRUE(centre_hazard_distances(FeedbackConfig{}, m, out));
  EXPECT_NEAR(low_quantile(out, 0.05), 1.2, 0.03);
  m.camera.tilt_rad = 30 * kDeg;
  ASSERT_TRUE(centre_hazard_distances(FeedbackConfig{}, m, out));
  EXPECT_GT(std::abs(low_quantile(out, 0.05) - 1.2), 0.2);
  // No camera: no distance rather than a guess.
  m.camera.focal_px = 0;
  EXPECT_FALSE(centre_hazard_distances(FeedbackConfig{}, m, out));
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(Feedback(immediate()).update(m, 0).center_distance_m.has_value());
}

TEST(CentreDistance, DropOffIsAtItsEdgeNotAtTheLowerSurface) {
  // Flat ground that steps down by 0.30 m at `edge` metres straight ahead (|lateral| <= 1 m): the
  // pixels whose ray passes over the edge see the lower surface, labelled kDropOff with its exact
  // depth. The walker's distance to that hazard is the edge; the lower surface's nearest visible
  // point lies 19 % farther (occluded by the edge: edge (h + 0.30) / h at h = 1.6 m).
  const ground::CameraGeometry g = rig(45);
  for (const double edge : {0.9, 1.2, 1.4}) {
    ObstacleMap m;
    m.labels.create(g.height, g.width, CV_8UC1);
    m.depth_m.create(g.height, g.width, CV_32FC1);
    m.labels.setTo(static_cast<int>(Label::kOutside));
    m.depth_m.setTo(0.0f);
    m.region_top = g.height / 2;
    m.camera = g;
    const double c = std::cos(g.tilt_rad), s = std::sin(g.tilt_rad), step = 0.30;
    double lower_nearest = 1e9;
    for (int v = m.region_top; v < g.height; ++v) {
      const double y = (v - g.cy) / g.focal_px;
      const double forward = c - y * s, down = s + y * c;
      for (int u = 0; u < g.width; ++u) {
        const double lateral = (u - g.cx) / g.focal_px;
        double z = g.height_m / down;  // the ground plane's hit
        Label label = Label::kGround;
        if (z * forward > edge && std::abs(z * lateral) <= 1.0) {
          z = (g.height_m + step) / down;  // over the edge: the lower surface
          label = Label::kDropOff;
          lower_nearest = std::min(lower_nearest, std::hypot(z * forward, z * lateral));
        }
        m.labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(label);
        m.depth_m.at<float>(v, u) = static_cast<float>(z);
      }
    }
    ASSERT_GT(lower_nearest, edge * (1.6 + step) / 1.6 - 0.02);
    std::vector<float> out;
    ASSERT_TRUE(centre_hazard_distances(FeedbackConfig{}, m, out));
    ASSERT_FALSE(out.empty());
    // Within the percentile's bias over the 0.2-0.7 m deep hazard (docs/feedback.md).
    EXPECT_NEAR(low_quantile(out, 0.05), edge, 0.06) << "edge at " << edge << " m";
    EXPECT_LT(low_quantile(out, 0.05), lower_nearest - 0.1) << "edge at " << edge << " m";
    // Only the nearer crossing of the ground plane is taken: with no camera height the pixels
    // count at their own depth (the lower surface).
    m.camera.height_m = 0;
    ASSERT_TRUE(centre_hazard_distances(FeedbackConfig{}, m, out));
    EXPECT_GT(low_quantile(out, 0.05), lower_nearest - 0.01);
  }
}

TEST(CentreDistance, StrayPixelsDoNotPullThePercentile) {
  ObstacleMap m;
  face_map(rig(45), 1.1, 0.0, 0.6, 0.3, m);
  std::vector<float> clean;
  ASSERT_TRUE(centre_hazard_distances(FeedbackConfig{}, m, clean));
  const std::size_t n = clean.size();
  ASSERT_GT(n, 200u);
  // 4 % of the hazard pixels become stereo outliers far too near (0.4 m of depth), as many far
  // too far; isolated pixels spread over the region. The 5th percentile stays on the face.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> col(110, 210), row(125, 235);
  int near = 0, far = 0;
  const int outliers = static_cast<int>(n / 25);
  while (near < outliers || far < outliers) {
    const int u = col(rng), v = row(rng);
    if (m.labels.at<std::uint8_t>(v, u) == static_cast<int>(Label::kObstacle)) continue;
    const bool is_near = near < outliers;
    m.labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(Label::kObstacle);
    m.depth_m.at<float>(v, u) = is_near ? 0.4f : 9.0f;
    (is_near ? near : far) += 1;
  }
  std::vector<float> noisy;
  ASSERT_TRUE(centre_hazard_distances(FeedbackConfig{}, m, noisy));
  ASSERT_EQ(noisy.size(), n + static_cast<std::size_t>(near + far));
  const double lowest = *std::min_element(noisy.begin(), noisy.end());
  EXPECT_LT(lowest, 0.5) << "the minimum follows the outliers";
  Feedback fb(immediate());
  const Decision d = fb.update(m, 0);
  ASSERT_TRUE(d.center_distance_m.has_value());
  EXPECT_NEAR(*d.center_distance_m, 1.1, 0.03);
  // A quantile below the outliers' share follows them: the check above can fail.
  FeedbackConfig too_low = immediate();
  too_low.distance_percentile = 0.02;
  const Decision low = Feedback(too_low).update(m, 0);
  ASSERT_TRUE(low.center_distance_m.has_value());
  EXPECT_LT(*low.center_distance_m, 0.5);
  // The mean is pulled off the face.
  double sum = 0;
  for (float x : noisy) sum += x;
  EXPECT_GT(std::abs(sum / static_cast<double>(noisy.size()) - 1.1), 0.1);
}

TEST(CentreDistance, IsThatOfTheBandWhoseHazardsAlarm) {
  // The far region on (the regions from the top, the near band below alarm_reference_top): a box
  // face 2.2 m ahead is seen in the far rows only; stray hazard pixels in the near rows, too few
  // to alarm the near band, must not set its distance.
  const ground::CameraGeometry g = rig(45);
  ObstacleMap m;
  const double truth = face_map(g, 2.2, 0.0, 0.5, 0.3, m, 0.0);
  FeedbackConfig c;  // the fraction rule, the 5 % alarm fraction per band
  c.on_frames = 1;
  c.off_frames = 1;
  for (Region& r : c.regions) r.y0 = 0.0;
  const int near_top = static_cast<int>(c.alarm_reference_top * g.height);
  const int x0 = static_cast<int>(c.regions[kCentre].x0 * g.width);
  const int x1 = static_cast<int>(c.regions[kCentre].x1 * g.width);
  int face_rows_below = 0;
  for (int v = near_top; v < g.height; ++v)
    for (int u = x0; u < x1; ++u)
      face_rows_below += m.labels.at<std::uint8_t>(v, u) == static_cast<int>(Label::kObstacle);
  ASSERT_EQ(face_rows_below, 0) << "the face must be in the far band only";
  const int near_pixels = (g.height - near_top) * (x1 - x0);
  const auto add_strays = [&](int count) {
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> col(x0, x1 - 1), row(near_top, g.height - 1);
    for (int added = 0; added < count;) {
      const int u = col(rng), v = row(rng);
      if (m.labels.at<std::uint8_t>(v, u) == static_cast<int>(Label::kObstacle)) continue;
      m.labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(Label::kObstacle);
      m.depth_m.at<float>(v, u) = 1.2f;  // about 0.9 m ahead of the feet
      ++added;
    }
  };
  add_strays(near_pixels / 50);  // 2 % of the near band: below its 5 %
  const Decision d = Feedback(c).update(m, 0);
  ASSERT_TRUE(d.motors[kCentre]);
  EXPECT_LT(d.fraction[kCentre], c.alarm_fraction);
  EXPECT_GT(d.far_fraction[kCentre], c.alarm_fraction_far);
  ASSERT_TRUE(d.center_distance_frame_m.has_value());
  EXPECT_NEAR(*d.center_distance_frame_m, truth, 0.05);
  // Over the whole region (the rule before) the strays set it: the check above can fail.
  std::vector<float> whole;
  ASSERT_TRUE(centre_hazard_distances(c, m, whole));
  EXPECT_LT(low_quantile(whole, c.distance_percentile), 1.2);
  // Once the near band alarms, its hazards are the nearest and give the distance.
  add_strays(near_pixels / 25);
  const Decision near = Feedback(c).update(m, 0);
  EXPECT_GT(near.fraction[kCentre], c.alarm_fraction);
  ASSERT_TRUE(near.center_distance_frame_m.has_value());
  EXPECT_LT(*near.center_distance_frame_m, 1.2);
}

TEST(CentreDistance, QuantileIsTheNearestRankBelow) {
  std::vector<float> v{5, 1, 4, 2, 3, 10, 9, 8, 7, 6, 11};
  EXPECT_EQ(low_quantile(v, 0.1), 2.0);  // rank floor(0.1 * 10) = 1
  EXPECT_EQ(low_quantile(v, 0.0), 1.0);
  EXPECT_EQ(low_quantile(v, 0.5), 6.0);
  std::vector<float> empty;
  EXPECT_TRUE(std::isnan(low_quantile(empty, 0.1)));
}

TEST(DistanceFilter, MedianOfTheLastFramesDroppingStaleOnes) {
  DistanceFilter f(3);
  EXPECT_DOUBLE_EQ(*f.update(2.0), 2.0);
  EXPECT_DOUBLE_EQ(*f.update(3.0), 2.5);
  EXPECT_DOUBLE_EQ(*f.update(0.5), 2.0);  // a one-frame spike is outvoted
  EXPECT_DOUBLE_EQ(*f.update(2.2), 2.2);
  EXPECT_FALSE(f.update(std::nullopt).has_value());  // no distance this frame
  // The frame before the gap and this one: 0.5 (3 frames ago) is dropped.
  EXPECT_DOUBLE_EQ(*f.update(1.8), 2.0);
  f.reset();
  EXPECT_DOUBLE_EQ(*f.update(4.0), 4.0);
  DistanceFilter off(1);
  EXPECT_DOUBLE_EQ(*off.update(2.0), 2.0);
  EXPECT_DOUBLE_EQ(*off.update(0.5), 0.5);
}

/// Messages spoken over a sequence of frames of a face at distance(frame).
std::vector<std::string> messages(const FeedbackConfig& c, int frames,
                                  const std::function<double(int)>& distance) {
  Feedback fb(c);
  std::vector<std::string> out;
  ObstacleMap m;
  for (int k = 0; k < frames; ++k) {
    face_map(rig(30), distance(k), 0.0, 0.5, 0.3, m, kDeepTop);
    const Decision d = fb.update(m, 50.0 * k);
    if (d.speech) out.push_back(*d.speech);
  }
  return out;
}

TEST(CentreDistance, NoiseDoesNotRepeatTheMessage) {
  // A standing obstacle at 2.2 m whose frame distance jitters by +-0.25 m with a one-frame jump of
  // 1.2 m nearer every 7th frame (a stray blob in front of it).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.25, 0.25);
  std::vector<double> d(120);
  for (std::size_t k = 0; k < d.size(); ++k) d[k] = 2.2 + jitter(rng) - (k % 7 == 3 ? 1.2 : 0.0);
  const auto at = [&](int k) { return d[static_cast<std::size_t>(k)]; };
  const std::vector<std::string> filtered = messages(deep(), 120, at);
  ASSERT_EQ(filtered.size(), 1u);
  EXPECT_EQ(filtered[0], "Obstacle, 2 metres");
  // Without the filter the jumps repeat it: the check above can fail.
  FeedbackConfig unfiltered = deep();
  unfiltered.distance_filter_frames = 1;
  EXPECT_GT(messages(unfiltered, 120, at).size(), 1u);
}

TEST(CentreDistance, ApproachSpeaksEachMetreWithinRounding) {
  // Walking at 1 m/s (20 fps) from 4.2 m to 0.9 m: spoken once per metre of the filtered distance,
  // each value within half a metre of the true distance of its frame.
  const FeedbackConfig c = deep();
  Feedback fb(c);
  ObstacleMap m;
  std::vector<double> spoken;
  for (int k = 0; k <= 66; ++k) {
    const double truth = 4.2 - 0.05 * k;
    face_map(rig(30), truth, 0.0, 0.5, 0.3, m, kDeepTop);
    const Decision d = fb.update(m, 50.0 * k);
    if (!d.speech) continue;
    ASSERT_TRUE(d.center_distance_m.has_value());
    const double value = SpeechPolicy(c).spoken_value(*d.center_distance_m);
    EXPECT_LE(std::abs(value - truth), 0.5 + 1e-9) << d.speech.value() << " at " << truth;
    spoken.push_back(value);
  }
  // A hazard in metres (the 0.6 m face is a hazard at any distance here): first seen at 4.2 m
  // ("4"), then each metre nearer by the filtered distance: 3.15 ("3"), 2.15 ("2") and 1.10 m
  // ("1"). (With the old 5 % rule the face was first an alarm at 3.9 m and "1" was not reached.)
  EXPECT_EQ(spoken, (std::vector<double>{4, 3, 2, 1}));
}

}  // namespace
}  // namespace glasses::feedback

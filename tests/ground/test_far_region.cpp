// SPDX-License-Identifier: Apache-2.0
// The far region of the obstacle map (docs/ground.md, "Far region"): the rows above the ground
// search region, down to the far limit, with a tolerance that grows with the distance.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "glasses/ground/detector.hpp"
#include "glasses/ground/synthetic.hpp"

namespace glasses::ground {
namespace {

using synthetic::Box;
using synthetic::Scene;

constexpr double kDeg = std::numbers::pi / 180.0;

/// Horizontal distance of the ground point seen by row v of the unrolled camera.
double ground_distance(const CameraGeometry& g, double v) {
  return g.height_m / std::tan(ray_depression_rad(g, v));
}

/// The far region on (the default map is the search region: map_top_fraction 0.5).
GroundConfig far_on() {
  GroundConfig c;
  c.map_top_fraction = 0.0;
  return c;
}

int count_label(const cv::Mat& labels, cv::Rect r, Label label) {
  int n = 0;
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) {
      n += labels.at<std::uint8_t>(v, u) == static_cast<std::uint8_t>(label);
    }
  }
  return n;
}

int count_hazards(const cv::Mat& labels, cv::Rect r) {
  return count_label(labels, r, Label::kObstacle) + count_label(labels, r, Label::kDropOff);
}

TEST(FarRegion, MapTopFollowsTheFarLimits) {
  const CameraGeometry g = synthetic::glasses_geometry();
  // 45 deg: the top row sees the ground 4.35 m ahead at 3.7 px; the 3.5 m limit ends the map
  // below it.
  EXPECT_EQ(GroundDetector(g, far_on()).region_top(), 120);
  EXPECT_EQ(GroundDetector(g).map_top(), 120);  // off by default
  const int top35 = GroundDetector(g, far_on()).map_top();
  EXPECT_GT(top35, 10);
  EXPECT_LT(top35, 60);
  EXPECT_LE(ground_distance(g, top35), 3.5);
  EXPECT_GT(ground_distance(g, top35 - 1), 3.5);
  GroundConfig to5 = far_on();
  to5.map_max_distance_m = 5.0;
  EXPECT_EQ(GroundDetector(g, to5).map_top(), 0);

  GroundConfig by_distance = far_on();
  by_distance.map_max_distance_m = 3.0;
  const int top = GroundDetector(g, by_distance).map_top();
  EXPECT_GT(top, 20);
  EXPECT_LE(ground_distance(g, top), 3.0);
  EXPECT_GT(ground_distance(g, top - 1), 3.0);

  GroundConfig by_disparity = far_on();
  by_disparity.map_max_distance_m = 5.0;
  by_disparity.map_min_disparity_px = 5.0;
  const int top_d = GroundDetector(g, by_disparity).map_top();
  EXPECT_GE(nominal_ground_line(g).at(top_d), 5.0);
  EXPECT_LT(nominal_ground_line(g).at(top_d - 1), 5.0);

  GroundConfig lower_half;
  lower_half.map_top_fraction = 0.5;
  EXPECT_EQ(GroundDetector(g, lower_half).map_top(), 120);

  // 30 deg: the top row looks 5.2 deg down (17.6 m): the 5 m limit ends the map below it.
  CameraGeometry flat = g;
  flat.tilt_rad = 30 * kDeg;
  const int top30 = GroundDetector(flat, to5).map_top();
  EXPECT_GT(top30, 0);
  EXPECT_LE(ground_distance(flat, top30), 5.0);
  EXPECT_GT(ground_distance(flat, top30 - 1), 5.0);
}

TEST(FarRegion, ConfigKeysAreChecked) {
  GroundConfig c;
  c.map_top_fraction = 0.6;  // above region_top_fraction = 0.5
  ASSERT_TRUE(c.validate());
  EXPECT_EQ(c.validate()->key, "map_top_fraction");
  c = GroundConfig{};
  c.map_max_distance_m = 0;
  ASSERT_TRUE(c.validate());
  EXPECT_EQ(c.validate()->key, "map_max_distance_m");
  c = GroundConfig{};
  c.obstacle.line_slope_error = -0.1;
  ASSERT_TRUE(c.validate());
  EXPECT_EQ(c.validate()->key, "obstacle.line_slope_error");
}

TEST(FarRegion, ToleranceGrowsWithDistance) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g, far_on());
  ObstacleMap map;
  const GroundResult& r = det.process(disp, map);
  ASSERT_TRUE(r.found);
  ObstacleMapper mapper(g, 64 * 8 + 1);
  const GroundLine line{r.a, r.b};
  mapper.build(disp, det.map_top(), line, r.height_m, det.config().obstacle, map, 0.0,
               det.region_top());
  // Smallest height above the ground that is labelled kObstacle on row v: H = h (1 - g / d) at
  // the first word above the threshold.
  auto min_height = [&](int v) {
    const double d = (mapper.obstacle_word(v) + 1) / 8.0;
    return r.height_m * (1.0 - line.at(v) / d);
  };
  // Near rows: the 0.10 m tolerance itself (to a word's rounding: 1/8 px is 0.02 m at 10 px).
  EXPECT_NEAR(min_height(g.height - 1), 0.10, 0.025);
  // Never below the tolerance; in the far region growing with the distance.
  for (int v = g.height - 1; v >= det.map_top(); --v) {
    EXPECT_GE(min_height(v), 0.10 - 0.025) << "row " << v;
  }
  // Above the search region the disparity margin is far_margin_px + line_slope_error x slope per
  // row above it (to the word's 1/8 px) wherever it exceeds the tolerance's.
  const ObstacleConfig& oc = det.config().obstacle;
  const int top = det.map_top();
  for (int v = det.region_top() - 1; v >= top; --v) {
    const double margin = mapper.obstacle_word(v) / 8.0 - line.at(v);
    const double by_rows = oc.far_margin_px + oc.line_slope_error * line.a * (det.region_top() - v);
    const double by_tolerance = line.at(v) * 0.10 / (r.height_m - 0.10);
    EXPECT_NEAR(margin, std::max(by_rows, by_tolerance), 0.13) << "row " << v;
  }
  EXPECT_GT(min_height(top), min_height(119) + 0.05);
  // At the far limit (3.5 m) the margin is about 0.6 + 0.1 x 0.026 x 90 rows = 0.84 px at 4.4 px
  // of ground disparity: obstacles of about 0.25 m and more stand out there.
  EXPECT_GT(min_height(top), 0.18);
  EXPECT_LT(min_height(top), 0.32);
  // The drop-off side widens the same way.
  EXPECT_LT(mapper.dropoff_word(top) / 8.0, line.at(top) - oc.far_margin_px);
}

TEST(FarRegion, BoxAtTwoAndAHalfMetresIsLabelled) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.noise_px = 0.05;
  scene.boxes.push_back(Box{-0.25, 0.25, 2.5, 2.8, 0.0, 0.40});
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  // The box's rows: from its top back edge (2.8 m) to its foot (2.5 m).
  const auto row_of = [&](double y, double z) {
    const double yd = g.height_m - y;
    const double ct = std::cos(g.tilt_rad), st = std::sin(g.tilt_rad);
    return static_cast<int>(
        std::lround(g.cy + g.focal_px * (yd * ct - z * st) / (yd * st + z * ct)));
  };
  const int v_top = row_of(0.40, 2.8), v_bottom = row_of(0.0, 2.5);
  ASSERT_LT(v_bottom, 120) << "the box must lie above the ground search region";
  const cv::Rect box(g.width / 2 - 10, v_top, 20, v_bottom - v_top + 1);

  GroundDetector det(g, far_on());
  ObstacleMap map;
  ASSERT_TRUE(det.process(disp, map).found);
  // Its upper part (above the far rows' tolerance of about 0.2 m) is an obstacle.
  EXPECT_GT(count_label(map.labels, box, Label::kObstacle), 0.3 * box.area());

  // Before the far region (the lower half only) the box was not seen at all.
  GroundConfig lower_half;
  lower_half.map_top_fraction = 0.5;
  GroundDetector old(g, lower_half);
  ASSERT_TRUE(old.process(disp, map).found);
  EXPECT_EQ(count_label(map.labels, box, Label::kOutside), box.area());
}

TEST(FarRegion, FlatGroundAtThreeMetresIsGround) {
  const CameraGeometry g = synthetic::glasses_geometry();
  const int map_top = GroundDetector(g, far_on()).map_top();
  const int far_rows = 30;  // about 2.7-3.5 m ahead
  ASSERT_GT(ground_distance(g, map_top + far_rows), 2.6);
  const cv::Rect far(20, map_top, g.width - 40, far_rows);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Scene scene;
    scene.noise_px = 0.1;
    scene.dropout = 0.02;
    scene.seed = seed;
    cv::Mat disp;
    synthetic::render(g, scene, disp);
    GroundDetector det(g, far_on());
    ObstacleMap map;
    ASSERT_TRUE(det.process(disp, map).found);
    EXPECT_EQ(count_hazards(map.labels, far), 0) << "seed " << seed;
    EXPECT_GT(count_label(map.labels, far, Label::kGround), 0.9 * far.area()) << "seed " << seed;
  }
  // A head pitched 4 deg up: the line is fitted per frame, so the far rows stay ground.
  CameraGeometry pitched = g;
  pitched.tilt_rad -= 4 * kDeg;
  Scene scene;
  scene.noise_px = 0.1;
  cv::Mat disp;
  synthetic::render(pitched, scene, disp);
  GroundDetector det(g, far_on());
  ObstacleMap map;
  ASSERT_TRUE(det.process(disp, map).found);
  EXPECT_EQ(count_hazards(map.labels, far), 0);
}

TEST(FarRegion, FarLimitFollowsThePitchOfTheFittedPlane) {
  // The fixed map top is the nominal 3.5 m row; a head pitched 8 deg up sees 5.4 m there, where
  // the stereo's error is about twice the far margin (docs/ground.md, "Far region"). The rows whose
  // ground lies beyond the far limit for the fitted plane are kOutside in that frame.
  const CameraGeometry g = synthetic::glasses_geometry();
  GroundDetector det(g, far_on());
  ObstacleMap map;
  Scene scene;
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  ASSERT_TRUE(det.process(disp, map).found);
  EXPECT_EQ(det.result().map_top_frame, det.map_top());
  EXPECT_EQ(map.region_top, det.scan_top());

  CameraGeometry up = g;
  up.tilt_rad -= 8 * kDeg;
  synthetic::render(up, scene, disp);
  ASSERT_TRUE(det.process(disp, map).found);
  const int top = det.result().map_top_frame;
  EXPECT_EQ(map.region_top, det.scan_top());  // the map's extent is fixed
  EXPECT_GT(top, det.map_top() + 10);
  EXPECT_LE(ground_distance(up, top), 3.5 + 0.05);
  EXPECT_GT(ground_distance(up, top - 1), 3.5 - 0.05);
  const cv::Rect beyond(0, det.map_top(), g.width, top - det.map_top());
  EXPECT_EQ(count_label(map.labels, beyond, Label::kOutside), beyond.area());
  const cv::Rect within(0, top, g.width, 10);
  EXPECT_GT(count_label(map.labels, within, Label::kGround), 0.9 * within.area());

  // Pitched down: the rows never go above the fixed map top.
  CameraGeometry down = g;
  down.tilt_rad += 8 * kDeg;
  synthetic::render(down, scene, disp);
  ASSERT_TRUE(det.process(disp, map).found);
  EXPECT_EQ(det.result().map_top_frame, det.map_top());

  // Off (the map is the search region): no change.
  GroundDetector off(g);
  synthetic::render(up, scene, disp);
  ASSERT_TRUE(off.process(disp, map).found);
  EXPECT_EQ(off.result().map_top_frame, off.region_top());
}

TEST(FarRegion, RowsBeyondTheFarLimitMapWhatStandsNearer) {
  // A box hanging 1.0-1.5 m above the ground, 1.45 m ahead: with the 45-degree rig its front face
  // is seen only in the top rows, whose ground lies beyond the 3.5 m far limit. A wearer walks into
  // it 1.5 s later, so those rows map what stands nearer than the far limit (docs/ground.md, "Far
  // region"); the ground beyond the limit stays kOutside, even with noise.
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.noise_px = 0.3;
  scene.boxes.push_back(Box{-0.3, 0.3, 1.45, 1.75, 1.0, 1.5});
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g, far_on());
  ASSERT_GT(det.map_top(), 15);
  EXPECT_EQ(det.scan_top(), 0);
  ObstacleMap map;
  ASSERT_TRUE(det.process(disp, map).found);
  EXPECT_EQ(map.region_top, 0);
  const cv::Rect face(g.width / 2 - 30, 0, 60, 8);
  EXPECT_GT(count_label(map.labels, face, Label::kObstacle), 0.9 * face.area());
  const cv::Rect left_of_it(0, 0, g.width / 2 - 80, det.map_top());
  EXPECT_EQ(count_label(map.labels, left_of_it, Label::kOutside), left_of_it.area());

  // With the map starting at the far limit (map_top_fraction at its row) the box is not seen.
  GroundConfig from_limit = far_on();
  from_limit.map_top_fraction = (det.map_top() + 0.2) / g.height;
  GroundDetector limited(g, from_limit);
  EXPECT_EQ(limited.scan_top(), det.map_top());
  ASSERT_TRUE(limited.process(disp, map).found);
  EXPECT_EQ(count_label(map.labels, face, Label::kOutside), face.area());
}

TEST(FarRegion, LeftBorderBandIsAsWideAsTheNearestRows) {
  // The engine's errors at the left image border reach as many columns at the far rows' small
  // disparities as near (docs/ground.md, "Far region"): the far rows' left-border band is as wide
  // as the nearest row's (about 15 px), not the far rows' own threshold + margin (about 9 px).
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.noise_px = 0.05;
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g, far_on());
  ObstacleMap map;
  ASSERT_TRUE(det.process(disp, map).found);
  const int rows = det.region_top() - det.map_top();
  const cv::Rect band(0, det.map_top(), 14, rows);
  EXPECT_EQ(count_label(map.labels, band, Label::kUnknown), band.area());
  const cv::Rect beside(20, det.map_top(), g.width - 20, rows);
  EXPECT_GT(count_label(map.labels, beside, Label::kGround), 0.95 * beside.area());
}

TEST(FarRegion, ExtrapolationMarginAbsorbsASlopeBias) {
  // The stereo's ground slope can be biased by a few per cent (docs/ground.md, "Real scenes":
  // 6 % on ETH3D). Bias the far rows' disparity as a fit on the lower half would extrapolate it:
  // the line fitted below is exact, the far ground follows a 15 % shallower slope above row 120
  // (higher than the line by up to 0.36 px at the far limit: more than the 0.10 m tolerance).
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  const GroundLine nominal = nominal_ground_line(g);
  for (int v = 0; v < 120; ++v) {
    const double bias = 0.15 * nominal.a * (120 - v);
    auto* p = disp.ptr<std::uint16_t>(v);
    for (int u = 0; u < g.width; ++u) {
      if (p[u] != 0) p[u] = static_cast<std::uint16_t>(std::lround(p[u] + 8 * bias));
    }
  }
  GroundDetector det(g, far_on());
  const cv::Rect far(20, det.map_top(), g.width - 40, 20);
  ObstacleMap map;
  ASSERT_TRUE(det.process(disp, map).found);
  EXPECT_EQ(count_hazards(map.labels, far), 0);
  // Without the extrapolation term the biased far ground reads as an obstacle.
  GroundConfig no_margin = far_on();
  no_margin.obstacle.line_slope_error = 0;
  no_margin.obstacle.min_margin_px = 0.05;
  no_margin.obstacle.far_margin_px = 0.05;
  GroundDetector det0(g, no_margin);
  ASSERT_TRUE(det0.process(disp, map).found);
  EXPECT_GT(count_hazards(map.labels, far), far.area() / 10);
}

}  // namespace
}  // namespace glasses::ground

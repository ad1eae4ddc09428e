// SPDX-License-Identifier: Apache-2.0
// GroundDetector on constructed frames: flat ground, box, hanging bar, drop-off, invalid near-field
// blob, facing a wall (fit -> previous -> nominal), bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "glasses/ground/detector.hpp"
#include "glasses/ground/synthetic.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::ground {
namespace {

using synthetic::Box;
using synthetic::Scene;

struct Counts {
  int ground = 0, obstacle = 0, drop = 0, unknown = 0, outside = 0;
};

Counts count(const cv::Mat& labels, cv::Rect r) {
  Counts c;
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) {
      switch (static_cast<Label>(labels.at<std::uint8_t>(v, u))) {
        case Label::kGround:
          ++c.ground;
          break;
        case Label::kObstacle:
          ++c.obstacle;
          break;
        case Label::kDropOff:
          ++c.drop;
          break;
        case Label::kUnknown:
          ++c.unknown;
          break;
        case Label::kOutside:
          ++c.outside;
          break;
      }
    }
  }
  return c;
}

// Image pixel of a world point (x right, y up from the ground, z forward) for the unrolled camera.
cv::Point project(const CameraGeometry& g, double x, double y, double z) {
  const double yd = g.height_m - y;  // metres below the camera
  const double ct = std::cos(g.tilt_rad), st = std::sin(g.tilt_rad);
  const double yc = yd * ct - z * st;
  const double zc = yd * st + z * ct;
  return {static_cast<int>(std::lround(g.cx + g.focal_px * x / zc)),
          static_cast<int>(std::lround(g.cy + g.focal_px * yc / zc))};
}

TEST(GroundDetector, FlatGroundMatchesNominalLine) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.noise_px = 0.05;
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g);
  ObstacleMap map;
  const GroundResult& r = det.process(disp, map);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.source, LineSource::kFit);
  const GroundLine nom = nominal_ground_line(g);
  for (int v = det.region_top(); v < g.height; v += 10) {
    EXPECT_NEAR(r.a * v + r.b, nom.at(v), 0.05) << "row " << v;
  }
  EXPECT_FALSE(r.rotated);
  EXPECT_NEAR(r.roll_deg, 0.0, 0.5);
  EXPECT_NEAR(r.height_m, g.height_m, 0.05);
  // Left of column 16 lies the left-border band (the ground's disparity + margin): kUnknown.
  constexpr int kBand = 16;
  const int rows = g.height - map.region_top;
  const Counts c = count(map.labels, {kBand, map.region_top, g.width - kBand, rows});
  EXPECT_GT(c.ground, 0.99 * (g.width - kBand) * rows);
  const Counts band = count(map.labels, {0, map.region_top, kBand, rows});
  EXPECT_EQ(band.obstacle + band.drop, 0);
  EXPECT_GT(band.unknown, kBand * rows / 2);
  const Counts top = count(map.labels, {0, 0, g.width, map.region_top});
  EXPECT_EQ(top.outside, g.width * map.region_top);
  // Depth of the bottom centre pixel: Z = f B / d.
  const double d = disp.at<std::uint16_t>(g.height - 1, 160) / 8.0;
  EXPECT_NEAR(map.depth_m.at<float>(g.height - 1, 160), g.focal_px * g.baseline_m / d, 1e-4);
}

Counts around(const ObstacleMap& map, cv::Point p, int r) {
  return count(map.labels, cv::Rect(p.x - r, p.y - r, 2 * r + 1, 2 * r + 1));
}

TEST(GroundDetector, BoxOnGroundIsObstacle) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.noise_px = 0.05;
  scene.boxes.push_back(Box{-0.25, 0.25, 1.0, 1.3, 0.0, 0.4});
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g);
  ObstacleMap map;
  const GroundResult& r = det.process(disp, map);
  ASSERT_TRUE(r.found);
  const GroundLine nom = nominal_ground_line(g);
  EXPECT_NEAR(r.a * 200 + r.b, nom.at(200), 0.05);
  // Front face of the box, 20 cm up: obstacle; ground beside it: ground.
  const Counts face = around(map, project(g, 0.0, 0.2, 1.0), 3);
  EXPECT_EQ(face.obstacle, 49);
  // Box foot (3 cm high, within the 10 cm tolerance) counts as ground.
  const Counts side = around(map, project(g, 0.6, 0.0, 1.0), 3);
  EXPECT_EQ(side.ground, 49);
}

TEST(GroundDetector, HangingBarIsObstacleGroundBelowIsNot) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.boxes.push_back(Box{-0.5, 0.5, 0.7, 0.8, 0.55, 0.7});
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g);
  ObstacleMap map;
  const GroundResult& r = det.process(disp, map);
  ASSERT_TRUE(r.found);
  const cv::Point bar = project(g, 0.0, 0.62, 0.7);
  ASSERT_GT(bar.y, map.region_top + 3);
  EXPECT_EQ(around(map, bar, 2).obstacle, 25);
  // Ground seen in the image below the bar (nearer) and above it (farther) stays ground.
  EXPECT_EQ(around(map, project(g, 0.0, 0.0, 0.62), 2).ground, 25);
  const Counts far = around(map, project(g, 0.0, 0.0, 1.55), 2);
  EXPECT_EQ(far.ground, 25);
}

TEST(GroundDetector, HoleIsDropOff) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.holes.push_back(synthetic::Hole{-0.4, 0.4, 0.9, 1.5, 0.3});
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g);
  ObstacleMap map;
  const GroundResult& r = det.process(disp, map);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(around(map, project(g, 0.0, -0.3, 1.35), 2).drop, 25);
  EXPECT_EQ(around(map, project(g, 0.8, 0.0, 1.2), 2).ground, 25);
}

TEST(GroundDetector, LargeInvalidNearFieldAreaIsObstacleSmallHoleUnknown) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.noise_px = 0.05;
  scene.invalid.push_back(cv::Rect(120, 190, 48, 40));  // large blob near the feet
  scene.invalid.push_back(cv::Rect(40, 150, 3, 3));     // small hole
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g);
  ObstacleMap map;
  const GroundResult& r = det.process(disp, map);
  ASSERT_TRUE(r.found);
  const Counts blob = count(map.labels, cv::Rect(128, 200, 32, 24));
  EXPECT_EQ(blob.obstacle, 32 * 24);
  const Counts hole = count(map.labels, cv::Rect(40, 150, 3, 3));
  EXPECT_EQ(hole.unknown, 9);
}

TEST(GroundDetector, FacingAWallUsesPreviousThenNominal) {
  const CameraGeometry g = synthetic::glasses_geometry();
  GroundConfig cfg;
  cfg.max_previous_frames = 3;
  GroundDetector det(g, cfg);
  ObstacleMap map;
  cv::Mat disp;
  // First a ground seen from a slightly different height, so that "previous" differs from nominal.
  CameraGeometry lower = g;
  lower.height_m = 1.4;
  Scene flat;
  synthetic::render(lower, flat, disp);
  GroundResult r = det.process(disp, map);
  ASSERT_TRUE(r.found);
  const double fitted_b = r.b;
  EXPECT_NEAR(r.height_m, 1.4, 0.05);
  Scene wall;
  wall.wall_z = 0.7;
  synthetic::render(g, wall, disp);
  for (int i = 1; i <= 5; ++i) {
    r = det.process(disp, map);
    EXPECT_FALSE(r.found) << "frame " << i;
    EXPECT_EQ(r.frames_since_fit, i);
    if (i <= 3) {
      EXPECT_EQ(r.source, LineSource::kPrevious) << "frame " << i;
      EXPECT_DOUBLE_EQ(r.b, fitted_b);
    } else {
      EXPECT_EQ(r.source, LineSource::kNominal) << "frame " << i;
      EXPECT_DOUBLE_EQ(r.b, nominal_ground_line(g).b);
    }
    // The wall fills the lower region: most of it is obstacle.
    const Counts c = count(map.labels, cv::Rect(0, map.region_top, g.width, 60));
    EXPECT_GT(c.obstacle, 0.95 * g.width * 60) << "frame " << i;
  }
  EXPECT_STREQ(to_string(r.source), "nominal");
  synthetic::render(g, flat, disp);
  r = det.process(disp, map);
  EXPECT_TRUE(r.found);
  EXPECT_EQ(r.source, LineSource::kFit);
  EXPECT_EQ(r.frames_since_fit, 0);
}

class RollRecovery : public ::testing::TestWithParam<double> {};

TEST_P(RollRecovery, RecoversRollAndGround) {
  const double roll_deg = GetParam();
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.noise_px = 0.05;
  scene.roll_rad = roll_deg * std::numbers::pi / 180.0;
  scene.boxes.push_back(Box{0.3, 0.6, 1.0, 1.2, 0.0, 0.5});
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector det(g);
  ObstacleMap map;
  for (int frame = 0; frame < 2; ++frame) {  // second frame: mode from the previous ground pixels
    const GroundResult& r = det.process(disp, map);
    ASSERT_TRUE(r.roll_found) << "frame " << frame;
    EXPECT_EQ(r.roll_from_previous, frame == 1);
    EXPECT_NEAR(r.roll_deg, roll_deg, 0.5) << "frame " << frame;
    const double spread = std::abs(std::tan(scene.roll_rad)) * nominal_ground_line(g).a * g.width;
    EXPECT_EQ(r.rotated, spread > det.config().roll.threshold_px);
    ASSERT_TRUE(r.found) << "frame " << frame;
    const GroundLine nom = nominal_ground_line(g);
    for (int v = det.region_top(); v < g.height; v += 20) {
      EXPECT_NEAR(r.a * v + r.b, nom.at(v), 0.15) << "row " << v << " frame " << frame;
    }
    const Counts c = count(map.labels, {0, map.region_top, g.width, g.height - map.region_top});
    EXPECT_GT(c.ground, 0.6 * g.width * (g.height - map.region_top));
    EXPECT_GT(c.obstacle, 500);
    EXPECT_LT(c.drop, 50);
  }
}

INSTANTIATE_TEST_SUITE_P(Angles, RollRecovery,
                         ::testing::Values(-15.0, -10.0, -5.0, -1.0, 0.0, 3.0, 8.0, 12.0, 15.0));

// Regression: with the mode from the previous ground pixels, box faces at the mode's disparity
// thicken their columns' band; unweighted, thickness-limited columns keep the roll stable.
TEST(GroundDetector, RollStableOverASequenceWithBoxes) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene s;
  s.noise_px = 0.1;
  s.dropout = 0.02;
  s.boxes = {{-0.25, 0.25, 1.0, 1.3, 0.0, 0.5},
             {0.5, 0.8, 0.8, 1.0, 0.0, 1.0},
             {-0.9, -0.6, 1.2, 1.4, 0.5, 0.7}};
  s.invalid = {cv::Rect(20, 200, 30, 25)};
  cv::Mat disp;
  synthetic::render(g, s, disp);
  GroundDetector det(g);
  ObstacleMap map;
  for (int frame = 0; frame < 100; ++frame) {
    const GroundResult& r = det.process(disp, map);
    ASSERT_TRUE(r.found) << frame;
    EXPECT_NEAR(r.roll_deg, 0.0, 0.5) << frame;
    EXPECT_FALSE(r.rotated) << frame;
    EXPECT_NEAR(r.a * 200 + r.b, nominal_ground_line(g).at(200), 0.05) << frame;
  }
}

TEST(GroundDetector, RejectsBadFrames) {
  const CameraGeometry g = synthetic::glasses_geometry();
  GroundDetector det(g);
  ObstacleMap map;
  cv::Mat wrong_type(g.height, g.width, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(det.process(wrong_type, map), Error);
  cv::Mat wrong_size(100, 100, CV_16UC1, cv::Scalar(0));
  EXPECT_THROW(det.process(wrong_size, map), Error);
  // All invalid: no fit, nominal line, no crash.
  cv::Mat empty(g.height, g.width, CV_16UC1, cv::Scalar(0));
  const GroundResult& r = det.process(empty, map);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.source, LineSource::kNominal);
}

TEST(GroundDetector, ReproducibleWithSeed) {
  const CameraGeometry g = synthetic::glasses_geometry();
  Scene scene;
  scene.noise_px = 0.1;
  scene.roll_rad = 0.1;
  scene.boxes.push_back(Box{-0.3, 0.3, 1.0, 1.2, 0.0, 0.5});
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundDetector d1(g), d2(g);
  ObstacleMap m1, m2;
  const GroundResult r1 = d1.process(disp, m1);
  const GroundResult r2 = d2.process(disp, m2);
  EXPECT_EQ(r1.a, r2.a);
  EXPECT_EQ(r1.b, r2.b);
  EXPECT_EQ(r1.ground_stats.point_evaluations, r2.ground_stats.point_evaluations);
  EXPECT_EQ(cv::countNonZero(m1.labels != m2.labels), 0);
}

}  // namespace
}  // namespace glasses::ground

// SPDX-License-Identifier: Apache-2.0
// The obstacle map's size filter (ObstacleConfig::min_obstacle_size_m / min_dropoff_size_m,
// docs/ground.md "Obstacle map"): error patches of a few centimetres become ground; a thin pole,
// a low box and a wide drop-off stay hazards.
#include <gtest/gtest.h>

#include <cmath>

#include "glasses/ground/detector.hpp"
#include "glasses/ground/synthetic.hpp"

namespace glasses::ground {
namespace {

constexpr auto kObs = static_cast<std::uint8_t>(Label::kObstacle);
constexpr auto kDrop = static_cast<std::uint8_t>(Label::kDropOff);
constexpr auto kGnd = static_cast<std::uint8_t>(Label::kGround);

int count(const cv::Mat& labels, const cv::Rect& r, std::uint8_t label) {
  int n = 0;
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) n += labels.at<std::uint8_t>(v, u) == label;
  }
  return n;
}

/// Adds `offset_px` to every valid word of `patch`: a coherent patch of wrong disparity, what SGM
/// gives on a weak, noisy texture (docs/ground.md, "Obstacle map").
void offset_patch(cv::Mat& disp, const cv::Rect& patch, double offset_px) {
  for (int v = patch.y; v < patch.y + patch.height; ++v) {
    for (int u = patch.x; u < patch.x + patch.width; ++u) {
      std::uint16_t& w = disp.at<std::uint16_t>(v, u);
      if (w != 0) w = static_cast<std::uint16_t>(std::lround(w + 8 * offset_px));
    }
  }
}

TEST(GroundSizeFilter, ErrorPatchesBecomeGroundAPoleALowBoxAndAKerbStay) {
  const CameraGeometry g = synthetic::glasses_geometry();
  synthetic::Scene scene;
  scene.noise_px = 0.03;
  // A pole 5 cm across at 1.0 m, 0.5 m to the left; a low box (0.14 m) 0.4 m wide at 1.1 m,
  // 0.45 m to the right; a hole across the left half, 0.9-1.4 m ahead, 0.2 m deep.
  scene.boxes.push_back(synthetic::Box{-0.55, -0.50, 1.0, 1.05, 0.0, 2.0});
  scene.boxes.push_back(synthetic::Box{0.25, 0.65, 1.1, 1.5, 0.0, 0.14});
  cv::Mat clean;
  synthetic::render(g, scene, clean);
  synthetic::Scene with_hole = scene;
  with_hole.holes.push_back(synthetic::Hole{-1.5, -0.05, 0.4, 0.75, 0.2});
  cv::Mat holed;
  synthetic::render(g, with_hole, holed);

  // Error patches on the ground between the objects: 10 x 10 px at +1.25 px (above the obstacle
  // threshold), 14 x 14 px at -1.5 px (below the drop-off threshold); 4-8 cm at these depths.
  cv::Mat disp = clean.clone();
  const cv::Rect up_patch(150, 200, 10, 10), down_patch(175, 140, 14, 14);
  offset_patch(disp, up_patch, 1.25);
  offset_patch(disp, down_patch, -1.5);

  const GroundLine line = nominal_ground_line(g);
  ObstacleMapper mapper(g, 513);
  ObstacleConfig on;  // the measured setting (docs/ground.md, "Obstacle map")
  on.min_obstacle_size_m = 0.15;
  on.min_dropoff_size_m = 0.20;
  ObstacleConfig off = on;
  off.min_obstacle_size_m = 0;
  off.min_dropoff_size_m = 0;
  ObstacleMap with, without;
  mapper.build(disp, 120, line, g.height_m, off, without);
  mapper.build(disp, 120, line, g.height_m, on, with);

  // Without the filter the patches are hazards (what the filter is for) ...
  EXPECT_GT(count(without.labels, up_patch, kObs), 50);
  EXPECT_GT(count(without.labels, down_patch, kDrop), 100);
  // ... with it they are ground.
  EXPECT_EQ(count(with.labels, up_patch, kObs), 0);
  EXPECT_EQ(count(with.labels, down_patch, kDrop), 0);
  EXPECT_GE(count(with.labels, up_patch, kGnd), count(without.labels, up_patch, kObs));
  EXPECT_GE(count(with.labels, down_patch, kGnd), count(without.labels, down_patch, kDrop));

  // The pole (left third) and the low box (right third) keep every hazard pixel they had.
  const cv::Rect left(0, 120, g.width / 3, g.height - 120);
  const cv::Rect right(2 * g.width / 3, 120, g.width - 2 * g.width / 3, g.height - 120);
  const int pole = count(without.labels, left, kObs), box = count(without.labels, right, kObs);
  EXPECT_GT(pole, 100);
  EXPECT_GT(box, 100);
  EXPECT_EQ(count(with.labels, left, kObs), pole);
  EXPECT_EQ(count(with.labels, right, kObs), box);

  // A drop-off wider than the drop-off minimum stays.
  ObstacleMap hole_on, hole_off;
  mapper.build(holed, 120, line, g.height_m, off, hole_off);
  mapper.build(holed, 120, line, g.height_m, on, hole_on);
  const cv::Rect all(0, 120, g.width, g.height - 120);
  const int drop = count(hole_off.labels, all, kDrop);
  EXPECT_GT(drop, 500);
  EXPECT_EQ(count(hole_on.labels, all, kDrop), drop);
}

TEST(GroundSizeFilter, TheSizeIsInMetresAtTheComponentsDepth) {
  // The same 12 x 12 px patch is 5 cm across near the camera and larger far away: with a minimum
  // of 0.10 m it goes near and stays far.
  const CameraGeometry g = synthetic::glasses_geometry();
  cv::Mat disp(g.height, g.width, CV_16UC1);
  const GroundLine line = nominal_ground_line(g);
  for (int v = 0; v < g.height; ++v) {
    disp.row(v).setTo(cv::Scalar(std::max(0.0, std::round(8 * line.at(v)))));
  }
  ObstacleConfig cfg;
  cfg.min_obstacle_size_m = 0.10;
  cfg.speckle_radius_px = 0;
  cfg.support_radius_px = 0;
  // A patch of constant disparity (a vertical face) 12 px wide and tall, standing out of the
  // ground: near (rows 228-239, 2 px above the ground) and far (rows 49-60, 0.75 px above it).
  const auto face = [&](int u0, int v1, double d_px) {
    for (int v = v1 - 11; v <= v1; ++v) {
      for (int u = u0; u < u0 + 12; ++u) {
        disp.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(8 * d_px));
      }
    }
  };
  const double near_d = line.at(239) + 2.0, far_d = line.at(60) + 0.75;
  face(40, 239, near_d);
  face(200, 60, far_d);
  ObstacleMapper mapper(g, 513);
  ObstacleMap map;
  mapper.build(disp, 0, line, g.height_m, cfg, map);
  const double near_m = 12 * g.baseline_m / near_d, far_m = 12 * g.baseline_m / far_d;
  ASSERT_LT(near_m, 0.10);
  ASSERT_GT(far_m, 0.10);
  EXPECT_EQ(count(map.labels, cv::Rect(40, 228, 12, 12), kObs), 0);
  EXPECT_EQ(count(map.labels, cv::Rect(200, 49, 12, 12), kObs), 144);
}

TEST(GroundSizeFilter, InvalidNearFieldBlocksAreKept) {
  // A mostly invalid block above trusted ground is the near-field rule's obstacle (a drop-off's
  // far side, a close uniform object): 16 px is a few centimetres, but it is never filtered.
  const CameraGeometry g = synthetic::glasses_geometry();
  synthetic::Scene scene;
  scene.noise_px = 0.03;
  scene.invalid.push_back(cv::Rect(160, 192, 16, 16));
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  ObstacleMapper mapper(g, 513);
  ObstacleMap map;
  ObstacleConfig cfg;
  cfg.min_obstacle_size_m = 0.15;
  cfg.min_dropoff_size_m = 0.20;
  mapper.build(disp, 120, nominal_ground_line(g), g.height_m, cfg, map);
  EXPECT_EQ(count(map.labels, cv::Rect(160, 192, 16, 16), kObs), 256);
}

TEST(GroundSizeFilter, ConfigKeysAreChecked) {
  GroundConfig c;
  c.obstacle.min_obstacle_size_m = -0.1;
  ASSERT_TRUE(c.validate().has_value());
  EXPECT_EQ(c.validate()->key, "obstacle.min_obstacle_size_m");
  EXPECT_EQ(c.validate()->allowed, "[0, 10]");
  c = GroundConfig{};
  c.obstacle.min_dropoff_size_m = 20;
  ASSERT_TRUE(c.validate().has_value());
  EXPECT_EQ(c.validate()->key, "obstacle.min_dropoff_size_m");
}

}  // namespace
}  // namespace glasses::ground

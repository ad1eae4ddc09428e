// SPDX-License-Identifier: Apache-2.0
// No allocation per frame after the first: this executable interposes malloc & co. (glibc;
// tests/common/alloc_counter.hpp) and
// counts the calls made while GroundDetector::process runs on frames 2..N.
#include <gtest/gtest.h>

#include <numbers>

#include "glasses/ground/detector.hpp"
#include "glasses/ground/synthetic.hpp"

// Last: it defines malloc & co., which the headers above must have declared first.
#include "../common/alloc_counter.hpp"

namespace glasses::ground {
namespace {

TEST(Allocation, NoneAfterTheFirstFrame) {
  const CameraGeometry g = synthetic::glasses_geometry();
  // A sequence that exercises every path: rotated and unrotated frames, previous-ground mode,
  // boxes, invalid blobs, and a wall (previous and nominal fallbacks).
  std::vector<cv::Mat> frames;
  for (double roll : {0.0, 10.0, -12.0, 1.0}) {
    synthetic::Scene s;
    s.noise_px = 0.1;
    s.dropout = 0.02;
    s.roll_rad = roll * std::numbers::pi / 180.0;
    s.boxes = {{-0.25, 0.25, 1.0, 1.3, 0.0, 0.5}};
    s.invalid = {cv::Rect(100, 200, 40, 30)};
    cv::Mat d;
    synthetic::render(g, s, d);
    frames.push_back(d);
  }
  synthetic::Scene wall;
  wall.wall_z = 0.7;
  cv::Mat w;
  synthetic::render(g, wall, w);
  for (int i = 0; i < 4; ++i) frames.push_back(w);
  GroundConfig cfg;
  cfg.max_previous_frames = 2;
  cfg.obstacle.min_obstacle_size_m = 0.15;  // the size filter (off by default) runs too
  cfg.obstacle.min_dropoff_size_m = 0.20;
  GroundDetector det(g, cfg);
  ObstacleMap map;
  det.process(frames[0], map);  // the first frame may allocate (output matrices)
  bool rotated = false, previous = false, nominal = false;
  long total = 0;
  for (int round = 0; round < 3; ++round) {
    for (const cv::Mat& f : frames) {
      g_allocations = 0;
      g_counting = true;
      const GroundResult& r = det.process(f, map);
      g_counting = false;
      total += g_allocations;
      rotated |= r.rotated;
      previous |= r.source == LineSource::kPrevious;
      nominal |= r.source == LineSource::kNominal;
    }
  }
  EXPECT_EQ(total, 0);
  EXPECT_TRUE(rotated);
  EXPECT_TRUE(previous);
  EXPECT_TRUE(nominal);
  // The counter works.
  g_allocations = 0;
  g_counting = true;
  cv::Mat probe(10, 10, CV_8UC1);
  g_counting = false;
  EXPECT_GT(g_allocations.load(), 0);
}

}  // namespace
}  // namespace glasses::ground

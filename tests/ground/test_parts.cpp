// SPDX-License-Identifier: Apache-2.0
// Geometry, v-disparity, rotation, obstacle thresholds and configuration errors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "glasses/ground/detector.hpp"
#include "glasses/ground/synthetic.hpp"
#include "glasses/stereo/error.hpp"
#include "reference_rules.hpp"

namespace glasses::ground {
namespace {

TEST(Geometry, NominalLineMatchesRenderedGroundAndInverts) {
  CameraGeometry g = synthetic::glasses_geometry();
  for (double tilt_deg : {0.0, 20.0, 45.0, 60.0}) {
    g.tilt_rad = tilt_deg * std::numbers::pi / 180.0;
    cv::Mat d;
    synthetic::render(g, synthetic::Scene{}, d);
    const GroundLine line = nominal_ground_line(g);
    for (int v = 0; v < g.height; v += 7) {
      const std::uint16_t w = d.at<std::uint16_t>(v, 100);
      if (w == 0) continue;  // sky
      EXPECT_NEAR(w / 8.0, line.at(v), 0.0625 + 1e-9) << "tilt " << tilt_deg << " row " << v;
    }
    double h = 0, t = 0;
    ASSERT_TRUE(plane_from_line(line, g, h, t));
    EXPECT_NEAR(h, g.height_m, 1e-12);
    EXPECT_NEAR(t, g.tilt_rad, 1e-12);
  }
  double h = 0, t = 0;
  EXPECT_FALSE(plane_from_line({0.0, 3}, g, h, t));
}

// The visibility limits (docs/rig-geometry.md) against the ray-cast renderer: a hanging panel whose
// underside is at a given height changes the frame only up to the predicted far limit, a standing
// box of that height only from the predicted near limit on.
TEST(Geometry, VisibleDistancesMatchTheRenderer) {
  CameraGeometry g = synthetic::glasses_geometry();
  cv::Mat empty, with_object;
  for (double tilt_deg : {30.0, 45.0}) {
    g.tilt_rad = tilt_deg * std::numbers::pi / 180.0;
    synthetic::render(g, synthetic::Scene{}, empty);
    auto changes_frame = [&](double distance, double bottom, double top) {
      synthetic::Scene scene;
      scene.boxes.push_back({-0.3, 0.3, distance, distance * 1.02, bottom, top});
      synthetic::render(g, scene, with_object);
      return cv::countNonZero(empty != with_object) > 0;
    };
    for (double height : {0.3, 1.0, 1.4}) {
      const DistanceRange range = visible_distances(g, height, 0, g.height - 1);
      ASSERT_FALSE(range.empty()) << tilt_deg << " " << height;
      ASSERT_TRUE(std::isfinite(range.far_m));
      const double far = range.far_m, near = range.near_m;
      EXPECT_TRUE(changes_frame(0.9 * far, height, 3.0)) << tilt_deg << " " << height;
      EXPECT_FALSE(changes_frame(1.1 * far, height, 3.0)) << tilt_deg << " " << height;
      EXPECT_TRUE(changes_frame(1.1 * near, 0.0, height)) << tilt_deg << " " << height;
      EXPECT_FALSE(changes_frame(0.9 * near, 0.0, height)) << tilt_deg << " " << height;
      // The band of heights at the far limit tops out at this height, at the near limit it starts
      // there.
      const HeightBand at_far = visible_heights(g, far, 0, g.height - 1);
      ASSERT_TRUE(at_far.visible);
      EXPECT_NEAR(at_far.highest_m, height, 1e-9);
      EXPECT_LT(at_far.lowest_m, height);
      const HeightBand at_near = visible_heights(g, near, 0, g.height - 1);
      ASSERT_TRUE(at_near.visible);
      EXPECT_NEAR(at_near.lowest_m, height, 1e-9);
    }
  }
  // At and above the camera's height nothing is seen while the top row looks below the horizon.
  g.tilt_rad = 45.0 * std::numbers::pi / 180.0;
  EXPECT_TRUE(visible_distances(g, g.height_m + 0.2, 0, g.height - 1).empty());
  EXPECT_TRUE(visible_distances(g, g.height_m, 0, g.height - 1).empty());
  // Level camera: the upper half sees heights above the camera from some distance on.
  g.tilt_rad = 0;
  const DistanceRange above = visible_distances(g, g.height_m + 0.5, 0, g.height - 1);
  EXPECT_NEAR(above.near_m, 0.5 * g.focal_px / g.cy, 1e-9);
  EXPECT_TRUE(std::isinf(above.far_m));
  // Ground beyond the far edge of the view: nothing visible.
  g.tilt_rad = 45.0 * std::numbers::pi / 180.0;
  EXPECT_FALSE(visible_heights(g, 10.0, 0, g.height - 1).visible);
}

TEST(Geometry, ValidateNamesTheBadField) {
  CameraGeometry g = synthetic::glasses_geometry();
  g.baseline_m = 0;
  try {
    g.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("baseline_m"), std::string::npos);
  }
  g = synthetic::glasses_geometry();
  g.cy = 1000;
  EXPECT_THROW(g.validate(), Error);
  EXPECT_THROW(GroundDetector{g}, Error);
}

TEST(VDisparity, CountsIgnoreInvalidAndOutOfRange) {
  cv::Mat d(4, 10, CV_16UC1, cv::Scalar(0));
  d.at<std::uint16_t>(1, 0) = 40;  // 5 px
  d.at<std::uint16_t>(1, 1) = 40;
  d.at<std::uint16_t>(1, 2) = 41;
  d.at<std::uint16_t>(1, 3) = kOutsideWord;
  d.at<std::uint16_t>(1, 4) = 600;  // beyond max_word
  d.at<std::uint16_t>(2, 5) = 8;
  VDisparity vd(4, 513, 0);
  vd.compute(d, 1, 4);
  EXPECT_EQ(vd.bins(), 513);
  EXPECT_EQ(vd.row(1)[40], 2);
  EXPECT_EQ(vd.row(1)[41], 1);
  EXPECT_EQ(vd.valid_in_row(1), 3);
  EXPECT_EQ(vd.valid_in_row(2), 1);
  EXPECT_EQ(vd.bin_centre_px(40), 5.0);
  std::vector<WeightedPoint> pts;
  pts.reserve(64);
  vd.extract(2, 0.0, pts);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].x, 1);
  EXPECT_EQ(pts[0].y, 5.0);
  EXPECT_EQ(pts[0].w, 2);
  vd.extract(1, 0.5, pts);  // row 1 needs ceil(0.5 * 3) = 2, row 2 needs 1
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[1].x, 2);
  EXPECT_EQ(pts[1].y, 1.0);
  // Half-pixel bins (shift 2): words 40 and 41 share bin 10 centred at (40 + 1.5) / 8.
  VDisparity half(4, 513, 2);
  half.compute(d, 0, 4);
  EXPECT_EQ(half.row(1)[10], 3);
  EXPECT_DOUBLE_EQ(half.bin_centre_px(10), 41.5 / 8);
  EXPECT_THROW(VDisparity(4, 513, 4), Error);
  cv::Mat wrong(5, 10, CV_16UC1);
  EXPECT_THROW(vd.compute(wrong, 0, 5), Error);
}

TEST(VDisparity, SmoothedPeaksGiveOnePointPerModeAtItsCentroid) {
  // Row 1: a mode spread over words 38..42 (counts 1 2 4 2 1, centroid 40) and a second one at
  // word 80 (3 pixels); row 2: one word only (noise-free: the plateau's first cell is the peak).
  cv::Mat d(4, 20, CV_16UC1, cv::Scalar(0));
  const int words[] = {38, 39, 39, 40, 40, 40, 40, 41, 41, 42, 80, 80, 80};
  for (int u = 0; u < 13; ++u) d.at<std::uint16_t>(1, u) = static_cast<std::uint16_t>(words[u]);
  for (int u = 0; u < 5; ++u) d.at<std::uint16_t>(2, u) = 16;
  VDisparity vd(4, 513, 0);
  vd.compute(d, 1, 4);
  std::vector<WeightedPoint> pts;
  pts.reserve(VDisparity::max_points(3, 20, vd.bins(), 1, 2));
  vd.extract(3, 0.0, 2, true, pts);  // +-2 bins = +-0.25 px
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[0].x, 1);
  EXPECT_DOUBLE_EQ(pts[0].y, 5.0);  // centroid of words 38..42
  EXPECT_EQ(pts[0].w, 10);
  EXPECT_DOUBLE_EQ(pts[1].y, 10.0);
  EXPECT_EQ(pts[1].w, 3);
  EXPECT_EQ(pts[2].x, 2);
  EXPECT_DOUBLE_EQ(pts[2].y, 2.0);
  EXPECT_EQ(pts[2].w, 5);
  // Without peaks every smoothed cell above the count is a point; single bins miss the spread mode.
  vd.extract(3, 0.0, 2, false, pts);
  EXPECT_GT(pts.size(), 3u);
  vd.extract(5, 0.0, 0, false, pts);
  ASSERT_EQ(pts.size(), 1u);  // only row 2's single word reaches 5 in one bin
  EXPECT_EQ(pts[0].x, 2);
  // The fraction applies to the smoothed count: row 1 needs ceil(0.5 * 13) = 7 (the mode at word
  // 80 drops out), row 2 needs ceil(0.5 * 5) = 3.
  vd.extract(1, 0.5, 2, true, pts);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].w, 10);
  EXPECT_EQ(pts[1].x, 2);
}

TEST(Rotate, IdentityQuarterTurnAndOutside) {
  cv::Mat src(5, 5, CV_16UC1);
  for (int v = 0; v < 5; ++v) {
    for (int u = 0; u < 5; ++u)
      src.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(10 * v + u + 1);
  }
  cv::Mat dst(5, 5, CV_16UC1);
  rotate_disparity(src, dst, 0.0, 2, 2);
  EXPECT_EQ(cv::countNonZero(src != dst), 0);
  // 90 degrees: dst(u, v) = src(c + R (p - c)), R = [0 -1; 1 0] -> src(x = 2 - (v - 2), y = u).
  rotate_disparity(src, dst, std::numbers::pi / 2, 2, 2);
  for (int v = 0; v < 5; ++v) {
    for (int u = 0; u < 5; ++u) {
      EXPECT_EQ(dst.at<std::uint16_t>(v, u), src.at<std::uint16_t>(u, 4 - v)) << u << "," << v;
    }
  }
  // A shifted centre moves part of the image outside.
  rotate_disparity(src, dst, std::numbers::pi / 2, 0, 0);
  EXPECT_EQ(dst.at<std::uint16_t>(4, 4), kOutsideWord);
  cv::Mat wrong(4, 5, CV_16UC1);
  EXPECT_THROW(rotate_disparity(src, wrong, 0.1, 2, 2), Error);
  EXPECT_THROW(rotate_disparity(src, src, 0.1, 2, 2), Error);
}

TEST(Rotate, TiledCopyIsThePixelByPixelMappingAndRowBeginIsKept) {
  // The definition pixel by pixel (reference_rules.hpp: the rotation before the tiled copy).
  cv::RNG rng(11);
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(752, 480), cv::Size(67, 131)}) {
    cv::Mat src(size, CV_16UC1), want(size, CV_16UC1), got(size, CV_16UC1);
    rng.fill(src, cv::RNG::UNIFORM, 0, 4096);
    for (const double deg : {0.0, 1.7, -4.0, 10.0, -19.5, 45.0, 90.0, -135.0, 180.0}) {
      const double cx = size.width / 2.0 - 0.5 + rng.uniform(-9.0, 9.0);
      const double cy = size.height / 2.0 - 0.5 + rng.uniform(-9.0, 9.0);
      test_reference::reference_rotation(src, want, deg * std::numbers::pi / 180, cx, cy);
      got.setTo(cv::Scalar(7));
      const int row_begin = size.height / 3;
      rotate_disparity(src, got, deg * std::numbers::pi / 180, cx, cy, row_begin);
      EXPECT_EQ(cv::countNonZero(got.rowRange(row_begin, size.height) !=
                                 want.rowRange(row_begin, size.height)),
                0)
          << size << " " << deg << " deg";
      // Rows above row_begin are not written.
      EXPECT_EQ(cv::countNonZero(got.rowRange(0, row_begin) != 7), 0) << size << " " << deg;
    }
  }
}

TEST(ObstacleMapper, ThresholdsFollowTheToleranceInMetres) {
  const CameraGeometry g = synthetic::glasses_geometry();
  ObstacleMapper mapper(g, 513);
  cv::Mat d(g.height, g.width, CV_16UC1, cv::Scalar(80));
  ObstacleConfig cfg;
  cfg.min_margin_px = 0;
  ObstacleMap map;
  const GroundLine line = nominal_ground_line(g);
  mapper.build(d, 120, line, g.height_m, cfg, map);
  for (int v : {120, 180, 239}) {
    const double gd = line.at(v);
    // A point 10 cm above the plane on the ray of row v has d = g / (1 - 0.1 / h).
    EXPECT_EQ(mapper.obstacle_word(v), static_cast<int>(std::floor(8 * gd / (1 - 0.1 / 1.6))));
    EXPECT_EQ(mapper.dropoff_word(v), static_cast<int>(std::ceil(8 * gd / (1 + 0.15 / 1.6))));
  }
  EXPECT_EQ(map.region_top, 120);
  EXPECT_EQ(map.labels.at<std::uint8_t>(119, 0), static_cast<std::uint8_t>(Label::kOutside));
  EXPECT_FLOAT_EQ(map.depth_m.at<float>(200, 5),
                  static_cast<float>(g.focal_px * g.baseline_m / 10));
  EXPECT_EQ(map.depth_m.at<float>(100, 5), 0.0f);
}

TEST(Config, DefaultsAreValid) {
  EXPECT_FALSE(GroundConfig{}.validate().has_value());
  EXPECT_NO_THROW(GroundConfig{}.check());
}

TEST(Config, BadKeysAreNamedWithTheirRange) {
  struct Case {
    void (*edit)(GroundConfig&);
    const char* key;
    const char* allowed;
  };
  const Case cases[] = {
      {[](GroundConfig& c) { c.region_top_fraction = 1.2; }, "region_top_fraction", "[0, 0.95]"},
      {[](GroundConfig& c) { c.bin_shift = 5; }, "bin_shift", "[0, 3]"},
      {[](GroundConfig& c) { c.ransac.threshold = 0; }, "ransac.threshold", "(0, 8]"},
      {[](GroundConfig& c) { c.ransac.pretest_points = 0; }, "ransac.pretest_points", "[1, 10]"},
      {[](GroundConfig& c) { c.ransac.confidence = 1.0; }, "ransac.confidence", "[0.5, 1)"},
      {[](GroundConfig& c) { c.slope_min_ratio = 0; }, "slope_min_ratio", "(0, 1]"},
      {[](GroundConfig& c) { c.max_height_m = 0.2; }, "max_height_m", "(0.3, 100]"},
      {[](GroundConfig& c) { c.roll.max_deg = 60; }, "roll.max_deg", "(0, 45]"},
      {[](GroundConfig& c) { c.roll.mode_bottom_fraction = 0.5; }, "roll.mode_bottom_fraction",
       "(0.55, 1]"},
      {[](GroundConfig& c) { c.roll.ransac.max_hypotheses = 0; }, "roll.ransac.max_hypotheses",
       "[1, 100000]"},
      {[](GroundConfig& c) { c.obstacle.obstacle_tolerance_m = 0.5; },
       "obstacle.obstacle_tolerance_m", "(0, 0.15]"},
      {[](GroundConfig& c) { c.obstacle.invalid_block_px = 2; }, "obstacle.invalid_block_px",
       "[4, 256]"},
      {[](GroundConfig& c) { c.min_cell_count = 0; }, "min_cell_count", "[1, 10000]"},
      {[](GroundConfig& c) { c.cell_radius_px = -0.5; }, "cell_radius_px", "[0, 4]"},
  };
  for (const Case& k : cases) {
    GroundConfig c;
    k.edit(c);
    const auto issue = c.validate();
    ASSERT_TRUE(issue.has_value()) << k.key;
    EXPECT_EQ(issue->key, k.key);
    EXPECT_EQ(issue->allowed, k.allowed) << k.key;
    try {
      c.check();
      FAIL() << k.key;
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()),
                std::string("ground config: ") + k.key + " must be in " + k.allowed);
    }
    EXPECT_THROW((GroundDetector{synthetic::glasses_geometry(), c}), Error);
  }
  GroundConfig nan;
  nan.obstacle.near_field_m = std::nan("");
  EXPECT_EQ(nan.validate()->key, "obstacle.near_field_m");
}

}  // namespace
}  // namespace glasses::ground

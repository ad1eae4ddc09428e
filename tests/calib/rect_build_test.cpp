// SPDX-License-Identifier: Apache-2.0
// Building the compressed table without calib3d: identity calibrations give the identity table
// (and an exact copy), known shifts give known nodes and line buffers, and the line-buffer
// statistics of the default calibration are consistent with every tap the table reads.
#include "glasses/calib/rect_build.hpp"

#include <gtest/gtest.h>

#include "glasses/calib/calibration.hpp"
#include "test_util.hpp"

namespace glasses::calib {
namespace {

using testing::contains;
using testing::default_file;
using testing::error_of;

cv::Mat noise_image(int w, int h, unsigned seed) {
  cv::Mat img(h, w, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

TEST(BuildRectTable, IdentityCalibrationGivesIdentityTableAndExactCopy) {
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(37, 23), cv::Size(752, 480)}) {
    const StereoCalibration c =
        rectified_calibration(size.width, size.height, 0.8 * size.width, size.width / 2.0 - 0.3,
                              size.height / 2.0 + 0.7, 0.06, 1.6, 45);
    for (int s = stereo::RectTable::kMinGridShift; s <= stereo::RectTable::kMaxGridShift; ++s) {
      const stereo::RectTable t = build_rect_table(c, s);
      EXPECT_TRUE(t.is_identity()) << size << " grid shift " << s;
      const stereo::RectTable id = stereo::RectTable::identity(size.width, size.height, s);
      EXPECT_EQ(t.left.x, id.left.x);
      EXPECT_EQ(t.right.y, id.right.y);
      const cv::Mat img = noise_image(size.width, size.height, 7u + static_cast<unsigned>(s));
      for (const stereo::RectGrid* g : {&t.left, &t.right}) {
        cv::Mat out;
        stereo::rectify(t, *g, img, out);
        EXPECT_EQ(cv::norm(out, img, cv::NORM_INF), 0.0) << size << " grid shift " << s;
      }
      const LineBufferStats lb = line_buffer_stats(t);
      EXPECT_EQ(lb.rows, 2);  // row y reads raw rows y and y + 1
      EXPECT_EQ(lb.ready[0], 1);
      EXPECT_EQ(lb.max_lead, 1);
    }
  }
}

TEST(BuildRectTable, ShiftedPrincipalPointGivesShiftedNodes) {
  // Raw = rectified + (1.5, 3.25): every node moves by (96, 208) in 1/64 px.
  StereoCalibration c = rectified_calibration(320, 240, 250, 160, 120, 0.06, 1.6, 45);
  c.left.K(0, 2) += 1.5;
  c.left.K(1, 2) += 3.25;
  const stereo::RectTable t = build_rect_table(c, 4);
  const stereo::RectTable id = stereo::RectTable::identity(320, 240, 4);
  for (std::size_t k = 0; k < id.left.x.size(); ++k) {
    ASSERT_EQ(t.left.x[k], id.left.x[k] + 96);
    ASSERT_EQ(t.left.y[k], id.left.y[k] + 208);
    ASSERT_EQ(t.right.x[k], id.right.x[k]);
  }
  const LineBufferStats lb = line_buffer_stats(t);
  // Left row y reads raw rows y + 3 and y + 4: both cameras wait for raw row y + 4 (clamped).
  EXPECT_EQ(lb.ready[0], 4);
  EXPECT_EQ(lb.max_lead, 4);
  EXPECT_EQ(lb.rows_camera[0], 2);
  // The right camera's row y (raw rows y, y + 1) is produced only after raw row y + 4 arrived.
  EXPECT_EQ(lb.rows_camera[1], 5);
  EXPECT_EQ(lb.rows, 5);
  EXPECT_EQ(lb.lo[0][0], 3);
  EXPECT_EQ(lb.hi[0][239], 239);
}

TEST(BuildRectTable, RawSourcePointWithoutDistortionIsTheProjectionChange) {
  CameraModel cam;
  cam.K = cv::Matx33d(300, 0, 150, 0, 310, 100, 0, 0, 1);
  cam.D.assign(5, 0.0);
  cam.P = cv::Matx34d(250, 0, 160, 0, 0, 250, 120, 0, 0, 0, 1, 0);
  const cv::Point2d p = raw_source_point(cam, 200, 50);
  EXPECT_NEAR(p.x, 150 + 300 * (200 - 160) / 250.0, 1e-12);
  EXPECT_NEAR(p.y, 100 + 310 * (50 - 120) / 250.0, 1e-12);
}

TEST(BuildRectTable, RefusesBadInput) {
  const StereoCalibration c = read_calibration(default_file("320x240"));
  EXPECT_TRUE(contains(error_of([&] { (void)build_rect_table(c, 2); }), "8, 16, 32 or 64"));
  EXPECT_TRUE(contains(error_of([&] { (void)build_rect_table(c, 7); }), "8, 16, 32 or 64"));
  StereoCalibration raw = c;
  raw.rectified = false;
  EXPECT_TRUE(contains(error_of([&] { (void)build_rect_table(raw, 4); }), "no rectification"));
  StereoCalibration wild = c;
  wild.left.D = {50.0, 0, 0, 0, 0};  // folds the image far outside itself
  EXPECT_TRUE(contains(error_of([&] { (void)build_rect_table(wild, 4); }), "far outside"));
}

TEST(LineBufferStats, DefaultCalibrationCoversEveryTap) {
  const StereoCalibration c = load_calibration(default_file("320x240"));
  for (int s = 3; s <= 6; ++s) {
    const stereo::RectTable t = build_rect_table(c, s);
    const LineBufferStats lb = line_buffer_stats(t);
    int reached = 0;
    for (int y = 0; y < t.height; ++y) {
      if (y > 0) {
        ASSERT_GE(lb.ready[y], lb.ready[y - 1]);
      }
      bool waits_for_ready = false;  // some row y' <= y really reads raw row ready[y]
      for (int cam = 0; cam < 2; ++cam) {
        const stereo::RectGrid& g = cam == 0 ? t.left : t.right;
        ASSERT_LE(lb.ready[y] - lb.keep[cam][y] + 1, lb.rows_camera[cam]);
        ASSERT_LE(lb.keep[cam][y], lb.lo[cam][y]);
        if (y > 0) {
          ASSERT_GE(lb.keep[cam][y], lb.keep[cam][y - 1]);
        }
        if (lb.ready[y] - lb.keep[cam][y] + 1 == lb.rows) ++reached;
        for (int x = 0; x < t.width; ++x) {
          const int iy = stereo::rect_source_point(t, g, x, y).y >> 5;
          for (int tap : {std::clamp(iy, 0, t.height - 1), std::clamp(iy + 1, 0, t.height - 1)}) {
            // Every tap of output row y is held when row y is produced.
            ASSERT_GE(tap, lb.keep[cam][y]);
            ASSERT_LE(tap, lb.ready[y]);
          }
        }
        for (int yy = 0; yy <= y; ++yy) waits_for_ready |= lb.hi[cam][yy] == lb.ready[y];
      }
      ASSERT_TRUE(waits_for_ready) << y;
    }
    EXPECT_GT(reached, 0);
    // Documented in docs/calibration.md: R = 10 rows, output row 0 waits for raw row 8.
    EXPECT_EQ(lb.rows, 10) << "grid shift " << s;
    EXPECT_EQ(lb.ready[0], 8) << "grid shift " << s;
  }
}

TEST(TableMemory, CountsNodesAndBits) {
  const stereo::RectTable t = stereo::RectTable::identity(320, 240, 4);
  const TableMemory m = table_memory(t, 10);
  EXPECT_EQ(m.nodes_per_camera, 21 * 16);
  EXPECT_EQ(m.coord_bits, 16);  // largest node 320 * 64 = 20480 < 2^15
  EXPECT_EQ(m.table_bits, 2 * 336 * 2 * 16);
  EXPECT_EQ(m.line_buffer_bits, 2 * 10 * 320 * 8);
}

}  // namespace
}  // namespace glasses::calib

// SPDX-License-Identifier: Apache-2.0
// The calib3d-free node evaluation equals cv::initUndistortRectifyMap for every distortion model,
// and the compressed table stays within the error bounds documented in docs/calibration.md.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "glasses/calib/dev.hpp"
#include "glasses/calib/rect_build.hpp"
#include "test_util.hpp"

namespace glasses::calib {
namespace {

using testing::default_file;

/// Largest |raw_source_point - OpenCV's CV_32FC1 map| over every pixel of both cameras.
double max_deviation_from_opencv(const StereoCalibration& c) {
  const FullMaps maps = opencv_maps(c);
  double worst = 0;
  for (int k = 0; k < 2; ++k) {
    const CameraModel& cam = k == 0 ? c.left : c.right;
    for (int y = 0; y < c.image_height; ++y) {
      for (int x = 0; x < c.image_width; ++x) {
        const cv::Point2d p = raw_source_point(cam, x, y);
        worst = std::max({worst, std::abs(p.x - maps.x[k].at<float>(y, x)),
                          std::abs(p.y - maps.y[k].at<float>(y, x))});
      }
    }
  }
  return worst;
}

TEST(NodeEvaluation, EqualsInitUndistortRectifyMapForEveryModel) {
  for (const char* size : {"320x240", "752x480"}) {
    const StereoCalibration base = load_calibration(default_file(size));
    EXPECT_LT(max_deviation_from_opencv(base), 1e-3) << size << " as shipped (5 coefficients)";
    // The same rig with the other distortion lengths OpenCV knows.
    const std::vector<std::vector<double>> models = {
        {-0.10, 0.03, 0.001, -0.0007},
        {-0.10, 0.03, 0.001, -0.0007, -0.004, 0.02, -0.01, 0.003},
        {-0.10, 0.03, 0.001, -0.0007, -0.004, 0.02, -0.01, 0.003, 0.002, -0.001, 0.0015, 0.0005},
        {-0.10, 0.03, 0.001, -0.0007, -0.004, 0.02, -0.01, 0.003, 0.002, -0.001, 0.0015, 0.0005,
         0.05, -0.08},
    };
    for (const std::vector<double>& d : models) {
      StereoCalibration c = base;
      c.left.D = d;
      c.right.D = d;
      c.right.D[0] += 0.01;
      EXPECT_LT(max_deviation_from_opencv(c), 1e-3)
          << size << " with " << d.size() << " coefficients";
    }
  }
}

TEST(NodeEvaluation, NodesMatchTheMapsInsideTheImage) {
  const StereoCalibration c = load_calibration(default_file("320x240"));
  const FullMaps maps = opencv_maps(c);
  const cv::Mat images[2] = {test_pattern(320, 240, 1), test_pattern(320, 240, 2)};
  for (int s = 3; s <= 6; ++s) {
    const TableError e = measure_table_error(c, build_rect_table(c, s), maps, images);
    EXPECT_LT(e.node_max_px, 1e-3) << s;
  }
}

TEST(NodeEvaluation, StereoRectifyOfTheRawFileGivesTheShippedRectification) {
  const StereoCalibration shipped = load_calibration(default_file("320x240"));
  StereoCalibration raw = shipped;
  stereo_rectify(raw);
  for (int k = 0; k < 12; ++k) {
    EXPECT_NEAR(raw.left.P.val[k], shipped.left.P.val[k], 1e-9);
    EXPECT_NEAR(raw.right.P.val[k], shipped.right.P.val[k], 1e-9);
  }
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(raw.left.R.val[k], shipped.left.R.val[k], 1e-12);
}

// The bounds below are the measured values of docs/calibration.md ("Rectification error") rounded
// up; a change of the table format or of the default calibration must update both.
struct Bound {
  int shift;
  double coord_max, coord_mean;
  int pixel_max;
  double pixel_mean;
};

TEST(CompressedTable, ErrorWithinTheDocumentedBounds) {
  const StereoCalibration c = load_calibration(default_file("320x240"));
  const FullMaps maps = opencv_maps(c);
  const cv::Mat images[2] = {test_pattern(320, 240, 1), test_pattern(320, 240, 2)};
  for (const Bound& b : {Bound{3, 0.040, 0.015, 9, 0.07}, Bound{4, 0.075, 0.030, 16, 0.22},
                         Bound{5, 0.23, 0.11, 40, 0.80}, Bound{6, 0.82, 0.43, 160, 3.1}}) {
    const TableError e = measure_table_error(c, build_rect_table(c, b.shift), maps, images);
    EXPECT_LT(e.coord_max_px, b.coord_max) << "grid " << (1 << b.shift);
    EXPECT_LT(e.coord_mean_px, b.coord_mean) << "grid " << (1 << b.shift);
    EXPECT_LE(e.pixel_max, b.pixel_max) << "grid " << (1 << b.shift);
    EXPECT_LT(e.pixel_mean, b.pixel_mean) << "grid " << (1 << b.shift);
  }
}

TEST(CompressedTable, IdentityMapsAndIdentityTableAgreeExactly) {
  // With an identity calibration cv::remap and stereo::rectify are both exact copies.
  const StereoCalibration c = rectified_calibration(320, 240, 250, 159.5, 119.5, 0.06, 1.6, 45);
  const FullMaps maps = opencv_maps(c);
  const cv::Mat images[2] = {test_pattern(320, 240, 3), test_pattern(320, 240, 4)};
  const TableError e = measure_table_error(c, build_rect_table(c, 4), maps, images);
  EXPECT_LT(e.coord_max_px, 1e-9);  // OpenCV's map is exact up to float rounding near 0
  EXPECT_EQ(e.pixel_max, 0);
}

}  // namespace
}  // namespace glasses::calib

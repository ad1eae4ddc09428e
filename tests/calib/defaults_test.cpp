// SPDX-License-Identifier: Apache-2.0
// The shipped default calibrations: reproducible from the generator, and their geometry is the one
// docs/calibration.md documents.
#include <gtest/gtest.h>

#include <cmath>

#include "glasses/calib/dev.hpp"
#include "test_util.hpp"

namespace glasses::calib {
namespace {

using testing::default_file;

constexpr double kPi = 3.14159265358979323846;

double rotation_angle_deg(const cv::Matx33d& r) {
  const double c = std::clamp((cv::trace(r) - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180 / kPi;
}

void expect_near_all(const double* a, const double* b, int n, double tol, const char* what) {
  for (int k = 0; k < n; ++k) EXPECT_NEAR(a[k], b[k], tol) << what << "[" << k << "]";
}

TEST(DefaultCalibration, ShippedFilesAreWhatTheGeneratorWrites) {
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(752, 480)}) {
    const std::string name = std::to_string(size.width) + "x" + std::to_string(size.height);
    const StereoCalibration shipped = load_calibration(default_file(name));
    const StereoCalibration made = make_default_calibration(size.width, size.height);
    EXPECT_EQ(shipped.image_width, made.image_width);
    EXPECT_EQ(shipped.image_height, made.image_height);
    EXPECT_EQ(shipped.left.D, made.left.D);
    EXPECT_EQ(shipped.right.D, made.right.D);
    EXPECT_EQ(shipped.left.K, made.left.K);
    EXPECT_EQ(shipped.right.K, made.right.K);
    EXPECT_EQ(shipped.T, made.T);
    expect_near_all(shipped.R.val, made.R.val, 9, 1e-15, "R");
    expect_near_all(shipped.left.R.val, made.left.R.val, 9, 1e-12, "R1");
    expect_near_all(shipped.right.R.val, made.right.R.val, 9, 1e-12, "R2");
    expect_near_all(shipped.left.P.val, made.left.P.val, 12, 1e-9, "P1");
    expect_near_all(shipped.right.P.val, made.right.P.val, 12, 1e-9, "P2");
    ASSERT_TRUE(shipped.Q && made.Q);
    expect_near_all(shipped.Q->val, made.Q->val, 16, 1e-9, "Q");
  }
}

TEST(DefaultCalibration, GeometryIsAsDocumented) {
  struct Expected {
    const char* name;
    double f, cx, cy, hfov_deg;
  };
  for (const Expected& x : {Expected{"320x240", 246.81, 157.87, 119.60, 65.9},
                            Expected{"752x480", 493.55, 371.72, 239.70, 74.6}}) {
    const StereoCalibration c = load_calibration(default_file(x.name));
    const RectifiedGeometry g = c.geometry();
    EXPECT_NEAR(g.f, x.f, 0.01) << x.name;
    EXPECT_NEAR(g.cx, x.cx, 0.01) << x.name;
    EXPECT_NEAR(g.cy, x.cy, 0.01) << x.name;
    EXPECT_NEAR(2 * std::atan(g.width / 2.0 / g.f) * 180 / kPi, x.hfov_deg, 0.05) << x.name;
    EXPECT_NEAR(g.baseline_m, 0.0602, 0.0001) << x.name;
    EXPECT_NEAR(g.baseline_m, cv::norm(c.T), 1e-12) << x.name;
    EXPECT_DOUBLE_EQ(g.mount_height_m, 1.6);
    EXPECT_DOUBLE_EQ(g.mount_tilt_deg, 45.0);
    // A non-trivial rectification: the rig is slightly rotated and the lenses distort.
    EXPECT_GT(rotation_angle_deg(c.R), 0.3);
    EXPECT_GT(rotation_angle_deg(c.left.R), 0.3);
    EXPECT_GT(rotation_angle_deg(c.right.R), 0.3);
    EXPECT_LT(c.left.D[0], -0.1);
  }
}

TEST(DefaultCalibration, OtherSizesAreRefused) {
  EXPECT_TRUE(testing::contains(testing::error_of([] { (void)make_default_calibration(640, 480); }),
                                "320x240 and 752x480"));
}

}  // namespace
}  // namespace glasses::calib

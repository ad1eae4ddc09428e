// SPDX-License-Identifier: Apache-2.0
// The default glasses calibration (docs/calibration.md, "The default calibration"). The numbers
// describe the full 752x480 sensor (6 um pixels) behind a 3.0 mm M12 lens; the 320x240 mode is the
// central 640x480 window of that sensor binned 2x2, so its intrinsics follow from the full ones.
#include <fmt/format.h>

#include <opencv2/calib3d.hpp>

#include "glasses/calib/dev.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::calib {
namespace {

struct FullSensorCamera {
  double fx, fy, cx, cy;
  std::vector<double> d;  // k1 k2 p1 p2 k3
};

// Two slightly different cameras, as two real lenses and sensors are.
const FullSensorCamera kLeft{502.3, 501.6, 379.4, 236.2, {-0.118, 0.041, 0.0004, -0.0006, -0.006}};
const FullSensorCamera kRight{499.1, 498.7, 372.8, 243.1, {-0.112, 0.036, -0.0003, 0.0005, -0.004}};
// Rig: right camera 60.2 mm to the right, slightly off in y and z, rotated by about 0.4 degrees.
const cv::Vec3d kRigRotation{0.0035, -0.0060, 0.0025};      // Rodrigues vector, radians
const cv::Vec3d kRigTranslation{-0.0602, 0.0004, -0.0005};  // metres, X_right = R X_left + T
constexpr double kMountHeight = 1.6;                        // metres above the ground
constexpr double kMountTilt = 45.0;                         // degrees down

CameraModel camera(const FullSensorCamera& c, bool binned) {
  CameraModel m;
  if (binned) {
    // Binned pixel ub covers full pixels 56 + 2 ub and 57 + 2 ub: u = 2 ub + 56.5, v = 2 vb + 0.5.
    m.K = cv::Matx33d(c.fx / 2, 0, (c.cx - 56.5) / 2, 0, c.fy / 2, (c.cy - 0.5) / 2, 0, 0, 1);
  } else {
    m.K = cv::Matx33d(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  }
  m.D = c.d;  // distortion acts on normalised coordinates: the same in both modes
  return m;
}

}  // namespace

StereoCalibration make_default_calibration(int width, int height) {
  const bool binned = width == 320 && height == 240;
  if (!binned && !(width == 752 && height == 480)) {
    throw Error(fmt::format("default calibrations exist for 320x240 and 752x480, not {}x{}", width,
                            height));
  }
  StereoCalibration c;
  c.image_width = width;
  c.image_height = height;
  c.left = camera(kLeft, binned);
  c.right = camera(kRight, binned);
  cv::Mat r;
  cv::Rodrigues(cv::Mat(kRigRotation), r);
  c.R = cv::Matx33d(r);
  c.T = kRigTranslation;
  c.mount_height_m = kMountHeight;
  c.mount_tilt_deg = kMountTilt;
  stereo_rectify(c);
  return c;
}

}  // namespace glasses::calib

// SPDX-License-Identifier: Apache-2.0
#include <fmt/format.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "glasses/calib/dev.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::calib {

void stereo_rectify(StereoCalibration& c) {
  c.rectified = false;
  c.Q.reset();
  if (std::string e = c.validate(); !e.empty()) throw Error(e);
  cv::Mat r1, r2, p1, p2, q;
  try {
    cv::stereoRectify(cv::Mat(c.left.K), cv::Mat(c.left.D), cv::Mat(c.right.K), cv::Mat(c.right.D),
                      cv::Size(c.image_width, c.image_height), cv::Mat(c.R), cv::Mat(c.T), r1, r2,
                      p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0.0,
                      cv::Size(c.image_width, c.image_height));
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("cv::stereoRectify failed: {}", e.err));
  }
  c.left.R = cv::Matx33d(r1);
  c.right.R = cv::Matx33d(r2);
  c.left.P = cv::Matx34d(p1);
  c.right.P = cv::Matx34d(p2);
  c.Q = cv::Matx44d(q);
  c.rectified = true;
  if (std::string e = c.validate(); !e.empty()) {
    c.rectified = false;
    throw Error(fmt::format("rectification unusable: {}", e));
  }
}

StereoCalibration load_calibration_or_rectify(const std::string& path) {
  StereoCalibration c = read_calibration(path);
  if (!c.rectified) {
    try {
      stereo_rectify(c);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}", path, e.what()));
    }
  }
  return c;
}

FullMaps opencv_maps(const StereoCalibration& c) {
  if (!c.rectified) throw Error("calibration has no rectification (R1, R2, P1, P2)");
  FullMaps m;
  const cv::Size size(c.image_width, c.image_height);
  for (int k = 0; k < 2; ++k) {
    const CameraModel& cam = k == 0 ? c.left : c.right;
    cv::initUndistortRectifyMap(cv::Mat(cam.K), cv::Mat(cam.D), cv::Mat(cam.R), cv::Mat(cam.P),
                                size, CV_32FC1, m.x[k], m.y[k]);
  }
  return m;
}

}  // namespace glasses::calib

// SPDX-License-Identifier: Apache-2.0
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "glasses/calib/dev.hpp"
#include "glasses/calib/rect_build.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::calib {

TableError measure_table_error(const StereoCalibration& c, const stereo::RectTable& t,
                               const FullMaps& maps, const cv::Mat images[2]) {
  const int w = t.width;
  const int h = t.height;
  if (w != c.image_width || h != c.image_height) {
    throw Error("table and calibration have different image sizes");
  }
  TableError e;
  double coord_sum = 0;
  double pixel_sum = 0;
  long over1 = 0;
  const int step = 1 << t.grid_shift;
  constexpr double kSample = 1 << stereo::RectTable::kSampleFracBits;
  for (int k = 0; k < 2; ++k) {
    const CameraModel& cam = k == 0 ? c.left : c.right;
    const stereo::RectGrid& g = k == 0 ? t.left : t.right;
    const cv::Mat& mx = maps.x[k];
    const cv::Mat& my = maps.y[k];
    for (int j = 0; j * step < h; ++j) {
      for (int i = 0; i * step < w; ++i) {
        const cv::Point2d p = raw_source_point(cam, i * step, j * step);
        e.node_max_px = std::max({e.node_max_px, std::abs(p.x - mx.at<float>(j * step, i * step)),
                                  std::abs(p.y - my.at<float>(j * step, i * step))});
      }
    }
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const stereo::SourcePoint s = stereo::rect_source_point(t, g, x, y);
        const double d =
            std::hypot(s.x / kSample - mx.at<float>(y, x), s.y / kSample - my.at<float>(y, x));
        e.coord_max_px = std::max(e.coord_max_px, d);
        coord_sum += d;
      }
    }
    const cv::Mat& img = images[k];
    if (img.type() != CV_8UC1 || img.cols != w || img.rows != h) {
      throw Error(fmt::format("test images must be 8-bit grey {}x{}", w, h));
    }
    cv::Mat ours, ref, diff;
    stereo::rectify(t, g, img, ours);
    cv::remap(img, ref, mx, my, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::absdiff(ours, ref, diff);
    double mx_diff = 0;
    cv::minMaxLoc(diff, nullptr, &mx_diff);
    e.pixel_max = std::max(e.pixel_max, static_cast<int>(mx_diff));
    pixel_sum += cv::sum(diff)[0];
    over1 += cv::countNonZero(diff > 1);
  }
  const double n = 2.0 * w * h;
  e.coord_mean_px = coord_sum / n;
  e.pixel_mean = pixel_sum / n;
  e.pixel_over1 = static_cast<double>(over1) / n;
  return e;
}

cv::Mat test_pattern(int width, int height, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat acc(height, width, CV_32F, cv::Scalar(0));
  // Noise at several scales: fine texture (for the matcher) and coarse shading.
  for (int scale : {2, 5, 13, 40}) {
    cv::Mat small((height + scale - 1) / scale + 1, (width + scale - 1) / scale + 1, CV_32F);
    rng.fill(small, cv::RNG::UNIFORM, -1.0, 1.0);
    cv::Mat big;
    cv::resize(small, big, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
    acc += big * (scale == 2 ? 40.0 : 25.0);
  }
  acc += 128.0;
  cv::Mat img;
  acc.convertTo(img, CV_8U);
  // A few hard edges, where interpolation errors show most.
  for (int k = 0; k < 12; ++k) {
    const cv::Point a(rng.uniform(0, width), rng.uniform(0, height));
    const cv::Point b(rng.uniform(0, width), rng.uniform(0, height));
    cv::rectangle(img, a, b, cv::Scalar(rng.uniform(0, 256)), rng.uniform(0, 2) ? 2 : cv::FILLED);
  }
  return img;
}

}  // namespace glasses::calib

namespace glasses::calib {

cv::Mat load_grey_image(const std::string& path, int width, int height) {
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("cannot read image {}: {}", path, e.err));
  }
  if (img.empty()) throw Error(fmt::format("cannot read image {}", path));
  if (img.cols == width && img.rows == height) return img;
  cv::Mat out;
  cv::resize(img, out, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace glasses::calib

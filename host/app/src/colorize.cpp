// SPDX-License-Identifier: Apache-2.0
#include "colorize.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "glasses/stereo/disparity.hpp"

namespace glasses::app {

cv::Mat colorize_disparity(const cv::Mat& words, int disparities,
                           const std::optional<DepthScale>& scale) {
  const double max_word = stereo::kSubpixelScale * (disparities - 1);
  cv::Mat grey(words.size(), CV_8UC1);
  for (int y = 0; y < words.rows; ++y) {
    const std::uint16_t* in = words.ptr<std::uint16_t>(y);
    std::uint8_t* out = grey.ptr<std::uint8_t>(y);
    for (int x = 0; x < words.cols; ++x) {
      out[x] =
          static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * in[x] / max_word), 0L, 255L));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), words == stereo::kInvalidDisparity);

  // Legend: a vertical bar (near/large disparity at the top) with labelled ticks.
  const int bar_w = 18;
  const int label_w = 64;
  const int h = std::max(words.rows, 120);
  cv::Mat canvas(h, words.cols + bar_w + label_w + 8, CV_8UC3, cv::Scalar(255, 255, 255));
  colour.copyTo(canvas(cv::Rect(0, 0, colour.cols, colour.rows)));
  const int top = 12, bottom = h - 12;
  const int bx = words.cols + 4;
  for (int y = top; y <= bottom; ++y) {
    const double t = 1.0 - static_cast<double>(y - top) / (bottom - top);
    cv::Mat one(1, 1, CV_8UC1, cv::Scalar(std::lround(255 * t)));
    cv::Mat c;
    cv::applyColorMap(one, c, cv::COLORMAP_TURBO);
    cv::line(canvas, {bx, y}, {bx + bar_w - 1, y}, cv::Scalar(c.at<cv::Vec3b>(0)));
  }
  int last_label_y = -100;  // labels closer than a text height are left out
  auto tick = [&](double disparity_px, const std::string& text) {
    const double t = disparity_px / (disparities - 1);
    if (t < 0 || t > 1) return;
    const int y = static_cast<int>(std::lround(bottom - t * (bottom - top)));
    if (std::abs(y - last_label_y) < 11) return;
    last_label_y = y;
    cv::line(canvas, {bx + bar_w, y}, {bx + bar_w + 4, y}, cv::Scalar(0, 0, 0));
    cv::putText(canvas, text, {bx + bar_w + 6, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.35,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  if (scale && scale->focal_px > 0 && scale->baseline_m > 0) {
    const double fb = scale->focal_px * scale->baseline_m;
    for (double z : {0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0})
      tick(fb / z, fmt::format("{:g} m", z));
  } else {
    for (int d = 0; d < disparities; d += disparities / 8) tick(d, fmt::format("{} px", d));
  }
  return canvas;
}

}  // namespace glasses::app

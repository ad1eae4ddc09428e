// SPDX-License-Identifier: Apache-2.0
#include "annotate.hpp"

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

namespace glasses::app {

void annotate_frame(const cv::Mat& top, const ground::ObstacleMap& map,
                    const feedback::FeedbackConfig& regions, const Annotation& a, cv::Mat& out) {
  const int w = map.labels.cols, h = map.labels.rows;
  out.create(2 * h, w, CV_8UC3);
  cv::Mat upper = out(cv::Rect(0, 0, w, h));
  if (top.channels() == 1) {
    cv::cvtColor(top, upper, cv::COLOR_GRAY2BGR);
  } else {
    top.copyTo(upper);
  }
  cv::Mat lower = out(cv::Rect(0, h, w, h));
  for (int y = 0; y < h; ++y) {
    const auto* l = map.labels.ptr<std::uint8_t>(y);
    auto* o = lower.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      switch (static_cast<ground::Label>(l[x])) {
        case ground::Label::kGround:
          o[x] = {255, 255, 255};
          break;
        case ground::Label::kObstacle:
          o[x] = {0, 0, 0};
          break;
        case ground::Label::kDropOff:
          o[x] = {200, 80, 0};
          break;
        case ground::Label::kUnknown:
          o[x] = {128, 128, 128};
          break;
        case ground::Label::kOutside:
        default:
          o[x] = {60, 60, 60};
          break;
      }
    }
  }
  const double font = std::max(0.3, w / 800.0);
  for (int i = 0; i < 3; ++i) {
    const auto& r = regions.regions[static_cast<std::size_t>(i)];
    const cv::Rect box(
        cv::Point(static_cast<int>(r.x0 * w), h + static_cast<int>(r.y0 * h)),
        cv::Point(static_cast<int>(r.x1 * w) - 1, h + static_cast<int>(r.y1 * h) - 1));
    const cv::Scalar colour =
        a.motors[static_cast<std::size_t>(i)] ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 200, 0);
    cv::rectangle(out, box, colour, std::max(1, w / 160));
  }
  if (a.center_distance_m && a.motors[1]) {
    const auto& r = regions.regions[1];
    cv::putText(out, fmt::format("{:.1f} m", *a.center_distance_m),
                {static_cast<int>(r.x0 * w) + 4,
                 h + static_cast<int>(r.y0 * h) + static_cast<int>(24 * font)},
                cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
  }
  cv::putText(out, fmt::format("ground: {}  roll {:.1f} deg", a.ground_source, a.roll_deg),
              {4, 2 * h - 6}, cv::FONT_HERSHEY_SIMPLEX, font * 0.8, cv::Scalar(0, 160, 255), 1,
              cv::LINE_AA);
}

}  // namespace glasses::app

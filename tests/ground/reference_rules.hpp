// SPDX-License-Identifier: Apache-2.0
// The ground stage's rules written out pixel by pixel, the references that the confidence, the
// rotation and their SIMD kernels are checked against (test_confidence, test_parts, test_kernels).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <opencv2/core.hpp>

#include "glasses/ground/confidence.hpp"
#include "glasses/ground/vdisparity.hpp"

namespace glasses::ground::test_reference {

/// The confidence's definition: share of the valid samples (at least kMinSupportSamples) that lie
/// within the tolerance (widened by the row slope per row of offset), times 255, rounded; 0 for
/// invalid or outside pixels.
inline std::uint8_t reference_confidence(const cv::Mat& d, int u, int v, const SupportWindow& w) {
  const std::uint16_t x = d.at<std::uint16_t>(v, u);
  if (x == 0 || x == kOutsideWord) return 0;
  const int n = w.radius_px / w.step_px;
  int support = 0, valid = 0;
  for (int j = -n; j <= n; ++j) {
    const int tol = w.tolerance_words +
                    static_cast<int>(std::lround(std::abs(j * w.step_px) * w.row_slope_words));
    for (int i = -n; i <= n; ++i) {
      const int uu = u + i * w.step_px, vv = v + j * w.step_px;
      if (uu < 0 || vv < 0 || uu >= d.cols || vv >= d.rows) continue;
      const std::uint16_t y = d.at<std::uint16_t>(vv, uu);
      if (y == kOutsideWord || y == 0) continue;
      ++valid;
      if (std::abs(int(x) - int(y)) <= tol) ++support;
    }
  }
  return static_cast<std::uint8_t>(
      255.0f * float(support) / float(std::max(valid, kMinSupportSamples)) + 0.5f);
}

/// The rotation's definition: 16.16 fixed point stepped along the row, kOutsideWord where the
/// source falls outside.
inline void reference_rotation(const cv::Mat& src, cv::Mat& dst, double angle, double cx,
                               double cy) {
  const double c = std::cos(angle), s = std::sin(angle);
  const auto fix = [](double x) { return static_cast<std::int32_t>(std::lround(x * 65536.0)); };
  const std::int32_t dx = fix(c), dy = fix(s);
  for (int v = 0; v < src.rows; ++v) {
    std::int32_t x = fix(cx + c * (0 - cx) - s * (v - cy) + 0.5);
    std::int32_t y = fix(cy + s * (0 - cx) + c * (v - cy) + 0.5);
    for (int u = 0; u < src.cols; ++u, x += dx, y += dy) {
      const int sx = x >> 16, sy = y >> 16;
      dst.at<std::uint16_t>(v, u) = sx >= 0 && sy >= 0 && sx < src.cols && sy < src.rows
                                        ? src.at<std::uint16_t>(sy, sx)
                                        : kOutsideWord;
    }
  }
}

}  // namespace glasses::ground::test_reference

// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/confidence.hpp"

#include <algorithm>
#include <cstring>

#include "glasses/ground/vdisparity.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::ground {

void DisparityConfidence::compute(const cv::Mat& disp, int row_begin, const SupportWindow& win,
                                  cv::Mat& conf) {
  if (disp.type() != CV_16UC1 || disp.empty()) {
    throw Error("disparity confidence: the disparity must be a non-empty CV_16UC1 frame");
  }
  if (win.radius_px < 1 || win.step_px < 1 || win.step_px > win.radius_px ||
      win.side() * win.side() > 255 || win.tolerance_words < 0 ||
      !(win.row_slope_words >= 0.0 && win.row_slope_words <= 64.0)) {
    throw Error(
        "disparity confidence: the window needs radius >= 1, step in [1, radius], at most "
        "255 samples, a tolerance >= 0 and a row slope in [0, 64] words");
  }
  const int w = disp.cols, h = disp.rows;
  const int r = win.radius_px, step = win.step_px, n = r / step;
  const int reach = n * step;  // the farthest sample (<= r)
  row_begin = std::clamp(row_begin, 0, h);
  conf.create(h, w, CV_8UC1);
  for (int v = 0; v < row_begin; ++v) std::memset(conf.ptr<std::uint8_t>(v), 0, w);
  if (row_begin == h) return;

  // Padded copy of the rows the windows read: [row_begin - reach, h) of the frame, kOutsideWord
  // beyond the image so that those samples count as out of the frame.
  const int first = std::max(row_begin - reach, 0);
  const int pw = w + 2 * reach;
  const int prows = (h - first) + 2 * reach;
  padded_.resize(static_cast<std::size_t>(pw) * static_cast<std::size_t>(prows));
  counts_.resize(static_cast<std::size_t>(w));
  std::fill(padded_.begin(), padded_.end(), kOutsideWord);
  for (int v = first; v < h; ++v) {
    std::uint16_t* dst = padded_.data() + static_cast<std::ptrdiff_t>(v - first + reach) * pw;
    std::memcpy(dst + reach, disp.ptr<std::uint16_t>(v), sizeof(std::uint16_t) * w);
  }

  for (int v = row_begin; v < h; ++v) {
    const std::uint16_t* __restrict p =
        padded_.data() + static_cast<std::ptrdiff_t>(v - first + reach) * pw + reach;
    // One 16-bit counter per column: the agreeing samples in the low byte, the valid samples in
    // the high byte (at most 225 each), so that the loop streams one accumulator.
    std::uint16_t* __restrict acc = counts_.data();
    std::memset(acc, 0, sizeof(std::uint16_t) * w);
    for (int j = -n; j <= n; ++j) {
      const std::uint16_t* row = p + static_cast<std::ptrdiff_t>(j * step) * pw;
      // The tolerance of this row of samples: wider by the expected change of a surface's
      // disparity over |j step| rows.
      const auto tol = static_cast<std::uint16_t>(
          std::min(win.tolerance_words +
                       static_cast<int>(std::lround(std::abs(j * step) * win.row_slope_words)),
                   0x7FFF));
      for (int i = -n; i <= n; ++i) {
        const std::uint16_t* __restrict q = row + i * step;
        for (int u = 0; u < w; ++u) {
          const std::uint16_t x = p[u], y = q[u];
          const auto diff = static_cast<std::uint16_t>(x > y ? x - y : y - x);
          const auto valid = static_cast<std::uint16_t>((y != 0) & (y != kOutsideWord));
          const auto agree = static_cast<std::uint16_t>((diff <= tol) & valid);
          acc[u] = static_cast<std::uint16_t>(acc[u] + (agree | (valid << 8)));
        }
      }
    }
    std::uint8_t* __restrict out = conf.ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      const std::uint16_t x = p[u];
      const int support = acc[u] & 0xFF, samples = std::max(acc[u] >> 8, kMinSupportSamples);
      const float share = static_cast<float>(support) / static_cast<float>(samples);
      const bool valid = x != 0 && x != kOutsideWord;
      out[u] = valid ? static_cast<std::uint8_t>(255.0f * share + 0.5f) : 0;
    }
  }
}

}  // namespace glasses::ground

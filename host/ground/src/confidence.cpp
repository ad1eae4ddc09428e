// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/confidence.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "glasses/ground/vdisparity.hpp"
#include "glasses/stereo/error.hpp"
#include "ground_kernels.hpp"

namespace glasses::ground {

namespace {

/// The share as the output byte: round(255 * support / max(samples, kMinSupportSamples)).
inline std::uint8_t share_byte(int support, int samples) {
  const float share =
      static_cast<float>(support) / static_cast<float>(std::max(samples, kMinSupportSamples));
  return static_cast<std::uint8_t>(255.0f * share + 0.5f);
}

/// dst[u] = src[u], invalid words (0) as kOutsideWord; nonzero when a valid word + 1 > limit.
std::uint16_t copy_row(const std::uint16_t* __restrict src, std::uint16_t* __restrict dst,
                       std::uint16_t limit, int w) {
  std::uint16_t above = 0;
  for (int u = 0; u < w; ++u) {
    const std::uint16_t x = src[u];
    dst[u] = static_cast<std::uint16_t>(x | -static_cast<std::uint16_t>(x == 0));
    above |= static_cast<std::uint16_t>(static_cast<std::uint16_t>(x + 1) > limit);
  }
  return above;
}

/// out[u] = share_byte(agree[u], samples[u]) where p[u] is valid, else 0; written so that the
/// loop vectorises (the same float operations as share_byte).
void share_row(const std::uint16_t* __restrict p, const std::uint16_t* __restrict agree,
               const std::uint16_t* __restrict samples, std::uint8_t* __restrict out, int w) {
  for (int u = 0; u < w; ++u) {
    const auto support = static_cast<float>(agree[u]);
    const int count = samples[u];
    const auto denominator = static_cast<float>(count < 4 ? 4 : count);
    const int byte = static_cast<int>(255.0f * (support / denominator) + 0.5f);
    const int keep = -static_cast<int>(p[u] != kOutsideWord);
    out[u] = static_cast<std::uint8_t>(byte & keep);
  }
}
static_assert(kMinSupportSamples == 4, "share_row's denominator");

}  // namespace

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
  const int step = win.step_px, n = win.radius_px / step;
  const int reach = n * step;  // the farthest sample (<= r)
  row_begin = std::clamp(row_begin, 0, h);
  conf.create(h, w, CV_8UC1);
  for (int v = 0; v < row_begin; ++v) std::memset(conf.ptr<std::uint8_t>(v), 0, w);
  if (row_begin == h) return;

  // The tolerance of each row offset j of samples: wider by the expected change of a surface's
  // disparity over |j step| rows.
  tolerance_.resize(static_cast<std::size_t>(n) + 1);
  for (int j = 0; j <= n; ++j) {
    tolerance_[static_cast<std::size_t>(j)] = static_cast<std::uint16_t>(std::min(
        win.tolerance_words + static_cast<int>(std::lround(j * step * win.row_slope_words)),
        0x7FFF));
  }

  // Padded copy of the rows the windows read: [row_begin - reach, h) of the frame, kOutsideWord
  // beyond the image. Invalid words (0) become kOutsideWord too, so that every sample that does
  // not count is one value, farther than any tolerance from every valid word (checked below).
  // kernels::kSlack words after the last row: the kernel reads whole vectors.
  const int first = std::max(row_begin - reach, 0);
  const int pw = w + 2 * reach;
  const int prows = (h - first) + 2 * reach;
  const std::size_t cells =
      static_cast<std::size_t>(pw) * static_cast<std::size_t>(prows) + kernels::kSlack;
  // Room for a window of every row (row_begin 0), so that a first row that moves from frame to
  // frame (the far region follows the fitted plane) never grows the buffers: no allocation after
  // the first frame of a size.
  const std::size_t most =
      static_cast<std::size_t>(pw) * static_cast<std::size_t>(h + 2 * reach) + kernels::kSlack;
  padded_.reserve(most);
  padded_.resize(cells);
  std::fill(padded_.begin(), padded_.end(), kOutsideWord);
  // A valid word w with w + tolerance >= kOutsideWord (w + 1 > limit, with kOutsideWord + 1 = 0).
  const auto limit =
      static_cast<std::uint16_t>(kOutsideWord - tolerance_[static_cast<std::size_t>(n)]);
  std::uint16_t near_outside = 0;
  for (int v = first; v < h; ++v) {
    near_outside |= copy_row(
        disp.ptr<std::uint16_t>(v),
        padded_.data() + static_cast<std::ptrdiff_t>(v - first + reach) * pw + reach, limit, w);
  }
  if (near_outside != 0) {
    // Valid words so large that kOutsideWord would lie within a tolerance of them: sample by
    // sample (the definition; never with the engines' words, which stay below 8 x 1024).
    compute_per_sample(disp, row_begin, win, conf);
    return;
  }

  // Per output row, the agreeing and the valid samples of each pixel's window, all samples in
  // registers (kernels::confidence_counts, SIMD): a sample that does not count is kOutsideWord,
  // which no valid word agrees with (checked above), so agreement needs no validity test; p
  // agrees with itself.
  agree_.resize(static_cast<std::size_t>(w) + kernels::kSlack);
  counts_.resize(static_cast<std::size_t>(w) + kernels::kSlack);
  for (int v = row_begin; v < h; ++v) {
    const std::uint16_t* p =
        padded_.data() + static_cast<std::ptrdiff_t>(v - first + reach) * pw + reach;
    kernels::confidence_counts(p, pw, w, n, step, tolerance_.data(), agree_.data(), counts_.data());
    share_row(p, agree_.data(), counts_.data(), conf.ptr<std::uint8_t>(v), w);
  }
}

void DisparityConfidence::compute_per_sample(const cv::Mat& disp, int row_begin,
                                             const SupportWindow& win, cv::Mat& conf) {
  const int w = disp.cols, h = disp.rows;
  const int step = win.step_px, n = win.radius_px / step;
  const int reach = n * step;
  const int first = std::max(row_begin - reach, 0);
  const int pw = w + 2 * reach;
  const int prows = (h - first) + 2 * reach;
  padded_.reserve(static_cast<std::size_t>(pw) * static_cast<std::size_t>(h + 2 * reach));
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
    // the high byte (at most 225 each).
    std::uint16_t* __restrict acc = counts_.data();
    std::memset(acc, 0, sizeof(std::uint16_t) * w);
    for (int j = -n; j <= n; ++j) {
      const std::uint16_t* row = p + static_cast<std::ptrdiff_t>(j * step) * pw;
      const std::uint16_t tol = tolerance_[static_cast<std::size_t>(std::abs(j))];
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
      const bool valid = x != 0 && x != kOutsideWord;
      out[u] = valid ? share_byte(acc[u] & 0xFF, acc[u] >> 8) : 0;
    }
  }
}

}  // namespace glasses::ground

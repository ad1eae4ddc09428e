// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/roll.hpp"

#include <hwy/cache_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "glasses/ground/obstacle_map.hpp"
#include "glasses/ground/vdisparity.hpp"
#include "glasses/stereo/error.hpp"
#include "ground_kernels.hpp"

namespace glasses::ground {

namespace {
constexpr double kFix = 65536.0;
inline std::int32_t to_fix(double x) {
  return static_cast<std::int32_t>(std::lround(x * kFix));
}
}  // namespace

void rotate_disparity(const cv::Mat& src, cv::Mat& dst, double angle_rad, double cx, double cy,
                      int row_begin) {
  if (src.type() != CV_16UC1 || dst.type() != CV_16UC1 || src.size() != dst.size() ||
      src.data == dst.data) {
    throw Error("rotate_disparity: need distinct CV_16UC1 frames of the same size");
  }
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  const int w = src.cols, h = src.rows;
  const std::int32_t dx_u = to_fix(c), dy_u = to_fix(s);
  const auto* base = src.ptr<std::uint16_t>(0);
  const auto stride = static_cast<std::ptrdiff_t>(src.step1());
  // Words readable from base: the last row ends at its width.
  const auto elements = static_cast<std::size_t>((h - 1) * stride + w);
  // Source x = cx + c (u - cx) - s (v - cy), y = cy + s (u - cx) + c (v - cy); +0.5 for rounding.
  // Along a row x and y are linear in u (exact integer steps), so the columns whose source lies
  // inside the frame are one interval, found from both ends; those are copied without bounds
  // checks, in tiles of kTile x kTile pixels so that the source pixels a tile reads (a rotated
  // square) stay in the cache (row by row, a rotated row crosses a hundred source rows).
  constexpr int kTile = 64;
  std::array<std::int32_t, kTile> x0{}, y0{};
  std::array<int, kTile> begin{}, end{};
  for (int band = std::clamp(row_begin, 0, h); band < h; band += kTile) {
    const int rows = std::min(kTile, h - band);
    for (int k = 0; k < rows; ++k) {
      const int v = band + k;
      const std::int32_t x = to_fix(cx + c * (0 - cx) - s * (v - cy) + 0.5);
      const std::int32_t y = to_fix(cy + s * (0 - cx) + c * (v - cy) + 0.5);
      const auto inside = [&](int u) {
        const int sx = (x + u * dx_u) >> 16, sy = (y + u * dy_u) >> 16;  // arithmetic: floor
        return static_cast<unsigned>(sx) < static_cast<unsigned>(w) &&
               static_cast<unsigned>(sy) < static_cast<unsigned>(h);
      };
      int u0 = 0;
      while (u0 < w && !inside(u0)) ++u0;
      int u1 = w;
      while (u1 > u0 && !inside(u1 - 1)) --u1;
      std::uint16_t* out = dst.ptr<std::uint16_t>(v);
      std::fill(out, out + u0, kOutsideWord);
      std::fill(out + u1, out + w, kOutsideWord);
      x0[static_cast<std::size_t>(k)] = x;
      y0[static_cast<std::size_t>(k)] = y;
      begin[static_cast<std::size_t>(k)] = u0;
      end[static_cast<std::size_t>(k)] = u1;
    }
    for (int tile = 0; tile < w; tile += kTile) {
      for (int k = 0; k < rows; ++k) {
        const auto i = static_cast<std::size_t>(k);
        const int u0 = std::max(begin[i], tile), u1 = std::min(end[i], tile + kTile);
        // The input is read from memory here first (a rotated square per tile, whose rows the
        // hardware prefetcher does not follow): the next tile's source of this row, ahead.
        const int next = tile + kTile;
        if (next >= begin[i] && next < end[i]) {
          const std::ptrdiff_t at =
              static_cast<std::ptrdiff_t>((y0[i] + next * dy_u) >> 16) * stride +
              ((x0[i] + next * dx_u) >> 16);
          hwy::Prefetch(base + at);
          if (at + kTile / 2 < static_cast<std::ptrdiff_t>(elements)) {
            hwy::Prefetch(base + at + kTile / 2);
          }
        }
        if (u0 >= u1) continue;
        // out[u] = base[(y >> 16) stride + (x >> 16)], x and y stepping by dx_u, dy_u (SIMD
        // permutes or gathers: kernels::rotate_segment).
        kernels::rotate_segment(base, stride, elements, dst.ptr<std::uint16_t>(band + k), u0, u1,
                                x0[i] + u0 * dx_u, y0[i] + u0 * dy_u, dx_u, dy_u);
      }
    }
  }
}

RollEstimator::RollEstimator(int width, int height, int max_word, double cx, double cy)
    : width_(width), height_(height), max_word_(max_word), cx_(cx), cy_(cy) {
  hist_.assign(static_cast<std::size_t>(max_word), 0);
  col_sum_.assign(width, 0);
  col_count_.assign(width, 0);
  map_x_.assign(width, 0.0);
  map_y_.assign(width, 0.0);
  row_votes_.assign(static_cast<std::size_t>(width) / 2 + 1, 0);
  points_.reserve(width);
  estimator_.reserve(width);
}

void RollEstimator::estimate(const cv::Mat& disp, const cv::Mat& prev_labels, double prev_roll,
                             const RollConfig& cfg, Rng& rng, RollResult& out) {
  out = RollResult{};
  std::fill(hist_.begin(), hist_.end(), 0u);
  const unsigned limit = static_cast<unsigned>(max_word_ - 1);
  const int mode_top =
      std::clamp(static_cast<int>(std::lround(cfg.mode_top_fraction * height_)), 0, height_);
  const int mode_bottom = std::clamp(
      static_cast<int>(std::lround(cfg.mode_bottom_fraction * height_)), mode_top, height_);

  // 1. Mode of disparity in the regions most likely to be ground.
  std::int64_t votes = 0;
  if (!prev_labels.empty() && prev_labels.size() == disp.size()) {
    // Previous ground pixels, mapped from the previous compensated frame (every second pixel).
    const double c = std::cos(-prev_roll), s = std::sin(-prev_roll);
    const double ox = cx_, oy = cy_;
    // The vote is branch-free: ground or not is data, not a pattern the branch predictor learns.
    // The source of (u, v) is floor(ox + c (u - ox) - s (v - oy) + 0.5) and floor(oy + s (u -
    // ox) + c (v - oy) + 0.5), evaluated left to right; the column terms ox + c (u - ox) and
    // oy + s (u - ox) are the same doubles for every row (tabled once per frame), and floor is
    // the truncation corrected for negative values (exact for the coordinates here, far below
    // 2^31), which needs no library call on a baseline x86-64 target.
    const auto ground = static_cast<std::uint8_t>(Label::kGround);
    for (int u = 0; u < width_; u += 2) {
      map_x_[static_cast<std::size_t>(u)] = ox + c * (u - ox);
      map_y_[static_cast<std::size_t>(u)] = oy + s * (u - ox);
    }
    const auto floor_int = [](double x) {
      const int t = static_cast<int>(x);
      return t - static_cast<int>(static_cast<double>(t) > x);
    };
    const std::uint8_t* labels = prev_labels.ptr<std::uint8_t>(0);
    const auto label_step = static_cast<std::ptrdiff_t>(prev_labels.step1());
    for (int v = mode_top; v < mode_bottom; v += 2) {
      const std::uint16_t* p = disp.ptr<std::uint16_t>(v);
      const double row_x = s * (v - oy), row_y = c * (v - oy);
      std::uint16_t* row_votes = row_votes_.data();
      std::size_t n = 0;
      for (int u = 0; u < width_; u += 2) {
        const unsigned w = p[u];
        const unsigned valid = w - 1u < limit ? 1u : 0u;
        const int lu = floor_int(map_x_[static_cast<std::size_t>(u)] - row_x + 0.5);
        const int lv = floor_int(map_y_[static_cast<std::size_t>(u)] + row_y + 0.5);
        const unsigned inside =
            (static_cast<unsigned>(lu) < static_cast<unsigned>(width_) ? 1u : 0u) &
            (static_cast<unsigned>(lv) < static_cast<unsigned>(height_) ? 1u : 0u);
        // Outside: the label at (0, 0), never counted. The row's votes are gathered first (the
        // word kept when it votes) and counted after the row: no store to the histogram per
        // pixel that does not vote.
        const auto keep = -static_cast<int>(inside);
        const std::ptrdiff_t at = static_cast<std::ptrdiff_t>(lv & keep) * label_step + (lu & keep);
        const unsigned vote = valid & inside & (labels[at] == ground ? 1u : 0u);
        row_votes[n] = static_cast<std::uint16_t>(w);
        n += vote;
      }
      for (std::size_t k = 0; k < n; ++k) ++hist_[row_votes[k]];
      votes += static_cast<std::int64_t>(n);
    }
    out.mode_from_previous = votes >= cfg.min_mode_pixels / 4;  // a quarter of the pixels sampled
    if (!out.mode_from_previous) std::fill(hist_.begin(), hist_.end(), 0u);
  }
  if (!out.mode_from_previous) {
    // Fixed areas side by side, each pixel a vote into one histogram.
    const int areas = std::max(cfg.mode_areas, 1);
    for (int k = 0; k < areas; ++k) {
      const int u0 = (k * width_) / areas + width_ / (8 * areas);
      const int u1 = ((k + 1) * width_) / areas - width_ / (8 * areas);
      for (int v = mode_top; v < mode_bottom; v += 2) {
        const std::uint16_t* p = disp.ptr<std::uint16_t>(v);
        for (int u = u0; u < u1; u += 2) {
          const unsigned w = p[u];
          if (w - 1u < limit) ++hist_[w];
        }
      }
    }
  }
  // Mode of the histogram smoothed by a box of +-band.
  const int band = std::max(0, static_cast<int>(std::lround(cfg.band_px * 8)));
  std::int64_t run = 0;
  std::int64_t best = -1;
  int mode = 0;
  for (int w = 1; w < max_word_ + band; ++w) {
    if (w < max_word_) run += hist_[w];
    if (w - 2 * band - 1 >= 1) run -= hist_[w - 2 * band - 1];
    const int centre = w - band;
    if (centre >= 1 && centre < max_word_ && run > best) {
      best = run;
      mode = centre;
    }
  }
  if (best <= 0) return;
  out.mode_px = mode / 8.0;

  // 2. Band of points near the mode: per column the mean row.
  std::fill(col_sum_.begin(), col_sum_.end(), 0);
  std::fill(col_count_.begin(), col_count_.end(), 0);
  const int lo = mode - band;
  const unsigned span = static_cast<unsigned>(2 * band);
  const int scan_top =
      std::clamp(static_cast<int>(std::lround(cfg.scan_top_fraction * height_)), 0, height_);
  // For the pixels of rows [scan_top, height) with w - lo in [0, span]: col_sum_[u] += v and
  // ++col_count_[u] (SIMD, columns in registers over all rows: kernels::band_rows).
  kernels::band_rows(disp.ptr<std::uint16_t>(0), static_cast<std::ptrdiff_t>(disp.step1()),
                     scan_top, height_, width_, lo, span, col_sum_.data(), col_count_.data());
  points_.clear();
  const int max_count = cfg.max_column_count > 0 ? cfg.max_column_count : height_;
  for (int u = 0; u < width_; ++u) {
    if (col_count_[u] >= std::max(cfg.min_column_count, 1) && col_count_[u] <= max_count) {
      // Unit weights: every column counts once, however many band pixels it has.
      points_.push_back(
          {static_cast<double>(u), static_cast<double>(col_sum_[u]) / col_count_[u], 1.0});
    }
  }
  out.columns = static_cast<int>(points_.size());

  // 3. Robust fit of the row trend across columns.
  LineModel model;
  model.min_dx = cfg.min_dx;
  const double smax = std::tan(cfg.max_deg * std::numbers::pi / 180.0);
  model.slope_min = -smax;
  model.slope_max = smax;
  if (!estimator_.estimate(model, points_, cfg.ransac, rng, out.fit)) return;
  if (out.fit.inliers < cfg.min_columns || !model.plausible(out.fit.params)) return;
  out.found = true;
  out.roll_rad = std::atan(out.fit.params[0]);
}

}  // namespace glasses::ground

// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/vdisparity.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "glasses/stereo/error.hpp"
#include "ground_kernels.hpp"

namespace glasses::ground {

VDisparity::VDisparity(int rows, int max_word, int bin_shift)
    : rows_(rows), max_word_(max_word), shift_(bin_shift) {
  if (rows < 1 || max_word < 2 || max_word > 0xFFFF || bin_shift < 0 || bin_shift > 3) {
    throw Error("v-disparity: bad size (rows >= 1, max_word in [2, 65535], bin_shift in [0, 3])");
  }
  bins_ = ((max_word - 1) >> shift_) + 1;
  hist_.assign(static_cast<std::size_t>(rows_) * bins_, 0);
  spare_.assign(3 * static_cast<std::size_t>(bins_), 0);
  valid_.assign(rows_, 0);
  bin_lo_.assign(rows_, 0);
  bin_hi_.assign(rows_, 0);
}

std::size_t VDisparity::max_points(int rows, int width, int bins, int min_count, int radius) {
  // Every pixel adds to 2 radius + 1 smoothed cells; cells lie in [lo - radius, hi + radius).
  const int r = std::max(radius, 0);
  const std::size_t per_row = std::min<std::size_t>(
      static_cast<std::size_t>(bins + 2 * r), static_cast<std::size_t>(width) * (2 * r + 1) /
                                                  static_cast<std::size_t>(std::max(min_count, 1)));
  return static_cast<std::size_t>(rows) * per_row;
}

void VDisparity::compute(const cv::Mat& disparity, int row_begin, int row_end) {
  if (disparity.type() != CV_16UC1 || disparity.rows != rows_) {
    throw Error("v-disparity: frame must be CV_16UC1 with the configured number of rows");
  }
  row_begin_ = std::clamp(row_begin, 0, rows_);
  row_end_ = std::clamp(row_end, row_begin_, rows_);
  const unsigned limit = static_cast<unsigned>(max_word_ - 1);  // valid words are 1..max_word-1
  const int width = disparity.cols;
  for (int v = row_begin_; v < row_end_; ++v) {
    std::uint16_t* h = hist_.data() + static_cast<std::size_t>(v) * bins_;
    std::memset(h, 0, sizeof(std::uint16_t) * bins_);
    const std::uint16_t* p = disparity.ptr<std::uint16_t>(v);
    // The number and range of the valid words (SIMD: kernels::valid_range), then four partial
    // histograms (pixels u mod 4), summed at the end: neighbouring pixels of the ground hit the
    // same bin, and one histogram would wait for each increment to be stored. Counts are
    // integers: the sum is the one histogram exactly (the spare ones are zero between rows:
    // cleared over the occupied bins).
    int valid = 0;
    unsigned lo = 0, hi = 0;
    kernels::valid_range(p, width, limit, valid, lo, hi);
    std::uint16_t* parts[4] = {h, spare_.data(), spare_.data() + bins_, spare_.data() + 2 * bins_};
    const int shift = shift_;
    const auto add = [&](std::uint16_t* part, unsigned w) {
      if (w - 1u < limit) ++part[w >> shift];
    };
    int u = 0;
    for (; u + 4 <= width; u += 4) {
      add(parts[0], p[u]);
      add(parts[1], p[u + 1]);
      add(parts[2], p[u + 2]);
      add(parts[3], p[u + 3]);
    }
    for (; u < width; ++u) add(parts[0], p[u]);
    if (valid > 0) {
      for (unsigned b = lo >> shift_; b <= (hi >> shift_); ++b) {
        h[b] = static_cast<std::uint16_t>(h[b] + parts[1][b] + parts[2][b] + parts[3][b]);
        parts[1][b] = parts[2][b] = parts[3][b] = 0;
      }
    }
    valid_[v] = valid;
    bin_lo_[v] = valid ? static_cast<int>(lo >> shift_) : 0;
    bin_hi_[v] = valid ? static_cast<int>(hi >> shift_) + 1 : 0;
  }
}

void VDisparity::extract(int min_count, double fraction, int radius, bool peaks_only,
                         std::vector<WeightedPoint>& points) const {
  points.clear();
  const int r = std::max(radius, 0);
  const double step = static_cast<double>(1 << shift_) / 8.0;  // bin width in px
  for (int v = row_begin_; v < row_end_; ++v) {
    const int need = std::max(min_count, static_cast<int>(std::ceil(fraction * valid_[v])));
    if (valid_[v] < need) continue;
    const std::uint16_t* h = row(v);
    const int lo = bin_lo_[v], hi = bin_hi_[v];  // occupied bins [lo, hi)
    // Sliding sums over bins [b - r, b + r]: count s and first moment m (bin index weighted).
    auto at = [&](int b) -> std::int64_t { return (b >= lo && b < hi) ? h[b] : 0; };
    // Smoothed cells b in [lo - r, hi + r); the window of b = lo - r - 1 is empty.
    std::int64_t s = 0, m = 0;
    std::int64_t prev = 0;  // smoothed count of b - 1
    // Smoothed counts of b and b + 1 (b + 1 needed for the peak test).
    auto advance = [&](int b, std::int64_t& cs, std::int64_t& cm) {  // window b-1 -> b
      cs += at(b + r) - at(b - 1 - r);
      cm += at(b + r) * (b + r) - at(b - 1 - r) * (b - 1 - r);
    };
    advance(lo - r, s, m);
    for (int b = lo - r; b < hi + r; ++b) {
      std::int64_t ns = s, nm = m;
      advance(b + 1, ns, nm);
      if (s >= need && (!peaks_only || (s > prev && s >= ns))) {
        const double centre = static_cast<double>(m) / static_cast<double>(s);  // bin units
        points.push_back(
            {static_cast<double>(v), bin_centre_px(0) + centre * step, static_cast<double>(s)});
      }
      prev = s;
      s = ns;
      m = nm;
    }
  }
}

}  // namespace glasses::ground

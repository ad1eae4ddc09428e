// SPDX-License-Identifier: Apache-2.0
// v-disparity histogram of a disparity frame over a row range, and the weighted points it hands to
// the ground-line fit (docs/ground.md, "v-disparity").
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "glasses/ground/robust.hpp"

namespace glasses::ground {

/// Word value marking pixels of a rotated frame that fall outside the source image.
inline constexpr std::uint16_t kOutsideWord = 0xFFFF;

class VDisparity {
 public:
  /// rows: image height; max_word: words >= max_word are ignored (with 0 and kOutsideWord);
  /// bin_shift: a bin holds 2^bin_shift words, i.e. 2^bin_shift / 8 px (0..3).
  VDisparity(int rows, int max_word, int bin_shift);

  /// Histogram of rows [row_begin, row_end) of a CV_16UC1 frame. Other rows are left untouched.
  void compute(const cv::Mat& disparity, int row_begin, int row_end);

  /// Appends to `points` (cleared first) one point per cell of rows [row_begin, row_end) with
  /// count >= max(min_count, fraction * valid pixels of the row): x = row, y = bin centre in
  /// pixels, w = count. `points` must have capacity (see max_points) to stay allocation-free.
  void extract(int min_count, double fraction, std::vector<WeightedPoint>& points) const {
    extract(min_count, fraction, 0, false, points);
  }
  /// As above on the histogram smoothed along each row by a box of +-radius bins: a cell's count
  /// is the sum of its 2 radius + 1 neighbouring bins, its y the centroid of those bins. With
  /// peaks_only, only cells whose smoothed count is a local maximum of the row become points (one
  /// point per mode of the row instead of one per bin of a mode spread by noise).
  void extract(int min_count, double fraction, int radius, bool peaks_only,
               std::vector<WeightedPoint>& points) const;

  int bins() const { return bins_; }
  int bin_shift() const { return shift_; }
  /// Disparity in pixels of the centre of a bin.
  double bin_centre_px(int bin) const {
    return (static_cast<double>(bin << shift_) + 0.5 * ((1 << shift_) - 1)) / 8.0;
  }
  const std::uint16_t* row(int v) const {
    return hist_.data() + static_cast<std::size_t>(v) * bins_;
  }
  int valid_in_row(int v) const { return valid_[v]; }
  int row_begin() const { return row_begin_; }
  int row_end() const { return row_end_; }
  /// Upper bound of the points extract() can hand out with min_count >= 1 for an image width and a
  /// smoothing radius.
  static std::size_t max_points(int rows, int width, int bins, int min_count, int radius = 0);

 private:
  int rows_;
  int max_word_;
  int shift_;
  int bins_;
  int row_begin_ = 0;
  int row_end_ = 0;
  std::vector<std::uint16_t> hist_;   // rows x bins
  std::vector<std::uint16_t> spare_;  // 3 x bins: three more partial histograms of a row
  std::vector<int> valid_;
  std::vector<int> bin_lo_, bin_hi_;  // occupied bin range per row
};

}  // namespace glasses::ground

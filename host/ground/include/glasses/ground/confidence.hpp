// SPDX-License-Identifier: Apache-2.0
// Per-pixel confidence of a disparity frame from the disparity words alone (docs/ground.md,
// "Confidence"): whether the neighbourhood of a pixel supports its disparity.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace glasses::ground {

/// Sampling of the support window: the samples (p.u + i step, p.v + j step) for
/// |i|, |j| <= radius / step, p itself included.
struct SupportWindow {
  int radius_px = 4;        ///< half size of the window; 0: confidence off
  int step_px = 2;          ///< distance between samples (1: every pixel of the window)
  int tolerance_words = 8;  ///< a sample on p's row supports p when |w(q) - w(p)| <= this (1/8 px)
  /// The tolerance grows by this many words per row of vertical offset: a sample dy rows away
  /// supports p when |w(q) - w(p)| <= tolerance_words + round(|dy| row_slope_words). The obstacle
  /// map passes the ground line's slope (8 |a|), so that a surface whose disparity changes from
  /// row to row (the ground: 0.03 px per row on the glasses, 0.33 px on KITTI) supports itself.
  double row_slope_words = 0.0;

  /// Samples per row or column of the window.
  [[nodiscard]] int side() const { return 2 * (radius_px / step_px) + 1; }
};

/// Fewer valid samples than this in a window count as this many (the missing ones disagree), so
/// that an isolated valid pixel among holes (a stray match on a plain floor) is not trusted.
inline constexpr int kMinSupportSamples = 4;

/// Local support of each valid disparity: among the valid samples of a window around p (p
/// included; invalid, kOutsideWord and beyond-the-image samples do not count), the share that agree
/// with p's disparity within the tolerance, with at least kMinSupportSamples in the denominator.
/// Wrong matches on weak texture disagree with their neighbours; a surface (ground, the face of an
/// obstacle) agrees with itself within the engines' sub-pixel noise (docs/ground.md, "Confidence":
/// 10 %/90 % error quantiles of right pixels -0.5/+0.4 px on the standard walks, -0.75/+0.6 px on
/// noisy tiles, hence the 1 px tolerance). Holes do not lower the support of a valid pixel, so
/// sparse but consistent data (LiDAR ground truth) keeps it.
///
/// The input is what the link carries: CV_16UC1 words = round(8 d), 0 invalid, kOutsideWord
/// (0xFFFF) outside the frame after the roll rotation. Allocation-free after the first call of a
/// size. Cost: a SIMD kernel (Highway, dispatched at run time: glasses/ground/kernels.hpp) counts
/// a row's agreeing and valid samples with the whole window in registers; words within the
/// largest tolerance of kOutsideWord (never the engines') take the sample-by-sample loop. Both
/// give the definition's bytes exactly on every target (test_ground, DisparityConfidence.*).
class DisparityConfidence {
 public:
  /// confidence: CV_8UC1 of the disparity's size (created when needed). Rows >= row_begin hold
  /// round(255 * agreeing / max(valid samples, kMinSupportSamples)) for valid pixels and 0 for
  /// invalid or outside ones;
  /// rows above row_begin are 0. Rows above row_begin still serve as samples. window.radius_px
  /// must be >= 1 and window.step_px in [1, radius_px]; window.side()^2 <= 255,
  /// tolerance_words >= 0 and row_slope_words in [0, 64].
  void compute(const cv::Mat& disparity, int row_begin, const SupportWindow& window,
               cv::Mat& confidence);

 private:
  /// The definition sample by sample (words within the largest tolerance of kOutsideWord).
  void compute_per_sample(const cv::Mat& disparity, int row_begin, const SupportWindow& window,
                          cv::Mat& confidence);

  std::vector<std::uint16_t> padded_;     // (rows + 2r) x (width + 2r), kOutsideWord around
  std::vector<std::uint16_t> counts_;     // valid samples per column of the current row
  std::vector<std::uint16_t> agree_;      // agreeing samples per column of the current row
  std::vector<std::uint16_t> tolerance_;  // per row offset of samples, 0 .. radius / step
};

}  // namespace glasses::ground

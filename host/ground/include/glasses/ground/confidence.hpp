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
  int tolerance_words = 2;  ///< a sample supports p when |w(q) - w(p)| <= this (1/8 px words)

  /// Samples per row or column of the window.
  [[nodiscard]] int side() const { return 2 * (radius_px / step_px) + 1; }
};

/// Local support of each valid disparity: among the samples of a window around p that lie in the
/// frame (not kOutsideWord, not beyond the image), the share that are valid and within a small
/// tolerance of p's disparity. That is the share of agreeing samples times the window's valid
/// density: wrong matches on weak texture disagree with their neighbours and sit among invalid
/// pixels; a surface (ground, the face of an obstacle) agrees with itself.
///
/// The input is what the link carries: CV_16UC1 words = round(8 d), 0 invalid, kOutsideWord
/// (0xFFFF) outside the frame after the roll rotation. Allocation-free after the first call of a
/// size; the inner loops are plain 16-bit loops the compiler vectorises.
class DisparityConfidence {
 public:
  /// confidence: CV_8UC1 of the disparity's size (created when needed). Rows >= row_begin hold
  /// round(255 * support / in-frame samples) for valid pixels and 0 for invalid or outside ones;
  /// rows above row_begin are 0. Rows above row_begin still serve as samples. window.radius_px
  /// must be >= 1 and window.step_px in [1, radius_px]; window.side()^2 <= 255.
  void compute(const cv::Mat& disparity, int row_begin, const SupportWindow& window,
               cv::Mat& confidence);

 private:
  std::vector<std::uint16_t> padded_;  // (rows + 2r) x (width + 2r), kOutsideWord around
  std::vector<std::uint16_t> counts_;  // per column of the current row (see compute)
};

}  // namespace glasses::ground

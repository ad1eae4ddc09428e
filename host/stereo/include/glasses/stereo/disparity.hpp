// SPDX-License-Identifier: Apache-2.0
// The pipeline's output word (docs/stereo-pipeline.md, "Output"): 16 bits, value = round(8 * d),
// 0 = invalid. Frames are CV_16UC1 matrices and 16-bit grey PNG files.
#pragma once

#include <cstdint>

namespace glasses::stereo {

inline constexpr int kSubpixelBits = 3;
inline constexpr int kSubpixelScale = 1 << kSubpixelBits;  // 8 steps per pixel
inline constexpr std::uint16_t kInvalidDisparity = 0;

/// Disparity in pixels of a valid word; callers test for kInvalidDisparity first.
constexpr double disparity_pixels(std::uint16_t word) {
  return static_cast<double>(word) / kSubpixelScale;
}

constexpr bool is_valid_disparity(std::uint16_t word) {
  return word != kInvalidDisparity;
}

}  // namespace glasses::stereo

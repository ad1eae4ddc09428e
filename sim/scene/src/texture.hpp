// SPDX-License-Identifier: Apache-2.0
// Procedural, tileable textures of the simulator with a mip pyramid (internal to
// glasses_sim_scene).
#pragma once

#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <vector>

namespace glasses::sim::detail {

/// A square, power-of-two, tileable CV_32FC1 texture and its 2x2 box-filtered mip levels.
class Texture {
 public:
  /// Multi-octave value noise in [0, 1] (cells of 2..size/4 texels).
  static Texture value_noise(int size, double texel_m, std::uint64_t seed);
  /// Gravel: rounded stones of random brightness on a darker, noisy bed.
  static Texture gravel(int size, double texel_m, std::uint64_t seed);

  /// Bilinear sample at (s, t) metres with a pixel footprint of `footprint_m` metres (picks the
  /// mip level whose texel is nearest to the footprint). Wraps around.
  float sample(double s, double t, double footprint_m) const {
    // Level = floor(log2(footprint / (1.5 texel))) + 1 from the exponent bits, clamped.
    const double texels = footprint_m * inv_texel_ * (1.0 / 1.5);
    std::uint64_t bits;
    std::memcpy(&bits, &texels, sizeof bits);
    int level = static_cast<int>((bits >> 52) & 0x7ff) - 1022;
    level = level < 0 ? 0 : (level > last_level_ ? last_level_ : level);
    const cv::Mat& m = levels_[static_cast<std::size_t>(level)];
    const double scale = scales_[static_cast<std::size_t>(level)];
    const int mask = m.cols - 1;
    const double x = s * scale, y = t * scale;
    int ix = static_cast<int>(x), iy = static_cast<int>(y);
    ix -= x < ix;
    iy -= y < iy;
    const float fx = static_cast<float>(x - ix), fy = static_cast<float>(y - iy);
    const int x0 = ix & mask, x1 = (ix + 1) & mask, y0 = iy & mask, y1 = (iy + 1) & mask;
    const float* r0 = m.ptr<float>(y0);
    const float* r1 = m.ptr<float>(y1);
    const float a = r0[x0] + fx * (r0[x1] - r0[x0]);
    const float b = r1[x0] + fx * (r1[x1] - r1[x0]);
    return a + fy * (b - a);
  }

  [[nodiscard]] double texel_m() const { return 1.0 / inv_texel_; }

 private:
  void build_levels();
  std::vector<cv::Mat> levels_;
  std::vector<double> scales_;  // texels per metre of each level
  int last_level_ = 0;
  double inv_texel_ = 1;
};

/// SplitMix64: the seeded hash of the simulator.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Uniform [0, 1) from a hash.
inline double unit_of(std::uint64_t h) {
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

}  // namespace glasses::sim::detail

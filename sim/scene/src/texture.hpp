// SPDX-License-Identifier: Apache-2.0
// Procedural, tileable textures of the simulator with a mip pyramid (internal to
// glasses_sim_scene).
#pragma once

#include <cstdint>
#include <cstring>
#include <opencv2/core.hpp>
#include <vector>

namespace glasses::sim::detail {

/// A square, power-of-two, tileable texture in [0, 1] (8 bits) and its 2x2 box-filtered mip levels.
class Texture {
 public:
  /// Multi-octave value noise in [0, 1] (cells of 2..size/4 texels).
  static Texture value_noise(int size, double texel_m, std::uint64_t seed);
  /// Gravel: rounded stones of random brightness on a darker, noisy bed.
  static Texture gravel(int size, double texel_m, std::uint64_t seed);

  /// Bilinear sample at (s, t) metres with a pixel footprint of `footprint_m` metres (picks the
  /// mip level whose texel is nearest to the footprint). Wraps around.
  [[gnu::always_inline]] float sample(double s, double t, float footprint_m) const {
    // Level = floor(log2(footprint / (1.5 texel))) + 1 from the exponent bits, clamped.
    const float texels = footprint_m * level_factor_;
    std::uint32_t bits;
    std::memcpy(&bits, &texels, sizeof bits);
    int level = static_cast<int>((bits >> 23) & 0xff) - 126;
    level = level < 0 ? 0 : (level > last_level_ ? last_level_ : level);
    const Level& l = levels_[static_cast<std::size_t>(level)];
    const double x = s * l.scale, y = t * l.scale;
    int ix = static_cast<int>(x), iy = static_cast<int>(y);
    ix -= x < ix;
    iy -= y < iy;
    const float fx = static_cast<float>(x - ix), fy = static_cast<float>(y - iy);
    // 8-bit texels in 8x8 blocks of one cache line, row-major blocks: texel (x, y) is at
    // column_part(x) + row_part(y), so any direction of travel stays in few lines.
    const std::uint32_t mask = l.mask;
    const auto ux = static_cast<std::uint32_t>(ix), uy = static_cast<std::uint32_t>(iy);
    const std::uint32_t x0 = ux & mask, x1 = (ux + 1) & mask, y0 = uy & mask, y1 = (uy + 1) & mask;
    const std::uint32_t c0 = ((x0 >> 3) << 6) | (x0 & 7), c1 = ((x1 >> 3) << 6) | (x1 & 7);
    const std::uint32_t r0 = (y0 >> 3) * l.block_row | ((y0 & 7) << 3);
    const std::uint32_t r1 = (y1 >> 3) * l.block_row | ((y1 & 7) << 3);
    const std::uint8_t* d = l.texels;
    const float t00 = d[r0 + c0], t01 = d[r0 + c1], t10 = d[r1 + c0], t11 = d[r1 + c1];
    const float a = t00 + fx * (t01 - t00);
    const float b = t10 + fx * (t11 - t10);
    return (a + fy * (b - a)) * (1.0f / 255.0f);
  }

  [[nodiscard]] double texel_m() const { return 1.0 / inv_texel_; }

  Texture() = default;
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;
  Texture(Texture&&) noexcept = default;
  Texture& operator=(Texture&&) noexcept = default;

 private:
  struct Level {
    const std::uint8_t* texels = nullptr;  // into storage_, 64-byte aligned
    std::uint32_t mask = 0;                // size - 1
    std::uint32_t block_row = 0;           // texels per row of blocks (8 * max(size, 8))
    double scale = 1;                      // texels per metre
  };
  /// Box-filters the finest level (row-major) into the pyramid and stores it blocked.
  void build_levels(const cv::Mat& finest);
  std::vector<std::uint8_t> storage_;  // round(255 value)
  std::vector<Level> levels_;
  int last_level_ = 0;
  double inv_texel_ = 1;
  float level_factor_ = 1;  // 1 / (1.5 texel)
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

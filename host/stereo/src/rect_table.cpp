// SPDX-License-Identifier: Apache-2.0
#include "glasses/stereo/rect_table.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "glasses/stereo/error.hpp"

namespace glasses::stereo {

RectTable RectTable::identity(int width, int height, int grid_shift) {
  RectTable t;
  t.width = width;
  t.height = height;
  t.grid_shift = grid_shift;
  t.nodes_x = ((width - 1) >> grid_shift) + 2;
  t.nodes_y = ((height - 1) >> grid_shift) + 2;
  const std::size_t n = static_cast<std::size_t>(t.nodes_x) * t.nodes_y;
  for (RectGrid* g : {&t.left, &t.right}) {
    g->x.resize(n);
    g->y.resize(n);
    for (int j = 0; j < t.nodes_y; ++j) {
      for (int i = 0; i < t.nodes_x; ++i) {
        const std::size_t k = static_cast<std::size_t>(j) * t.nodes_x + i;
        g->x[k] = (i << grid_shift) << kNodeFracBits;
        g->y[k] = (j << grid_shift) << kNodeFracBits;
      }
    }
  }
  return t;
}

std::string RectTable::validate() const {
  if (width < 2 || height < 2) return fmt::format("image size {}x{} is too small", width, height);
  if (width > 8192 || height > 8192)
    return fmt::format("image size {}x{} is too large", width, height);
  if (grid_shift < kMinGridShift || grid_shift > kMaxGridShift) {
    return fmt::format("grid shift must be in {}..{}, not {}", kMinGridShift, kMaxGridShift,
                       grid_shift);
  }
  if (nodes_x != ((width - 1) >> grid_shift) + 2 || nodes_y != ((height - 1) >> grid_shift) + 2) {
    return fmt::format("node count {}x{} does not fit {}x{} images at grid {}", nodes_x, nodes_y,
                       width, height, 1 << grid_shift);
  }
  const std::size_t n = static_cast<std::size_t>(nodes_x) * nodes_y;
  // Coordinates beyond +-2 image sizes are nonsense and could overflow the interpolation.
  const std::int32_t limit = (2 * std::max(width, height)) << kNodeFracBits;
  for (const RectGrid* g : {&left, &right}) {
    if (g->x.size() != n || g->y.size() != n) {
      return fmt::format("{} grid has {} nodes, expected {}", g == &left ? "left" : "right",
                         g->x.size(), n);
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (std::abs(g->x[k]) > limit || std::abs(g->y[k]) > limit) {
        return fmt::format("{} grid node {} points far outside the image",
                           g == &left ? "left" : "right", k);
      }
    }
  }
  return {};
}

bool RectTable::is_identity() const {
  const RectTable id = identity(width, height, grid_shift);
  return left.x == id.left.x && left.y == id.left.y && right.x == id.right.x &&
         right.y == id.right.y;
}

SourcePoint rect_source_point(const RectTable& t, const RectGrid& g, int x, int y) {
  const int s = t.grid_shift;
  const int step = 1 << s;
  const int i = x >> s;
  const int fx = x & (step - 1);
  const int j = y >> s;
  const int fy = y & (step - 1);
  const std::size_t k00 = static_cast<std::size_t>(j) * t.nodes_x + i;
  const std::size_t k01 = k00 + t.nodes_x;
  // 64-bit sums: with G = 64 and nodes far outside a large image, 32 bits could overflow.
  const std::int64_t w00 = (step - fx) * (step - fy);
  const std::int64_t w10 = fx * (step - fy);
  const std::int64_t w01 = (step - fx) * fy;
  const std::int64_t w11 = fx * fy;
  // Sum has kNodeFracBits + 2s fractional bits; round to kSampleFracBits (floor of value + half).
  const int shift = RectTable::kNodeFracBits + 2 * s - RectTable::kSampleFracBits;
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  const std::int64_t sx = w00 * g.x[k00] + w10 * g.x[k00 + 1] + w01 * g.x[k01] + w11 * g.x[k01 + 1];
  const std::int64_t sy = w00 * g.y[k00] + w10 * g.y[k00 + 1] + w01 * g.y[k01] + w11 * g.y[k01 + 1];
  return {static_cast<std::int32_t>((sx + half) >> shift),
          static_cast<std::int32_t>((sy + half) >> shift)};
}

void rectify(const RectTable& t, const RectGrid& g, const cv::Mat& src, cv::Mat& dst) {
  if (src.type() != CV_8UC1 || src.cols != t.width || src.rows != t.height) {
    throw Error(fmt::format("rectify: input must be 8-bit grey {}x{}", t.width, t.height));
  }
  dst.create(t.height, t.width, CV_8UC1);
  constexpr int kFrac = RectTable::kSampleFracBits;
  constexpr int kOne = 1 << kFrac;
  const int max_x = t.width - 1;
  const int max_y = t.height - 1;
  for (int y = 0; y < t.height; ++y) {
    std::uint8_t* out = dst.ptr<std::uint8_t>(y);
    for (int x = 0; x < t.width; ++x) {
      const SourcePoint p = rect_source_point(t, g, x, y);
      const int ix = p.x >> kFrac;
      const int iy = p.y >> kFrac;
      const int ax = p.x & (kOne - 1);
      const int ay = p.y & (kOne - 1);
      const int x0 = std::clamp(ix, 0, max_x);
      const int x1 = std::clamp(ix + 1, 0, max_x);
      const std::uint8_t* r0 = src.ptr<std::uint8_t>(std::clamp(iy, 0, max_y));
      const std::uint8_t* r1 = src.ptr<std::uint8_t>(std::clamp(iy + 1, 0, max_y));
      const int v = (kOne - ax) * (kOne - ay) * r0[x0] + ax * (kOne - ay) * r0[x1] +
                    (kOne - ax) * ay * r1[x0] + ax * ay * r1[x1];
      out[x] = static_cast<std::uint8_t>((v + (1 << (2 * kFrac - 1))) >> (2 * kFrac));
    }
  }
}

}  // namespace glasses::stereo

// SPDX-License-Identifier: Apache-2.0
#include "texture.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace glasses::sim::detail {

namespace {

// Adds one octave of tileable value noise with `cell` texels per lattice cell (smoothstep).
void add_octave(cv::Mat& img, int cell, float amplitude, std::uint64_t seed) {
  const int n = img.cols;
  const int lattice = n / cell;
  std::vector<float> values(static_cast<std::size_t>(lattice) * lattice);
  for (std::size_t i = 0; i < values.size(); ++i) {
    values[i] = static_cast<float>(unit_of(mix64(seed * 0x100000001B3ull + i)));
  }
  for (int y = 0; y < n; ++y) {
    const int gy = y / cell;
    float fy = static_cast<float>(y - gy * cell) / static_cast<float>(cell);
    fy = fy * fy * (3 - 2 * fy);
    const float* r0 = &values[static_cast<std::size_t>(gy % lattice) * lattice];
    const float* r1 = &values[static_cast<std::size_t>((gy + 1) % lattice) * lattice];
    float* out = img.ptr<float>(y);
    for (int x = 0; x < n; ++x) {
      const int gx = x / cell;
      float fx = static_cast<float>(x - gx * cell) / static_cast<float>(cell);
      fx = fx * fx * (3 - 2 * fx);
      const int x0 = gx % lattice, x1 = (gx + 1) % lattice;
      const float a = r0[x0] + fx * (r0[x1] - r0[x0]);
      const float b = r1[x0] + fx * (r1[x1] - r1[x0]);
      out[x] += amplitude * (a + fy * (b - a));
    }
  }
}

void normalise(cv::Mat& img) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(img, &lo, &hi);
  img.convertTo(img, CV_32F, 1.0 / std::max(hi - lo, 1e-9), -lo / std::max(hi - lo, 1e-9));
}

}  // namespace

void Texture::build_levels(const cv::Mat& finest) {
  std::vector<cv::Mat> mats{finest};
  while (mats.back().cols > 4) {
    const cv::Mat& src = mats.back();
    const int n = src.cols / 2;
    cv::Mat dst(n, n, CV_32F);
    for (int y = 0; y < n; ++y) {
      const float* a = src.ptr<float>(2 * y);
      const float* b = src.ptr<float>(2 * y + 1);
      float* o = dst.ptr<float>(y);
      for (int x = 0; x < n; ++x)
        o[x] = 0.25f * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
    }
    mats.push_back(dst);
  }
  last_level_ = static_cast<int>(mats.size()) - 1;
  level_factor_ = static_cast<float>(inv_texel_ / 1.5);
  // Every level starts on a 64-byte boundary and fills whole 8x8 blocks.
  auto padded = [](int n) { return static_cast<std::size_t>(std::max(n, 8)); };
  std::size_t total = 64;
  for (const cv::Mat& m : mats) total += padded(m.cols) * padded(m.cols);
  storage_.assign(total, 0);
  const auto base = reinterpret_cast<std::uintptr_t>(storage_.data());
  std::size_t offset = (64 - base % 64) % 64;
  levels_.clear();
  for (int k = 0; k <= last_level_; ++k) {
    const cv::Mat& m = mats[static_cast<std::size_t>(k)];
    const int n = m.cols;
    std::uint8_t* out = storage_.data() + offset;
    Level l;
    l.texels = out;
    l.mask = static_cast<std::uint32_t>(n - 1);
    l.block_row = static_cast<std::uint32_t>(8 * padded(n));
    l.scale = inv_texel_ / (1 << k);
    for (int y = 0; y < n; ++y) {
      const float* row = m.ptr<float>(y);
      const std::size_t r =
          static_cast<std::size_t>(y >> 3) * l.block_row + (static_cast<std::size_t>(y & 7) << 3);
      for (int x = 0; x < n; ++x) {
        const float value = std::clamp(row[x], 0.0f, 1.0f) * 255.0f + 0.5f;
        out[r + (static_cast<std::size_t>(x >> 3) << 6) + static_cast<std::size_t>(x & 7)] =
            static_cast<std::uint8_t>(value);
      }
    }
    levels_.push_back(l);
    offset += padded(n) * padded(n);
  }
}

Texture Texture::value_noise(int size, double texel_m, std::uint64_t seed) {
  Texture t;
  t.inv_texel_ = 1.0 / texel_m;
  cv::Mat img(size, size, CV_32F, cv::Scalar(0));
  int k = 0;
  for (int cell = 2; cell <= size / 4; cell *= 2, ++k) {
    // Every octave weighs the same: the fine ones give the detail that Census needs.
    add_octave(img, cell, 1.0f, mix64(seed + 17 * k + 1));
  }
  normalise(img);
  t.build_levels(img);
  return t;
}

Texture Texture::gravel(int size, double texel_m, std::uint64_t seed) {
  Texture t;
  t.inv_texel_ = 1.0 / texel_m;
  cv::Mat img(size, size, CV_32F, cv::Scalar(0));
  add_octave(img, 2, 0.5f, mix64(seed + 101));
  add_octave(img, 8, 0.5f, mix64(seed + 102));
  img = 0.15 + 0.25 * img;
  // Stones of 3..9 texels radius; drawn at the wrapped positions too so the texture tiles.
  const int stones = size * size / 60;
  std::uint64_t h = mix64(seed + 103);
  for (int i = 0; i < stones; ++i) {
    h = mix64(h);
    const double x = unit_of(h) * size;
    h = mix64(h);
    const double y = unit_of(h) * size;
    h = mix64(h);
    const int r = 3 + static_cast<int>(unit_of(h) * 7);
    h = mix64(h);
    const double grey = 0.35 + 0.55 * unit_of(h);
    for (int oy = -1; oy <= 1; ++oy) {
      for (int ox = -1; ox <= 1; ++ox) {
        const cv::Point c(static_cast<int>(x) + ox * size, static_cast<int>(y) + oy * size);
        if (c.x + r < 0 || c.y + r < 0 || c.x - r >= size || c.y - r >= size) continue;
        cv::circle(img, c, r, cv::Scalar(grey), cv::FILLED, cv::LINE_AA);
        cv::circle(img, c + cv::Point(-r / 3, -r / 3), std::max(1, r / 3),
                   cv::Scalar(std::min(1.0, grey + 0.12)), cv::FILLED, cv::LINE_AA);
      }
    }
  }
  cv::Mat fine(size, size, CV_32F, cv::Scalar(0));
  add_octave(fine, 2, 1.0f, mix64(seed + 104));
  img += 0.12 * (fine - 0.5);
  normalise(img);
  t.build_levels(img);
  return t;
}

}  // namespace glasses::sim::detail

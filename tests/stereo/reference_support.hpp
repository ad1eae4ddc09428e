// SPDX-License-Identifier: Apache-2.0
// Helpers shared by the reference and model-equivalence tests: random test images, random
// rectification tables, running an engine, and exact comparison of disparity frames.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "glasses/stereo/config.hpp"
#include "glasses/stereo/engine.hpp"
#include "glasses/stereo/rect_table.hpp"

namespace glasses::test {

struct ImagePair {
  cv::Mat left;
  cv::Mat right;
};

/// Independent uniform noise in both images: matching is arbitrary, every stage is exercised.
inline ImagePair random_noise_pair(int width, int height, std::uint32_t seed) {
  cv::RNG rng(seed);
  ImagePair p{cv::Mat(height, width, CV_8UC1), cv::Mat(height, width, CV_8UC1)};
  rng.fill(p.left, cv::RNG::UNIFORM, 0, 256);
  rng.fill(p.right, cv::RNG::UNIFORM, 0, 256);
  return p;
}

/// A smooth random texture seen with a background disparity and a nearer rectangle with a larger
/// disparity (occlusions for the left-right check), plus a little independent noise and a gain
/// difference: left(x) = right(x - d).
inline ImagePair random_shifted_pair(int width, int height, int max_shift, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::uniform_int_distribution<int> pick(0, 1 << 20);
  const int bg = pick(gen) % (max_shift / 2 + 1);
  const int fg = std::min(max_shift - 1, bg + 3 + pick(gen) % (max_shift / 2 + 1));
  cv::RNG rng(seed * 7919u + 1u);
  auto texture = [&](int w, int h, double sigma) {
    cv::Mat noise(h, w, CV_32FC1);
    rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), sigma);
    cv::normalize(noise, noise, 0.0, 255.0, cv::NORM_MINMAX);
    return noise;
  };
  // Textures indexed by the left image's column u in 0 .. width + fg.
  const cv::Mat back = texture(width + fg + 1, height, 1.0 + (pick(gen) % 3));
  const cv::Mat front = texture(width + fg + 1, height, 1.5);
  const int rx0 = width / 4 + pick(gen) % (width / 4 + 1);
  const int rx1 = std::min(width - 1, rx0 + width / 3);
  const int ry0 = height / 4;
  const int ry1 = std::max(ry0 + 1, 3 * height / 4);
  auto in_front = [&](int u, int y) { return u >= rx0 && u <= rx1 && y >= ry0 && y <= ry1; };
  cv::Mat left(height, width, CV_32FC1);
  cv::Mat right(height, width, CV_32FC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      left.at<float>(y, x) = in_front(x, y) ? front.at<float>(y, x) : back.at<float>(y, x);
      // Right pixel x shows the left pixel x + d; the front occludes the back.
      right.at<float>(y, x) =
          in_front(x + fg, y) ? front.at<float>(y, x + fg) : back.at<float>(y, x + bg);
    }
  }
  cv::Mat n1(height, width, CV_32FC1);
  cv::Mat n2(height, width, CV_32FC1);
  rng.fill(n1, cv::RNG::NORMAL, 0.0, 2.0);
  rng.fill(n2, cv::RNG::NORMAL, 0.0, 2.0);
  ImagePair p;
  cv::Mat(left + n1).convertTo(p.left, CV_8UC1);
  cv::Mat(right * 0.95 + 6.0 + n2).convertTo(p.right, CV_8UC1);
  return p;
}

/// A table with both cameras' nodes moved from the identity by a random offset of a few pixels,
/// per-node sub-pixel jitter, and a few nodes pointing far outside the image.
inline stereo::RectTable random_rect_table(int width, int height, int grid_shift,
                                           std::uint32_t seed) {
  stereo::RectTable t = stereo::RectTable::identity(width, height, grid_shift);
  std::mt19937 gen(seed);
  std::uniform_int_distribution<int> jitter(-63, 63);
  std::uniform_int_distribution<int> offset(-3 * 64, 3 * 64);
  std::uniform_int_distribution<int> percent(0, 99);
  std::uniform_int_distribution<int> far(-width * 64, width * 64);
  for (stereo::RectGrid* g : {&t.left, &t.right}) {
    const int ox = offset(gen);
    const int oy = offset(gen) / 2;
    for (std::size_t k = 0; k < g->x.size(); ++k) {
      g->x[k] += ox + jitter(gen);
      g->y[k] += oy + jitter(gen);
      if (percent(gen) < 5) g->x[k] += far(gen);
      if (percent(gen) < 5) g->y[k] += far(gen) / 2;
      // Stay inside the table's accepted range (RectTable::validate).
      const std::int32_t limit = (2 * std::max(width, height) - 1) * 64;
      g->x[k] = std::clamp(g->x[k], -limit, limit);
      g->y[k] = std::clamp(g->y[k], -limit, limit);
    }
  }
  return t;
}

inline cv::Mat run_engine(const std::string& name, const stereo::StereoConfig& config,
                          const ImagePair& pair,
                          std::shared_ptr<const stereo::RectTable> rect = nullptr) {
  stereo::EngineOptions options;
  options.config = config;
  options.rect = std::move(rect);
  auto engine = stereo::make_engine(name, options);
  cv::Mat disparity;
  engine->compute(pair.left, pair.right, disparity);
  return disparity;
}

/// Empty when the two CV_16UC1 frames are identical; otherwise the first differing pixel in
/// raster order with both values, and the number of differing pixels.
inline std::string first_difference(const cv::Mat& a, const cv::Mat& b, const char* a_name,
                                    const char* b_name) {
  if (a.size() != b.size() || a.type() != b.type()) {
    return fmt::format("{} is {}x{} type {}, {} is {}x{} type {}", a_name, a.cols, a.rows, a.type(),
                       b_name, b.cols, b.rows, b.type());
  }
  std::string first;
  int count = 0;
  for (int y = 0; y < a.rows; ++y) {
    for (int x = 0; x < a.cols; ++x) {
      const int va = a.at<std::uint16_t>(y, x);
      const int vb = b.at<std::uint16_t>(y, x);
      if (va == vb) continue;
      if (count == 0) {
        first = fmt::format("first differing pixel (x {}, y {}): {} {}, {} {}", x, y, a_name, va,
                            b_name, vb);
      }
      ++count;
    }
  }
  if (count == 0) return {};
  return fmt::format("{}; {} of {} pixels differ", first, count, a.total());
}

/// The shared stereo data folder: $GLASSES_DATA, else ../shared/data/stereo from the repository.
inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("GLASSES_DATA"); env != nullptr && *env != '\0') return env;
  return std::filesystem::path(GLASSES_SOURCE_DIR) / ".." / "shared" / "data" / "stereo";
}

}  // namespace glasses::test

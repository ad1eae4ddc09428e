// SPDX-License-Identifier: Apache-2.0
#include "glasses/eval/stereo_scenes.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "glasses/stereo/disparity.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::eval {
namespace fs = std::filesystem;

std::string find_data_dir(const std::string& option) {
  if (!option.empty()) return option;
  if (const char* env = std::getenv("GLASSES_DATA"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  for (fs::path dir = fs::current_path(ec); !dir.empty(); dir = dir.parent_path()) {
    const fs::path candidate = dir / ".." / "shared" / "data" / "stereo";
    if (fs::is_directory(candidate, ec)) return fs::weakly_canonical(candidate, ec).string();
    if (dir == dir.parent_path()) break;
  }
  return {};
}

std::vector<std::string> scene_names() {
  return {"tsukuba", "venus", "teddy", "kitti-000005", "playground"};
}

namespace {

cv::Mat read_image(const fs::path& path, int flags) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw Error(fmt::format("missing file '{}'", path.string()));
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty()) throw Error(fmt::format("cannot read image '{}'", path.string()));
  return m;
}

}  // namespace

cv::Mat read_pfm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("missing file '{}'", path));
  std::string magic;
  int width = 0, height = 0;
  double scale = 0;
  in >> magic >> width >> height >> scale;
  if (magic != "Pf" || width <= 0 || height <= 0 || scale == 0 || width > 100000 ||
      height > 100000) {
    throw Error(fmt::format("'{}' is not a grey PFM file", path));
  }
  in.get();  // the single whitespace after the scale
  if (scale > 0) throw Error(fmt::format("'{}' is big-endian PFM, not supported", path));
  cv::Mat m(height, width, CV_32FC1);
  for (int row = height - 1; row >= 0; --row) {
    in.read(reinterpret_cast<char*>(m.ptr<float>(row)), static_cast<std::streamsize>(width) * 4);
  }
  if (!in) throw Error(fmt::format("'{}' is truncated", path));
  return m;
}

StereoScene load_scene(const std::string& data_dir, const std::string& name) {
  const fs::path root(data_dir);
  StereoScene s;
  s.name = name;
  cv::Mat mask;
  if (name == "tsukuba" || name == "venus" || name == "teddy") {
    const fs::path dir = root / "middlebury_v2" / name;
    s.left = read_image(dir / "imL.png", cv::IMREAD_GRAYSCALE);
    s.right = read_image(dir / "imR.png", cv::IMREAD_GRAYSCALE);
    const double divisor = name == "tsukuba" ? 16 : (name == "venus" ? 8 : 4);
    cv::Mat gt = read_image(dir / "groundtruth.pgm", cv::IMREAD_GRAYSCALE);
    gt.convertTo(s.truth, CV_32FC1, 1.0 / divisor);
    mask = read_image(dir / "nonocc.pgm", cv::IMREAD_GRAYSCALE) == 255;
    s.disparities = name == "teddy" ? 64 : 32;
  } else if (name == "kitti-000005") {
    const fs::path dir = root / "kitti2015" / "000005_10";
    s.left = read_image(dir / "stereo_left.png", cv::IMREAD_GRAYSCALE);
    s.right = read_image(dir / "stereo_right.png", cv::IMREAD_GRAYSCALE);
    cv::Mat gt = read_image(dir / "gt_disparity.png", cv::IMREAD_UNCHANGED);
    if (gt.type() != CV_16UC1) throw Error("KITTI ground truth must be a 16-bit PNG");
    gt.convertTo(s.truth, CV_32FC1, 1.0 / 256.0);
    mask = cv::Mat(gt.size(), CV_8UC1, cv::Scalar(255));
    s.disparities = 128;
    s.threshold = 3;
    s.rule = BadRule::kKitti;
  } else if (name == "playground") {
    const fs::path dir = root / "eth3d" / "playground";
    s.left = read_image(dir / "im0.png", cv::IMREAD_GRAYSCALE);
    s.right = read_image(dir / "im1.png", cv::IMREAD_GRAYSCALE);
    s.truth = read_pfm((dir / "disp0.pfm").string());
    mask = cv::Mat(s.truth.size(), CV_8UC1, cv::Scalar(255));
    s.disparities = 32;
  } else {
    throw Error(fmt::format("unknown scene '{}'", name));
  }
  if (s.left.size() != s.right.size() || s.truth.size() != s.left.size() ||
      mask.size() != s.left.size()) {
    throw Error(fmt::format("scene '{}' has images of different sizes", name));
  }
  s.mask = cv::Mat::zeros(s.left.size(), CV_8UC1);
  for (int y = 0; y < s.mask.rows; ++y) {
    const float* t = s.truth.ptr<float>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    std::uint8_t* out = s.mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < s.mask.cols; ++x)
      out[x] = (m[x] && std::isfinite(t[x]) && t[x] > 0) ? 255 : 0;
  }
  return s;
}

StereoScore score(const StereoScene& scene, const cv::Mat& words) {
  if (words.type() != CV_16UC1 || words.size() != scene.truth.size()) {
    throw Error(fmt::format("disparity for scene '{}' has the wrong size or type", scene.name));
  }
  long evaluated = 0, missing = 0, bad = 0, good = 0;
  double abs_sum = 0;
  for (int y = 0; y < words.rows; ++y) {
    const std::uint16_t* w = words.ptr<std::uint16_t>(y);
    const float* t = scene.truth.ptr<float>(y);
    const std::uint8_t* m = scene.mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < words.cols; ++x) {
      if (!m[x]) continue;
      ++evaluated;
      if (!stereo::is_valid_disparity(w[x])) {
        ++missing;
        continue;
      }
      const double e = std::abs(stereo::disparity_pixels(w[x]) - t[x]);
      const bool is_bad =
          scene.rule == BadRule::kKitti ? (e > 3.0 && e > 0.05 * t[x]) : e > scene.threshold;
      if (is_bad) {
        ++bad;
      } else {
        ++good;
        abs_sum += e;
      }
    }
  }
  StereoScore r;
  r.evaluated = evaluated;
  if (evaluated > 0) {
    r.bad_or_missing_pct =
        100.0 * static_cast<double>(bad + missing) / static_cast<double>(evaluated);
    r.density_pct =
        100.0 * static_cast<double>(evaluated - missing) / static_cast<double>(evaluated);
  }
  if (evaluated - missing > 0) {
    r.bad_estimates_pct =
        100.0 * static_cast<double>(bad) / static_cast<double>(evaluated - missing);
  }
  if (good > 0) r.mean_abs_error_px = abs_sum / static_cast<double>(good);
  return r;
}

}  // namespace glasses::eval

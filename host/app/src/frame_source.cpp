// SPDX-License-Identifier: Apache-2.0
#include "frame_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "glasses/stereo/error.hpp"
#ifdef GLASSES_HAVE_SIM
#include "glasses/sim/scene.hpp"
#endif

namespace glasses::app {
namespace fs = std::filesystem;
namespace {

std::vector<fs::path> png_files(const fs::path& dir, const char* what) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(fmt::format("{} folder '{}' does not exist", what, dir.string()));
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (e.is_regular_file(ec) && (ext == ".png" || ext == ".pgm")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw Error(fmt::format("{} folder '{}' holds no .png frames", what, dir.string()));
  return files;
}

cv::Mat read_unchanged(const fs::path& p) {
  try {
    return cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    return {};
  }
}

class DisparityDirSource final : public FrameSource {
 public:
  DisparityDirSource(const fs::path& dir, double fps)
      : files_(png_files(dir, "disparity")), fps_(fps) {
    const cv::Mat first = read_unchanged(files_.front());
    if (first.empty() || first.type() != CV_16UC1) {
      throw Error(fmt::format("'{}' is not a 16-bit disparity PNG", files_.front().string()));
    }
    size_ = first.size();
  }
  bool next(Frame& f) override {
    if (pos_ >= files_.size()) return false;
    const fs::path& p = files_[pos_];
    f = Frame{};
    f.index = static_cast<int>(pos_);
    f.t_ms = 1000.0 * static_cast<double>(pos_) / fps_;
    f.name = p.filename().string();
    ++pos_;
    f.disparity = read_unchanged(p);
    if (f.disparity.empty()) {
      f.error = fmt::format("frame '{}' cannot be read", p.string());
    } else if (f.disparity.type() != CV_16UC1) {
      f.error = fmt::format("frame '{}' is not a 16-bit disparity PNG", p.string());
    } else if (f.disparity.size() != size_) {
      f.error = fmt::format("frame '{}' is {}x{}, the sequence is {}x{}", p.string(),
                            f.disparity.cols, f.disparity.rows, size_.width, size_.height);
    }
    if (!f.error.empty()) f.disparity.release();
    return true;
  }
  bool live() const override { return false; }
  bool stereo() const override { return false; }
  cv::Size size() const override { return size_; }

 private:
  std::vector<fs::path> files_;
  double fps_;
  std::size_t pos_ = 0;
  cv::Size size_;
};

cv::Mat to_grey8(const cv::Mat& m) {
  if (m.empty() || m.depth() != CV_8U) return {};
  if (m.channels() == 1) return m;
  cv::Mat g;
  cv::cvtColor(m, g, m.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

class StereoDirSource final : public FrameSource {
 public:
  StereoDirSource(const fs::path& dir, double fps) : fps_(fps) {
    const auto lefts = png_files(dir / "left", "left");
    std::map<std::string, fs::path> rights;
    for (const auto& p : png_files(dir / "right", "right")) rights[p.filename().string()] = p;
    for (const auto& l : lefts) {
      auto it = rights.find(l.filename().string());
      if (it != rights.end()) pairs_.emplace_back(l, it->second);
    }
    if (pairs_.empty())
      throw Error(fmt::format("no left/right file names match in '{}'", dir.string()));
    const cv::Mat first = to_grey8(read_unchanged(pairs_.front().first));
    if (first.empty())
      throw Error(fmt::format("'{}' is not an 8-bit image", pairs_.front().first.string()));
    size_ = first.size();
  }
  bool next(Frame& f) override {
    if (pos_ >= pairs_.size()) return false;
    const auto& [lp, rp] = pairs_[pos_];
    f = Frame{};
    f.index = static_cast<int>(pos_);
    f.t_ms = 1000.0 * static_cast<double>(pos_) / fps_;
    f.name = lp.filename().string();
    ++pos_;
    f.left = to_grey8(read_unchanged(lp));
    f.right = to_grey8(read_unchanged(rp));
    if (f.left.empty() || f.right.empty()) {
      f.error = fmt::format("pair '{}' cannot be read as 8-bit images", f.name);
    } else if (f.left.size() != size_ || f.right.size() != size_) {
      f.error = fmt::format("pair '{}' is not {}x{}", f.name, size_.width, size_.height);
    }
    if (!f.error.empty()) {
      f.left.release();
      f.right.release();
    }
    return true;
  }
  bool live() const override { return false; }
  bool stereo() const override { return true; }
  cv::Size size() const override { return size_; }

 private:
  std::vector<std::pair<fs::path, fs::path>> pairs_;
  double fps_;
  std::size_t pos_ = 0;
  cv::Size size_;
};

bool open_capture(cv::VideoCapture& cap, const std::string& what) {
  const bool numeric = !what.empty() && std::all_of(what.begin(), what.end(), ::isdigit);
  try {
    return numeric ? cap.open(std::stoi(what)) : cap.open(what);
  } catch (const cv::Exception&) {
    return false;
  }
}

class CameraSource final : public FrameSource {
 public:
  CameraSource(const std::string& left, const std::string& right) : side_by_side_(right.empty()) {
    if (!open_capture(left_, left)) throw Error(fmt::format("camera '{}' cannot be opened", left));
    if (!side_by_side_ && !open_capture(right_, right)) {
      throw Error(fmt::format("camera '{}' cannot be opened", right));
    }
    Frame probe;
    if (!grab(probe) || !probe.error.empty())
      throw Error(fmt::format("camera '{}' gives no frames", left));
    size_ = probe.left.size();
    start_ = cv::getTickCount();
  }
  bool next(Frame& f) override {
    f = Frame{};
    f.index = count_++;
    f.t_ms = 1000.0 * static_cast<double>(cv::getTickCount() - start_) / cv::getTickFrequency();
    f.name = fmt::format("camera frame {}", f.index);
    if (!grab(f)) return false;  // camera gone: the end of the source
    return true;
  }
  bool live() const override { return true; }
  bool stereo() const override { return true; }
  cv::Size size() const override { return size_; }

 private:
  bool grab(Frame& f) {
    cv::Mat a, b;
    if (!left_.read(a) || a.empty()) return false;
    if (side_by_side_) {
      if (a.cols % 2 != 0) {
        f.error = "side-by-side camera frame has an odd width";
        return true;
      }
      b = a(cv::Rect(a.cols / 2, 0, a.cols / 2, a.rows)).clone();
      a = a(cv::Rect(0, 0, a.cols / 2, a.rows)).clone();
    } else if (!right_.read(b) || b.empty()) {
      return false;
    }
    f.left = to_grey8(a);
    f.right = to_grey8(b);
    if (f.left.empty() || f.right.empty() || f.left.size() != f.right.size()) {
      f.error = "camera frames are not two 8-bit images of one size";
    }
    return true;
  }
  bool side_by_side_;
  cv::VideoCapture left_, right_;
  cv::Size size_;
  int count_ = 0;
  std::int64_t start_ = 0;
};

#ifdef GLASSES_HAVE_SIM
/// The simulator: frame i of the scenario rendered on demand (the producer thread of `glasses
/// run`).
class SimSource final : public FrameSource {
 public:
  explicit SimSource(const std::string& file) : renderer_(sim::load_scenario(file)) {
    if (renderer_.frame_count() <= 0) throw Error(fmt::format("scenario '{}' has no frames", file));
  }
  bool next(Frame& f) override {
    if (pos_ >= renderer_.frame_count()) return false;
    renderer_.render(pos_, frame_);
    f = Frame{};
    f.index = pos_;
    f.t_ms = 1000.0 * frame_.truth.t_s;
    f.name = fmt::format("{} frame {}", renderer_.name(), pos_);
    // The queue owns its frames: copies, so that the renderer can reuse its buffers.
    f.left = frame_.left.clone();
    f.right = frame_.right.clone();
    ++pos_;
    return true;
  }
  bool live() const override { return false; }
  bool stereo() const override { return true; }
  cv::Size size() const override { return renderer_.size(); }
  std::optional<calib::StereoCalibration> calibration() const override {
    return renderer_.calibration();
  }
  std::optional<double> fps() const override { return renderer_.fps(); }
  bool rectified() const override { return true; }

 private:
  sim::Renderer renderer_;
  sim::SimFrame frame_;
  int pos_ = 0;
};
#endif

}  // namespace

std::unique_ptr<FrameSource> open_frame_source(const std::string& spec, double fps) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? std::string() : spec.substr(colon + 1);
  if (colon == std::string::npos || arg.empty()) {
    throw Error(fmt::format(
        "--source '{}' must be disparity:DIR, stereo:DIR, camera:L[,R] or sim:FILE", spec));
  }
  if (kind == "disparity") return std::make_unique<DisparityDirSource>(arg, fps);
  if (kind == "stereo") return std::make_unique<StereoDirSource>(arg, fps);
  if (kind == "camera") {
    const auto comma = arg.find(',');
    return std::make_unique<CameraSource>(arg.substr(0, comma),
                                          comma == std::string::npos ? "" : arg.substr(comma + 1));
  }
#ifdef GLASSES_HAVE_SIM
  if (kind == "sim") return std::make_unique<SimSource>(arg);
#endif
  throw Error(fmt::format("--source kind '{}' is unknown (disparity, stereo, camera, sim)", kind));
}

}  // namespace glasses::app

// SPDX-License-Identifier: Apache-2.0
#include "glasses/calib/calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <new>
#include <string_view>
#include <system_error>
#include <tuple>

#include "glasses/stereo/error.hpp"

namespace glasses::calib {
namespace {

constexpr double kRotationTolerance = 1e-5;

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  return s;
}

std::string size_text(const cv::Mat& m) {
  return fmt::format("{}x{}", m.rows, m.cols);
}

/// The largest matrix of a calibration (D: 14 coefficients; Q: 4x4).
constexpr int kMaxMatrixSide = 16;

/// A calibration is a few kilobytes; the text is read whole for the layout check below.
constexpr std::uintmax_t kMaxCalibrationBytes = 1 << 20;

/// OpenCV 4.6's YAML parser loops for ever when the root collection ends before the end of the
/// file and the next line starts with '-' but not '---' (found by tests/fuzz, regressions/
/// calibration/timeout-yaml-line-after-root.yaml): content on the '---' line, a line indented
/// less than the first key, a line after '...'. A calibration is a block map (per document), so
/// the text is checked for that layout before OpenCV parses it; "" when it holds, else the
/// problem.
std::string yaml_layout_problem(const std::string& text) {
  if (text.find('\0') != std::string::npos) return "it holds a NUL byte (not a text file)";
  std::string_view rest(text);
  if (rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);
  if (rest.substr(0, 5) != "%YAML") return "";  // OpenCV reads it as JSON or XML, or refuses it
  enum class State { kBeforeRoot, kInRoot, kAfterEnd } state = State::kBeforeRoot;
  bool document_started = false;  // a '---' seen, the root not yet
  std::size_t root_indent = 0;
  int line_number = 1;
  rest.remove_prefix(std::min(rest.size(), rest.find('\n')));  // the %YAML directive
  while (!rest.empty()) {
    rest.remove_prefix(1);  // '\n'
    ++line_number;
    std::string_view line = rest.substr(0, rest.find('\n'));
    rest.remove_prefix(line.size());
    const std::size_t indent = std::min(line.size(), line.find_first_not_of(' '));
    std::string_view content = line.substr(indent);
    while (!content.empty() && (content.back() == '\r' || content.back() == ' '))
      content.remove_suffix(1);
    if (content.empty() || content.front() == '#') continue;
    const auto nothing_after = [&](std::size_t n) {
      const std::string_view tail = content.substr(n);
      const std::size_t more = tail.find_first_not_of(' ');
      return more == std::string_view::npos || tail[more] == '#';
    };
    switch (state) {
      case State::kBeforeRoot:
        // Directives, then at most one '---': OpenCV parses whatever follows it as the root.
        if (!document_started && content.front() == '%') continue;
        if (!document_started && content.substr(0, 3) == "---") {
          if (!nothing_after(3))
            return fmt::format("line {}: nothing may follow '---' on its line", line_number);
          document_started = true;
          continue;
        }
        if (!(std::isalnum(static_cast<unsigned char>(content.front())) ||
              content.front() == '_')) {
          return fmt::format("line {}: the calibration must be a map of keys", line_number);
        }
        root_indent = indent;
        document_started = false;
        state = State::kInRoot;
        break;
      case State::kInRoot:
        if (indent < root_indent) {
          return fmt::format("line {} is indented less than the first key", line_number);
        }
        if (indent == root_indent && content.substr(0, 3) == "...") {
          if (!nothing_after(3))
            return fmt::format("line {}: nothing may follow '...' on its line", line_number);
          state = State::kAfterEnd;
        }
        break;
      case State::kAfterEnd:  // another document may follow (cv::FileStorage::APPEND writes one)
        if (content.front() == '%') continue;
        if (content.substr(0, 3) == "---" && nothing_after(3)) {
          state = State::kBeforeRoot;
          document_started = true;
          continue;
        }
        return fmt::format("line {}: after '...' only a new document ('---') may follow",
                           line_number);
    }
  }
  return "";
}

/// An opencv-matrix map is checked before OpenCV reads it: cv::read allocates rows x cols first,
/// so a damaged size asked it for gigabytes (found by tests/fuzz, regressions/calibration).
void check_matrix_node(const cv::FileNode& node, const std::string& key) {
  const cv::FileNode rows = node["rows"], cols = node["cols"], dt = node["dt"], data = node["data"];
  if (!rows.isInt() || !cols.isInt() || !dt.isString() ||
      !(data.isSeq() || data.isInt() || data.isReal())) {
    throw Error(
        fmt::format("{} is not a matrix (an opencv-matrix needs rows, cols, dt and data)", key));
  }
  const int r = static_cast<int>(rows), c = static_cast<int>(cols);
  if (r < 1 || r > kMaxMatrixSide || c < 1 || c > kMaxMatrixSide) {
    throw Error(
        fmt::format("{} has {}x{} elements (at most {} per side)", key, r, c, kMaxMatrixSide));
  }
  const std::string type = static_cast<std::string>(dt);
  if (type.size() != 1 || std::string_view("ucwsifd").find(type[0]) == std::string_view::npos) {
    throw Error(
        fmt::format("{} has element type '{}' (one of u c w s i f d)", key, one_line(type)));
  }
  if (data.size() != static_cast<std::size_t>(r) * static_cast<std::size_t>(c)) {
    throw Error(fmt::format("{} holds {} numbers, not rows x cols = {}", key, data.size(), r * c));
  }
}

/// A matrix (or a YAML/JSON sequence of numbers, read as one row) as CV_64FC1; empty when absent.
cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) return {};
  cv::Mat m;
  if (node.isSeq()) {
    std::vector<double> v;
    for (const cv::FileNode& item : node) {
      if (!item.isInt() && !item.isReal())
        throw Error(fmt::format("{} must hold numbers only", key));
      v.push_back(static_cast<double>(item));
    }
    m = cv::Mat(v, true).reshape(1, 1);
  } else if (node.isMap()) {
    check_matrix_node(node, key);
    try {
      node >> m;
    } catch (const cv::Exception&) {
      m.release();
    }
  }
  if (m.empty() || m.channels() != 1 || m.dims != 2) {
    throw Error(
        fmt::format("{} is not a matrix (expected an opencv-matrix or a list of numbers)", key));
  }
  cv::Mat d;
  m.convertTo(d, CV_64F);
  if (!cv::checkRange(d)) throw Error(fmt::format("{} holds a value that is not finite", key));
  return d;
}

cv::Mat require_matrix(const cv::FileStorage& fs, const std::string& key) {
  cv::Mat m = read_matrix(fs, key);
  if (m.empty()) throw Error(fmt::format("key {} is missing", key));
  return m;
}

template <int R, int C>
cv::Matx<double, R, C> as_matx(const cv::Mat& m, const std::string& key) {
  if (m.rows != R || m.cols != C) {
    throw Error(fmt::format("{} must be a {}x{} matrix, not {}", key, R, C, size_text(m)));
  }
  cv::Matx<double, R, C> out;
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) out(r, c) = m.at<double>(r, c);
  }
  return out;
}

std::vector<double> as_vector(const cv::Mat& m, const std::string& key) {
  if (m.rows != 1 && m.cols != 1) {
    throw Error(fmt::format("{} must be a vector (1xN or Nx1), not {}", key, size_text(m)));
  }
  std::vector<double> v(m.begin<double>(), m.end<double>());
  return v;
}

cv::Vec3d as_vec3(const cv::Mat& m, const std::string& key) {
  const std::vector<double> v = as_vector(m, key);
  if (v.size() != 3) throw Error(fmt::format("{} must have 3 elements, not {}", key, v.size()));
  return {v[0], v[1], v[2]};
}

int require_int(const cv::FileStorage& fs, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw Error(fmt::format("key {} is missing", key));
  if (!node.isInt()) throw Error(fmt::format("{} must be an integer", key));
  return static_cast<int>(node);
}

double require_real(const cv::FileStorage& fs, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) throw Error(fmt::format("key {} is missing", key));
  if (!node.isInt() && !node.isReal()) throw Error(fmt::format("{} must be a number", key));
  const double v = static_cast<double>(node);
  if (!std::isfinite(v)) throw Error(fmt::format("{} is not finite", key));
  return v;
}

std::string check_rotation(const cv::Matx33d& r, const std::string& key) {
  const cv::Matx33d e = r.t() * r - cv::Matx33d::eye();
  double worst = 0;
  for (int k = 0; k < 9; ++k) worst = std::max(worst, std::abs(e.val[k]));
  if (worst > kRotationTolerance || cv::determinant(r) <= 0) {
    return fmt::format("{} is not a rotation matrix (orthonormal with determinant +1)", key);
  }
  return {};
}

std::string check_intrinsics(const cv::Matx33d& k, const std::string& key) {
  if (!(k(0, 0) > 0) || !(k(1, 1) > 0)) return fmt::format("{}: focal lengths must be > 0", key);
  if (k(0, 1) != 0) return fmt::format("{}: skew K(0,1) must be 0 (OpenCV's model has none)", key);
  if (k(1, 0) != 0 || k(2, 0) != 0 || k(2, 1) != 0 || k(2, 2) != 1) {
    return fmt::format("{} must have the form [fx 0 cx; 0 fy cy; 0 0 1]", key);
  }
  return {};
}

bool near(double a, double b, double scale) {
  return std::abs(a - b) <= 1e-6 * scale;
}

}  // namespace

bool is_supported_distortion_length(std::size_t n) {
  return n == 4 || n == 5 || n == 8 || n == 12 || n == 14;
}

std::string StereoCalibration::validate() const {
  if (image_width < 2 || image_height < 2 || image_width > 8192 || image_height > 8192) {
    return fmt::format("image_width x image_height must be within 2..8192, not {}x{}", image_width,
                       image_height);
  }
  if (!(mount_height_m > 0 && mount_height_m <= 10)) {
    return fmt::format("mount_height_m must be in (0, 10] metres, not {}", mount_height_m);
  }
  if (!(mount_tilt_deg >= 0 && mount_tilt_deg <= 90)) {
    return fmt::format("mount_tilt_deg must be in [0, 90] degrees, not {}", mount_tilt_deg);
  }
  for (const auto& [cam, k, d] : {std::tuple{&left, "K1", "D1"}, std::tuple{&right, "K2", "D2"}}) {
    if (std::string e = check_intrinsics(cam->K, k); !e.empty()) return e;
    if (!is_supported_distortion_length(cam->D.size())) {
      return fmt::format("{} has {} coefficients; OpenCV's model takes 4, 5, 8, 12 or 14", d,
                         cam->D.size());
    }
    for (double v : cam->D) {
      if (!std::isfinite(v)) return fmt::format("{} holds a value that is not finite", d);
    }
  }
  if (std::string e = check_rotation(R, "R"); !e.empty()) return e;
  if (!(cv::norm(T) > 0)) return "T must not be zero (the cameras need a baseline)";
  if (!rectified) return {};

  if (std::string e = check_rotation(left.R, "R1"); !e.empty()) return e;
  if (std::string e = check_rotation(right.R, "R2"); !e.empty()) return e;
  const cv::Matx34d& p1 = left.P;
  const cv::Matx34d& p2 = right.P;
  const double f = p1(0, 0);
  if (!(f > 0) || !near(p1(1, 1), f, f) || p1(0, 1) != 0 || p1(1, 0) != 0 || p1(2, 0) != 0 ||
      p1(2, 1) != 0 || p1(2, 2) != 1) {
    return "P1 must have the form [f 0 cx 0; 0 f cy 0; 0 0 1 0] with f > 0";
  }
  if (p1(0, 3) != 0 || p1(1, 3) != 0 || p1(2, 3) != 0) return "P1's last column must be zero";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (!near(p2(r, c), p1(r, c), f)) {
        return "P2 must share f, cx, cy with P1 (rectify with CALIB_ZERO_DISPARITY)";
      }
    }
  }
  if (p2(1, 3) != 0 || p2(2, 3) != 0) {
    return "P2 must be [f 0 cx -f*B; 0 f cy 0; 0 0 1 0] (a horizontal rig, left camera first)";
  }
  if (!(p2(0, 3) < 0)) {
    return "P2(0,3) = -f*B must be negative: the right camera must be to the right of the left";
  }
  return {};
}

RectifiedGeometry StereoCalibration::geometry() const {
  if (!rectified) {
    throw Error("calibration has no rectification (R1, R2, P1, P2): run `glasses calib rectify`");
  }
  RectifiedGeometry g;
  g.width = image_width;
  g.height = image_height;
  g.f = left.P(0, 0);
  g.cx = left.P(0, 2);
  g.cy = left.P(1, 2);
  g.baseline_m = -right.P(0, 3) / right.P(0, 0);
  g.mount_height_m = mount_height_m;
  g.mount_tilt_deg = mount_tilt_deg;
  return g;
}

cv::Matx44d StereoCalibration::q_from_projections() const {
  const RectifiedGeometry g = geometry();
  // OpenCV: Q = [1 0 0 -cx; 0 1 0 -cy; 0 0 0 f; 0 0 -1/Tx (cx - cx')/Tx], Tx = P2(0,3)/f = -B.
  return cv::Matx44d(1, 0, 0, -g.cx, 0, 1, 0, -g.cy, 0, 0, 0, g.f, 0, 0, 1.0 / g.baseline_m, 0);
}

StereoCalibration read_calibration(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!std::filesystem::is_regular_file(path)) {
      throw Error(fmt::format("calibration file {} does not exist or is not a file", path));
    }
    if (std::filesystem::file_size(path) > kMaxCalibrationBytes) {
      throw Error(
          fmt::format("calibration file {} is larger than {} bytes", path, kMaxCalibrationBytes));
    }
    std::ifstream in(path, std::ios::binary);
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    if (!in.good() && !in.eof()) throw Error(fmt::format("cannot read calibration file {}", path));
    if (const std::string problem = yaml_layout_problem(text); !problem.empty()) {
      throw Error(fmt::format("cannot parse calibration file {}: {}", path, problem));
    }
    // OpenCV parses the text just checked (read once: the file may change in between).
    if (!fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY) || !fs.isOpened()) {
      throw Error(fmt::format("cannot open calibration file {}", path));
    }
  } catch (const Error&) {
    throw;
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("cannot parse calibration file {}: {}", path, one_line(e.err)));
  } catch (const std::exception& e) {
    // OpenCV's parser lets other exceptions out on some damaged files (std::length_error for the
    // damaged key line ':d td' of tests/fuzz/regressions/calibration).
    throw Error(fmt::format("cannot parse calibration file {}: {}", path, one_line(e.what())));
  }
  try {
    StereoCalibration c;
    c.image_width = require_int(fs, "image_width");
    c.image_height = require_int(fs, "image_height");
    c.mount_height_m = require_real(fs, "mount_height_m");
    c.mount_tilt_deg = require_real(fs, "mount_tilt_deg");
    c.left.K = as_matx<3, 3>(require_matrix(fs, "K1"), "K1");
    c.left.D = as_vector(require_matrix(fs, "D1"), "D1");
    c.right.K = as_matx<3, 3>(require_matrix(fs, "K2"), "K2");
    c.right.D = as_vector(require_matrix(fs, "D2"), "D2");
    c.R = as_matx<3, 3>(require_matrix(fs, "R"), "R");
    c.T = as_vec3(require_matrix(fs, "T"), "T");

    static const char* const kRectKeys[] = {"R1", "R2", "P1", "P2"};
    cv::Mat rect[4];
    int present = 0;
    for (int k = 0; k < 4; ++k) {
      rect[k] = read_matrix(fs, kRectKeys[k]);
      present += rect[k].empty() ? 0 : 1;
    }
    if (present > 0 && present < 4) {
      for (int k = 0; k < 4; ++k) {
        if (rect[k].empty()) {
          throw Error(fmt::format("key {} is missing (R1, R2, P1, P2 go together)", kRectKeys[k]));
        }
      }
    }
    if (present == 4) {
      c.left.R = as_matx<3, 3>(rect[0], "R1");
      c.right.R = as_matx<3, 3>(rect[1], "R2");
      c.left.P = as_matx<3, 4>(rect[2], "P1");
      c.right.P = as_matx<3, 4>(rect[3], "P2");
      c.rectified = true;
      const cv::Mat q = read_matrix(fs, "Q");
      if (!q.empty()) c.Q = as_matx<4, 4>(q, "Q");
    }
    if (std::string e = c.validate(); !e.empty()) throw Error(e);
    return c;
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", path, e.what()));
  } catch (const cv::Exception& e) {
    throw Error(fmt::format("{}: {}", path, one_line(e.err)));
  } catch (const std::bad_alloc&) {
    throw Error(fmt::format("{}: out of memory while reading it", path));
  }
}

StereoCalibration load_calibration(const std::string& path) {
  StereoCalibration c = read_calibration(path);
  if (!c.rectified) {
    throw Error(fmt::format(
        "{}: no R1/R2/P1/P2; the device cannot compute them: run `glasses calib rectify --calib {} "
        "--out FILE` on a development machine",
        path, path));
  }
  return c;
}

void write_calibration(const std::string& path, const StereoCalibration& c) {
  if (std::string e = c.validate(); !e.empty()) throw Error(fmt::format("{}: {}", path, e));
  const std::string ext = std::filesystem::path(path).extension().string();
  int format = 0;
  if (ext == ".yaml" || ext == ".yml") {
    format = cv::FileStorage::FORMAT_YAML;
  } else if (ext == ".xml") {
    format = cv::FileStorage::FORMAT_XML;
  } else if (ext == ".json") {
    format = cv::FileStorage::FORMAT_JSON;
  } else {
    throw Error(fmt::format("{}: calibration files end in .yaml, .yml, .xml or .json", path));
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (!dir.empty() && !std::filesystem::is_directory(dir)) {
    throw Error(fmt::format("cannot write {}: directory {} does not exist", path, dir.string()));
  }
  const std::string tmp = path + ".tmp";
  try {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | format);
    if (!fs.isOpened()) throw Error(fmt::format("cannot write {}", path));
    if (format != cv::FileStorage::FORMAT_JSON) {
      fs.writeComment(
          "glasses stereo calibration (docs/calibration.md). Camera 1 = left, 2 = right; T in "
          "metres.");
    }
    fs << "image_width" << c.image_width << "image_height" << c.image_height;
    fs << "mount_height_m" << c.mount_height_m << "mount_tilt_deg" << c.mount_tilt_deg;
    fs << "K1" << cv::Mat(c.left.K) << "D1" << cv::Mat(c.left.D).reshape(1, 1);
    fs << "K2" << cv::Mat(c.right.K) << "D2" << cv::Mat(c.right.D).reshape(1, 1);
    fs << "R" << cv::Mat(c.R) << "T" << cv::Mat(c.T);
    if (c.rectified) {
      fs << "R1" << cv::Mat(c.left.R) << "R2" << cv::Mat(c.right.R);
      fs << "P1" << cv::Mat(c.left.P) << "P2" << cv::Mat(c.right.P);
      fs << "Q" << cv::Mat(c.Q ? *c.Q : c.q_from_projections());
    }
    fs.release();
  } catch (const cv::Exception& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error(fmt::format("cannot write {}: {}", path, one_line(e.err)));
  } catch (const Error&) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw Error(fmt::format("cannot write {}: {}", path, ec.message()));
  }
}

StereoCalibration rectified_calibration(int width, int height, double f, double cx, double cy,
                                        double baseline_m, double mount_height_m,
                                        double mount_tilt_deg) {
  StereoCalibration c;
  c.image_width = width;
  c.image_height = height;
  c.mount_height_m = mount_height_m;
  c.mount_tilt_deg = mount_tilt_deg;
  const cv::Matx33d k(f, 0, cx, 0, f, cy, 0, 0, 1);
  for (CameraModel* cam : {&c.left, &c.right}) {
    cam->K = k;
    cam->D.assign(5, 0.0);
    cam->R = cv::Matx33d::eye();
    cam->P = cv::Matx34d(f, 0, cx, 0, 0, f, cy, 0, 0, 0, 1, 0);
  }
  c.right.P(0, 3) = -f * baseline_m;
  c.T = cv::Vec3d(-baseline_m, 0, 0);
  c.rectified = true;
  c.Q = c.q_from_projections();
  return c;
}

}  // namespace glasses::calib

// SPDX-License-Identifier: Apache-2.0
#include "glasses/calib/rect_build.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "glasses/stereo/error.hpp"

namespace glasses::calib {
namespace {

/// OpenCV's computeTiltProjectionMatrix (sensor tilt tauX, tauY of the 14-coefficient model).
cv::Matx33d tilt_matrix(double tau_x, double tau_y) {
  const double cx = std::cos(tau_x), sx = std::sin(tau_x);
  const double cy = std::cos(tau_y), sy = std::sin(tau_y);
  const cv::Matx33d rot_x(1, 0, 0, 0, cx, sx, 0, -sx, cx);
  const cv::Matx33d rot_y(cy, 0, -sy, 0, 1, 0, sy, 0, cy);
  const cv::Matx33d rot_xy = rot_y * rot_x;
  const cv::Matx33d proj_z(rot_xy(2, 2), 0, -rot_xy(0, 2), 0, rot_xy(2, 2), -rot_xy(1, 2), 0, 0, 1);
  return proj_z * rot_xy;
}

int signed_bits(std::int64_t lo, std::int64_t hi) {
  int n = 1;
  while (lo < -(std::int64_t{1} << (n - 1)) || hi > (std::int64_t{1} << (n - 1)) - 1) ++n;
  return n;
}

}  // namespace

cv::Point2d raw_source_point(const CameraModel& cam, double u, double v) {
  double k[14] = {};
  std::copy_n(cam.D.begin(), std::min<std::size_t>(cam.D.size(), 14), k);
  const double k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3], k3 = k[4], k4 = k[5], k5 = k[6],
               k6 = k[7], s1 = k[8], s2 = k[9], s3 = k[10], s4 = k[11];
  const cv::Matx33d p3(cam.P(0, 0), cam.P(0, 1), cam.P(0, 2), cam.P(1, 0), cam.P(1, 1), cam.P(1, 2),
                       cam.P(2, 0), cam.P(2, 1), cam.P(2, 2));
  const cv::Matx33d ir = (p3 * cam.R).inv(cv::DECOMP_LU);
  const cv::Vec3d ray = ir * cv::Vec3d(u, v, 1);
  const double w = 1.0 / ray[2];
  const double x = ray[0] * w;
  const double y = ray[1] * w;
  const double x2 = x * x, y2 = y * y, r2 = x2 + y2, xy2 = 2 * x * y;
  const double kr = (1 + ((k3 * r2 + k2) * r2 + k1) * r2) / (1 + ((k6 * r2 + k5) * r2 + k4) * r2);
  const double xd = x * kr + p1 * xy2 + p2 * (r2 + 2 * x2) + s1 * r2 + s2 * r2 * r2;
  const double yd = y * kr + p1 * (r2 + 2 * y2) + p2 * xy2 + s3 * r2 + s4 * r2 * r2;
  double tx = xd, ty = yd;
  if (cam.D.size() >= 14 && (k[12] != 0 || k[13] != 0)) {
    const cv::Vec3d t = tilt_matrix(k[12], k[13]) * cv::Vec3d(xd, yd, 1);
    const double inv = t[2] != 0 ? 1.0 / t[2] : 1.0;
    tx = t[0] * inv;
    ty = t[1] * inv;
  }
  return {cam.K(0, 0) * tx + cam.K(0, 2), cam.K(1, 1) * ty + cam.K(1, 2)};
}

stereo::RectTable build_rect_table(const StereoCalibration& calib, int grid_shift) {
  if (grid_shift < stereo::RectTable::kMinGridShift ||
      grid_shift > stereo::RectTable::kMaxGridShift) {
    throw Error(
        fmt::format("grid spacing must be 8, 16, 32 or 64 (shift 3..6), not shift {}", grid_shift));
  }
  if (std::string e = calib.validate(); !e.empty()) throw Error(e);
  if (!calib.rectified) throw Error("calibration has no rectification (R1, R2, P1, P2)");
  stereo::RectTable t =
      stereo::RectTable::identity(calib.image_width, calib.image_height, grid_shift);
  constexpr double kScale = 1 << stereo::RectTable::kNodeFracBits;
  const double limit = 2.0 * std::max(t.width, t.height) * kScale;
  const int step = 1 << grid_shift;
  for (int c = 0; c < 2; ++c) {
    const CameraModel& cam = c == 0 ? calib.left : calib.right;
    stereo::RectGrid& g = c == 0 ? t.left : t.right;
    for (int j = 0; j < t.nodes_y; ++j) {
      for (int i = 0; i < t.nodes_x; ++i) {
        const cv::Point2d p = raw_source_point(cam, i * step, j * step);
        const double x = std::round(p.x * kScale);
        const double y = std::round(p.y * kScale);
        if (!(std::abs(x) <= limit && std::abs(y) <= limit)) {
          throw Error(fmt::format(
              "rectification maps node ({}, {}) of the {} camera to ({:.1f}, {:.1f}), far outside "
              "the image",
              i * step, j * step, c == 0 ? "left" : "right", p.x, p.y));
        }
        const std::size_t k = static_cast<std::size_t>(j) * t.nodes_x + i;
        g.x[k] = static_cast<std::int32_t>(x);
        g.y[k] = static_cast<std::int32_t>(y);
      }
    }
  }
  if (std::string e = t.validate(); !e.empty()) throw Error(e);
  return t;
}

LineBufferStats line_buffer_stats(const stereo::RectTable& t) {
  if (std::string e = t.validate(); !e.empty()) throw Error(e);
  LineBufferStats s;
  const int h = t.height;
  constexpr int kFrac = stereo::RectTable::kSampleFracBits;
  for (int c = 0; c < 2; ++c) {
    const stereo::RectGrid& g = c == 0 ? t.left : t.right;
    s.lo[c].resize(h);
    s.hi[c].resize(h);
    for (int y = 0; y < h; ++y) {
      int lo = std::numeric_limits<int>::max();
      int hi = std::numeric_limits<int>::min();
      for (int x = 0; x < t.width; ++x) {
        const int iy = stereo::rect_source_point(t, g, x, y).y >> kFrac;
        lo = std::min(lo, iy);
        hi = std::max(hi, iy + 1);
      }
      s.lo[c][y] = std::clamp(lo, 0, h - 1);
      s.hi[c][y] = std::clamp(hi, 0, h - 1);
    }
    s.keep[c].resize(h);
    int keep = std::numeric_limits<int>::max();
    for (int y = h - 1; y >= 0; --y) {
      keep = std::min(keep, s.lo[c][y]);
      s.keep[c][y] = keep;
    }
  }
  s.ready.resize(h);
  int ready = 0;
  s.max_lead = std::numeric_limits<int>::min();
  s.min_lead = std::numeric_limits<int>::max();
  for (int y = 0; y < h; ++y) {
    ready = std::max({ready, s.hi[0][y], s.hi[1][y]});
    s.ready[y] = ready;
    s.max_lead = std::max(s.max_lead, ready - y);
    s.min_lead = std::min(s.min_lead, ready - y);
    for (int c = 0; c < 2; ++c) {
      s.rows_camera[c] = std::max(s.rows_camera[c], ready - s.keep[c][y] + 1);
    }
  }
  s.rows = std::max(s.rows_camera[0], s.rows_camera[1]);
  return s;
}

TableMemory table_memory(const stereo::RectTable& t, int line_buffer_rows) {
  TableMemory m;
  m.nodes_per_camera = static_cast<long>(t.nodes_x) * t.nodes_y;
  std::int64_t lo = 0, hi = 0;
  for (const stereo::RectGrid* g : {&t.left, &t.right}) {
    for (const std::vector<std::int32_t>* v : {&g->x, &g->y}) {
      for (std::int32_t value : *v) {
        lo = std::min<std::int64_t>(lo, value);
        hi = std::max<std::int64_t>(hi, value);
      }
    }
  }
  m.coord_bits = signed_bits(lo, hi);
  m.table_bits = 2L * m.nodes_per_camera * 2 * m.coord_bits;
  m.line_buffer_bits = 2L * line_buffer_rows * t.width * 8;
  return m;
}

}  // namespace glasses::calib

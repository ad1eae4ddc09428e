// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "glasses/ground/robust.hpp"

namespace glasses::ground::synthetic {

CameraGeometry glasses_geometry() {
  CameraGeometry g;
  g.width = 320;
  g.height = 240;
  g.focal_px = 260;
  g.cx = 159.5;
  g.cy = 119.5;
  g.baseline_m = 0.06;
  g.height_m = 1.6;
  g.tilt_rad = 45.0 * std::numbers::pi / 180.0;
  return g;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Ray/box slab intersection in world coordinates; returns the entry parameter or inf.
double hit_box(const double o[3], const double d[3], const double lo[3], const double hi[3]) {
  double t0 = 1e-9, t1 = kInf;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < lo[k] || o[k] > hi[k]) return kInf;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return kInf;
  }
  return t0;
}

}  // namespace

void render(const CameraGeometry& g, const Scene& s, cv::Mat& out) {
  out.create(g.height, g.width, CV_16UC1);
  const double ct = std::cos(g.tilt_rad), st = std::sin(g.tilt_rad);
  const double cr = std::cos(s.roll_rad), sr = std::sin(s.roll_rad);
  const double h = g.height_m;
  const double o[3] = {0, 0, 0};
  Rng rng(s.seed);
  for (int v = 0; v < g.height; ++v) {
    auto* row = out.ptr<std::uint16_t>(v);
    for (int u = 0; u < g.width; ++u) {
      // Raw (rolled) camera ray; undo the roll: P = Rz(-roll) P'.
      const double xr = u - g.cx, yr = v - g.cy;
      const double xc = cr * xr + sr * yr;
      const double yc = -sr * xr + cr * yr;
      const double zc = g.focal_px;
      // Camera (y down, pitched down by tilt) to world (y up): y_down = yc cos + zc sin.
      const double dw[3] = {xc, -(yc * ct + zc * st), -yc * st + zc * ct};
      double t = kInf;
      if (dw[1] < 0) {
        t = -h / dw[1];
        const double px = t * dw[0], pz = t * dw[2];
        for (const Hole& ho : s.holes) {
          if (px >= ho.x0 && px <= ho.x1 && pz >= ho.z0 && pz <= ho.z1) {
            const double t2 = -(h + ho.depth_m) / dw[1];
            const double qx = t2 * dw[0], qz = t2 * dw[2];
            if (qx >= ho.x0 && qx <= ho.x1 && qz >= ho.z0 && qz <= ho.z1) {
              t = t2;
            } else if (dw[2] > 0) {
              t = std::min(t2, ho.z1 / dw[2]);  // the far wall of the hole
            }
          }
        }
      }
      if (s.wall_z > 0 && dw[2] > 0) t = std::min(t, s.wall_z / dw[2]);
      for (const Box& b : s.boxes) {
        const double lo[3] = {b.x0, -h + b.bottom, b.z0}, hi[3] = {b.x1, -h + b.top, b.z1};
        t = std::min(t, hit_box(o, dw, lo, hi));
      }
      std::uint16_t word = 0;
      if (t < kInf && t * std::sqrt(dw[0] * dw[0] + dw[1] * dw[1] + dw[2] * dw[2]) < 50.0) {
        // Point = t * ray with camera z = t * f, so d = f B / (t f) = B / t.
        double d = g.baseline_m / t;
        if (s.noise_px > 0) {
          const double u1 = std::max(rng.uniform(), 1e-12), u2 = rng.uniform();
          d += s.noise_px * std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
        }
        word = static_cast<std::uint16_t>(std::clamp(std::lround(8 * d), 1L, 65534L));
      }
      if (s.dropout > 0 && rng.uniform() < s.dropout) word = 0;
      row[u] = word;
    }
  }
  for (const cv::Rect& r : s.invalid) {
    out(r & cv::Rect(0, 0, g.width, g.height)).setTo(0);
  }
}

LineData make_line_data(int n, double inlier_ratio, double a, double b, double sigma, int rows,
                        double y_max, Rng& rng) {
  LineData out;
  out.a = a;
  out.b = b;
  out.points.reserve(n);
  auto gauss = [&rng] {
    const double u1 = std::max(rng.uniform(), 1e-12), u2 = rng.uniform();
    return std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  };
  out.inliers = static_cast<int>(std::lround(inlier_ratio * n));
  for (int i = 0; i < out.inliers; ++i) {
    const double x = rng.below(static_cast<std::uint32_t>(rows));
    out.points.push_back({x, a * x + b + sigma * gauss(), 1.0});
  }
  const int outliers = n - out.inliers;
  double seg_y[3], seg_x0[3], seg_len[3];
  for (int k = 0; k < 3; ++k) {
    seg_y[k] = y_max * (0.2 + 0.6 * rng.uniform());
    seg_len[k] = rows * (0.15 + 0.25 * rng.uniform());
    seg_x0[k] = (rows - seg_len[k]) * rng.uniform();
  }
  for (int i = 0; i < outliers; ++i) {
    if (i % 2 == 0) {
      const double x = rng.below(static_cast<std::uint32_t>(rows));
      out.points.push_back({x, y_max * rng.uniform(), 1.0});
    } else {
      const int k = (i / 2) % 3;
      const double x = std::floor(seg_x0[k] + seg_len[k] * rng.uniform());
      out.points.push_back({x, seg_y[k] + sigma * gauss(), 1.0});
    }
  }
  // Shuffle so that inliers are not first.
  for (int i = n - 1; i > 0; --i) {
    std::swap(out.points[i], out.points[rng.below(static_cast<std::uint32_t>(i + 1))]);
  }
  return out;
}

double line_error(double a, double b, double a0, double b0, int rows) {
  const double e0 = std::abs(b - b0);
  const double e1 = std::abs((a - a0) * (rows - 1) + (b - b0));
  return std::max(e0, e1);
}

}  // namespace glasses::ground::synthetic

// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "glasses/stereo/error.hpp"

namespace glasses::ground {

void CameraGeometry::validate() const {
  auto bad = [](const char* key, const char* allowed) {
    throw Error(std::string("camera geometry: ") + key + " must be " + allowed);
  };
  if (!(focal_px > 0) || !std::isfinite(focal_px)) bad("focal_px", "> 0");
  if (width < 16 || width > 8192) bad("width", "in [16, 8192]");
  if (height < 16 || height > 8192) bad("height", "in [16, 8192]");
  if (!std::isfinite(cx) || cx < 0 || cx > width) bad("cx", "in [0, width]");
  if (!std::isfinite(cy) || cy < 0 || cy > height) bad("cy", "in [0, height]");
  if (!(baseline_m > 0) || !std::isfinite(baseline_m)) bad("baseline_m", "> 0");
  if (!(height_m > 0) || !std::isfinite(height_m)) bad("height_m", "> 0");
  if (!(std::abs(tilt_rad) < 1.5)) bad("tilt_rad", "in (-1.5, 1.5)");
}

GroundLine nominal_ground_line(const CameraGeometry& g) {
  const double k = g.baseline_m / g.height_m;
  const double c = std::cos(g.tilt_rad);
  const double s = std::sin(g.tilt_rad);
  return {k * c, k * (g.focal_px * s - g.cy * c)};
}

bool plane_from_line(const GroundLine& line, const CameraGeometry& g, double& height_m,
                     double& tilt_rad) {
  if (!(line.a > 0)) return false;
  // a = k cos(theta), b + a cy = k f sin(theta), k = B / h.
  const double ks = (line.b + line.a * g.cy) / g.focal_px;
  const double k = std::hypot(line.a, ks);
  height_m = g.baseline_m / k;
  tilt_rad = std::atan2(ks, line.a);
  return true;
}

double ray_depression_rad(const CameraGeometry& g, double v) {
  return g.tilt_rad + std::atan((v - g.cy) / g.focal_px);
}

DistanceRange visible_distances(const CameraGeometry& g, double height_above_ground_m, double v_top,
                                double v_bottom) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kQuarter = std::numbers::pi / 2;
  // A point at horizontal distance x and height y is seen at depression psi = atan2(h - y, x); it
  // lies within the rows when depression(v_top) <= psi <= depression(v_bottom).
  const double top = std::max(ray_depression_rad(g, v_top), -kQuarter);
  const double bottom = std::min(ray_depression_rad(g, v_bottom), kQuarter);
  const double drop = g.height_m - height_above_ground_m;  // > 0: below the camera
  DistanceRange r;
  if (!(top <= bottom)) return r;
  if (drop > 0) {
    // psi falls from 90 deg (x = 0) to 0 (x -> inf).
    if (bottom <= 0) return r;
    r.near_m = bottom >= kQuarter ? 0.0 : drop / std::tan(bottom);
    r.far_m = top <= 0 ? kInf : drop / std::tan(top);
  } else if (drop < 0) {
    // psi rises from -90 deg (x = 0) to 0 (x -> inf).
    if (top >= 0) return r;
    r.near_m = top <= -kQuarter ? 0.0 : -drop / std::tan(-top);
    r.far_m = bottom >= 0 ? kInf : -drop / std::tan(-bottom);
  } else if (top <= 0 && bottom >= 0) {
    r.far_m = kInf;  // the camera's own level: seen at every distance
  }
  return r;
}

HeightBand visible_heights(const CameraGeometry& g, double distance_m, double v_top,
                           double v_bottom) {
  HeightBand b;
  const double top = ray_depression_rad(g, v_top);
  const double bottom = ray_depression_rad(g, v_bottom);
  if (!(distance_m > 0) || !(top <= bottom) || !(top > -std::numbers::pi / 2)) return b;
  b.highest_m = g.height_m - distance_m * std::tan(top);
  b.lowest_m = bottom >= std::numbers::pi / 2
                   ? 0.0
                   : std::max(0.0, g.height_m - distance_m * std::tan(bottom));
  b.visible = b.highest_m >= 0;
  if (!b.visible) b.highest_m = b.lowest_m = 0;
  return b;
}

}  // namespace glasses::ground

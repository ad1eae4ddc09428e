// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/geometry.hpp"

#include <cmath>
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

}  // namespace glasses::ground

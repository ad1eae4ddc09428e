// SPDX-License-Identifier: Apache-2.0
#include "glasses/stereo/config.hpp"

#include <fmt/format.h>

namespace glasses::stereo {

int census_width(CensusWindow w) {
  switch (w) {
    case CensusWindow::k5x5:
      return 5;
    case CensusWindow::k7x7:
      return 7;
    case CensusWindow::k9x7:
      return 9;
  }
  return 0;
}

int census_height(CensusWindow w) {
  switch (w) {
    case CensusWindow::k5x5:
      return 5;
    case CensusWindow::k7x7:
      return 7;
    case CensusWindow::k9x7:
      return 7;
  }
  return 0;
}

int census_bits(CensusWindow w) {
  return census_width(w) * census_height(w) - 1;
}

int max_p2(CensusWindow w) {
  return kMaxPathValue - census_bits(w);
}

std::string_view to_string(CensusWindow w) {
  switch (w) {
    case CensusWindow::k5x5:
      return "5x5";
    case CensusWindow::k7x7:
      return "7x7";
    case CensusWindow::k9x7:
      return "9x7";
  }
  return "?";
}

std::string_view to_string(SubpixelFit f) {
  switch (f) {
    case SubpixelFit::kEquiangular:
      return "equiangular";
    case SubpixelFit::kParabola:
      return "parabola";
  }
  return "?";
}

bool parse_census_window(std::string_view text, CensusWindow& out) {
  for (CensusWindow w : {CensusWindow::k5x5, CensusWindow::k7x7, CensusWindow::k9x7}) {
    if (text == to_string(w)) {
      out = w;
      return true;
    }
  }
  return false;
}

bool parse_subpixel_fit(std::string_view text, SubpixelFit& out) {
  for (SubpixelFit f : {SubpixelFit::kEquiangular, SubpixelFit::kParabola}) {
    if (text == to_string(f)) {
      out = f;
      return true;
    }
  }
  return false;
}

std::string StereoConfig::validate_parameters() const {
  if (disparities != 32 && disparities != 64 && disparities != 128) {
    return fmt::format("disparities must be 32, 64 or 128, not {}", disparities);
  }
  if (p1 < 0 || p1 > kMaxP1) return fmt::format("P1 must be in 0..{}, not {}", kMaxP1, p1);
  if (p2 < p1 || p2 > max_p2(census)) {
    return fmt::format("P2 must be in P1..{} (P1 = {}; at most 255 - {} for the {} window), not {}",
                       max_p2(census), p1, census_bits(census), to_string(census), p2);
  }
  if (edge_threshold < 0 || edge_threshold > kMaxEdgeThreshold) {
    return fmt::format("edge threshold must be in 0..{} (0 = off), not {}", kMaxEdgeThreshold,
                       edge_threshold);
  }
  if (uniqueness < 0 || uniqueness > kMaxUniqueness) {
    return fmt::format("uniqueness must be in 0..{} percent, not {}", kMaxUniqueness, uniqueness);
  }
  if (lr_tolerance < -1 || lr_tolerance > kMaxLrTolerance) {
    return fmt::format("left-right tolerance must be -1 (off) or 0..{}, not {}", kMaxLrTolerance,
                       lr_tolerance);
  }
  return {};
}

std::string StereoConfig::validate() const {
  std::string e = validate_parameters();
  if (!e.empty()) return e;
  if (width <= disparities) {
    return fmt::format("image width {} must be larger than the disparity range {}", width,
                       disparities);
  }
  if (height < census_height(census)) {
    return fmt::format("image height {} is below the census window height {}", height,
                       census_height(census));
  }
  return {};
}

bool operator==(const StereoConfig& a, const StereoConfig& b) {
  return a.width == b.width && a.height == b.height && a.disparities == b.disparities &&
         a.census == b.census && a.p1 == b.p1 && a.p2 == b.p2 &&
         a.edge_threshold == b.edge_threshold && a.uniqueness == b.uniqueness &&
         a.lr_tolerance == b.lr_tolerance && a.fit == b.fit && a.median == b.median;
}

std::string describe(const StereoConfig& c) {
  return fmt::format("D{} {} P1={} P2={} E={} U={} LR={} {}{}", c.disparities, to_string(c.census),
                     c.p1, c.p2, c.edge_threshold, c.uniqueness,
                     c.lr_tolerance < 0 ? std::string("off") : std::to_string(c.lr_tolerance),
                     to_string(c.fit), c.median ? " median" : "");
}

}  // namespace glasses::stereo

// SPDX-License-Identifier: Apache-2.0
#include "stereo_options.hpp"

#include <fmt/format.h>

#include "glasses/stereo/error.hpp"

namespace glasses::app {
namespace {
constexpr int kUnset = -1000;
}

void StereoOptions::add_to(CLI::App& cmd) {
  const stereo::StereoConfig defaults;
  cmd.add_option("--engine", engine, "stereo engine: fast, model, reference, sgbm, rtl")
      ->capture_default_str();
  cmd.add_option("--threads", threads, "worker threads of the engine")->capture_default_str();
  cmd.add_option("--disparities", disparities, "disparity range D: 32, 64 or 128")
      ->capture_default_str();
  cmd.add_option(
      "--census", census,
      fmt::format("census window 5x5, 7x7 or 9x7 (default {})", to_string(defaults.census)));
  cmd.add_option("--p1", p1,
                 fmt::format("SGM penalty P1, 0..{} (default {})", stereo::kMaxP1, defaults.p1));
  cmd.add_option("--p2", p2,
                 fmt::format("SGM penalty P2, P1..255-N: {} for 9x7, {} for 7x7, {} for 5x5 "
                             "(default {})",
                             stereo::max_p2(stereo::CensusWindow::k9x7),
                             stereo::max_p2(stereo::CensusWindow::k7x7),
                             stereo::max_p2(stereo::CensusWindow::k5x5), defaults.p2));
  cmd.add_option("--edge-threshold", edge_threshold,
                 fmt::format("intensity step from which P2 is halved, 0 = off (default {})",
                             defaults.edge_threshold));
  cmd.add_option("--uniqueness", uniqueness,
                 fmt::format("uniqueness in percent, 0 = off (default {})", defaults.uniqueness));
  cmd.add_option(
      "--lr-tolerance", lr_tolerance,
      fmt::format("left-right tolerance in pixels, -1 = off (default {})", defaults.lr_tolerance));
  cmd.add_option(
      "--fit", fit,
      fmt::format("subpixel fit: equiangular or parabola (default {})", to_string(defaults.fit)));
  cmd.add_option("--median", median,
                 fmt::format("3x3 median: on or off (default {})", defaults.median ? "on" : "off"));
}

stereo::StereoConfig StereoOptions::config(int width, int height) const {
  stereo::StereoConfig c;
  c.width = width;
  c.height = height;
  c.disparities = disparities;
  if (!census.empty() && !stereo::parse_census_window(census, c.census)) {
    throw Error(fmt::format("--census must be 5x5, 7x7 or 9x7, not '{}'", census));
  }
  if (!fit.empty() && !stereo::parse_subpixel_fit(fit, c.fit)) {
    throw Error(fmt::format("--fit must be equiangular or parabola, not '{}'", fit));
  }
  if (!median.empty()) {
    if (median == "on") {
      c.median = true;
    } else if (median == "off") {
      c.median = false;
    } else {
      throw Error(fmt::format("--median must be on or off, not '{}'", median));
    }
  }
  if (p1 != kUnset) c.p1 = p1;
  if (p2 != kUnset) c.p2 = p2;
  if (edge_threshold != kUnset) c.edge_threshold = edge_threshold;
  if (uniqueness != kUnset) c.uniqueness = uniqueness;
  if (lr_tolerance != kUnset) c.lr_tolerance = lr_tolerance;
  const std::string problem = c.validate_parameters();
  if (!problem.empty()) throw Error(problem);
  if (threads < 1) throw Error(fmt::format("--threads must be >= 1, not {}", threads));
  return c;
}

}  // namespace glasses::app

// SPDX-License-Identifier: Apache-2.0
// Command-line options of the stereo pipeline, shared by every subcommand that runs an engine.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "glasses/stereo/config.hpp"

namespace glasses::app {

struct StereoOptions {
  std::string engine = "fast";
  int threads = 1;
  int disparities = 64;
  std::string census;
  std::string fit;
  std::string median;
  int p1 = -1000, p2 = -1000, edge_threshold = -1000, uniqueness = -1000, lr_tolerance = -1000;

  /// Adds --engine, --threads, --disparities, --census, --p1, --p2, --edge-threshold, --uniqueness,
  /// --lr-tolerance,
  /// --fit, --median to a subcommand.
  void add_to(CLI::App& cmd);
  /// The pipeline config for images of the given size; throws glasses::Error on a bad value.
  [[nodiscard]] stereo::StereoConfig config(int width, int height) const;
};

}  // namespace glasses::app

// SPDX-License-Identifier: Apache-2.0
// `glasses calib`: the stereo calibration tools (docs/calibration.md).
//   check        statistics of the compressed rectification table (error, line buffer, memory)
//   rectify      R1/R2/P1/P2/Q with cv::stereoRectify, written into a complete file (dev build)
//   make-default write the shipped default calibration (dev build)
// Links glasses_calib, CLI11 and, in the development build, glasses_calib_dev (which defines
// GLASSES_CALIB_DEV); without it `check` prints what the device can compute and the other two
// refuse.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "glasses/calib/calibration.hpp"
#include "glasses/calib/rect_build.hpp"
#include "glasses/stereo/error.hpp"
#include "glasses/stereo/rect_table.hpp"

#ifdef GLASSES_CALIB_DEV
#include "glasses/calib/dev.hpp"
#endif

namespace glasses::app {

void add_calib_command(CLI::App& parent, std::function<int()>& run);

namespace {

constexpr int kOk = 0;
constexpr int kBadInput = 2;

struct CalibArgs {
  std::string calib;
  std::string out;
  std::string size;
  std::string image_left;
  std::string image_right;
  int grid = 0;  // 0 = all four
  bool rows = false;
};

int grid_shift_of(int grid) {
  int s = 0;
  while ((1 << s) < grid) ++s;
  return s;
}

void print_geometry(const std::string& path, const calib::StereoCalibration& c) {
  const calib::RectifiedGeometry g = c.geometry();
  std::printf(
      "%s: %dx%d, f %.3f px, cx %.3f, cy %.3f, baseline %.4f m, mounted %.2f m high, "
      "tilted %.1f deg down\n",
      path.c_str(), g.width, g.height, g.f, g.cx, g.cy, g.baseline_m, g.mount_height_m,
      g.mount_tilt_deg);
}

int run_check(const CalibArgs& a) {
#ifdef GLASSES_CALIB_DEV
  const calib::StereoCalibration c = calib::load_calibration_or_rectify(a.calib);
#else
  const calib::StereoCalibration c = calib::load_calibration(a.calib);
#endif
  print_geometry(a.calib, c);
  std::vector<int> grids = {8, 16, 32, 64};
  if (a.grid != 0) grids = {a.grid};

#ifdef GLASSES_CALIB_DEV
  const calib::FullMaps maps = calib::opencv_maps(c);
  cv::Mat images[2];
  if (a.image_left.empty() != a.image_right.empty()) {
    throw Error("give both --image-left and --image-right, or neither");
  }
  if (!a.image_left.empty()) {
    images[0] = calib::load_grey_image(a.image_left, c.image_width, c.image_height);
    images[1] = calib::load_grey_image(a.image_right, c.image_width, c.image_height);
    std::printf("pixel error on %s, %s (resized to %dx%d)\n", a.image_left.c_str(),
                a.image_right.c_str(), c.image_width, c.image_height);
  } else {
    images[0] = calib::test_pattern(c.image_width, c.image_height, 1);
    images[1] = calib::test_pattern(c.image_width, c.image_height, 2);
    std::printf("pixel error on the synthetic test pattern (seeds 1, 2)\n");
  }
  std::printf(
      "coordinate error: interpolated 1/32-px source point vs cv::initUndistortRectifyMap "
      "(px); pixel error: stereo::rectify vs cv::remap INTER_LINEAR (grey levels)\n");
  std::printf("%4s %6s %9s %9s %9s %6s %7s %7s %4s %4s %5s %5s %6s %10s %10s\n", "grid", "nodes",
              "node max", "crd max", "crd mean", "px max", "px mean", "px>1 %", "R", "R_L", "R_R",
              "lead", "wait0", "table bit", "lines bit");
#else
  std::printf("(device build: no comparison with OpenCV's maps)\n");
  std::printf("%4s %6s %4s %4s %5s %5s %6s %10s %10s\n", "grid", "nodes", "R", "R_L", "R_R", "lead",
              "wait0", "table bit", "lines bit");
#endif
  for (int grid : grids) {
    const stereo::RectTable t = calib::build_rect_table(c, grid_shift_of(grid));
    const calib::LineBufferStats lb = calib::line_buffer_stats(t);
    const calib::TableMemory mem = calib::table_memory(t, lb.rows);
#ifdef GLASSES_CALIB_DEV
    const calib::TableError e = calib::measure_table_error(c, t, maps, images);
    std::printf("%4d %6ld %9.6f %9.4f %9.4f %6d %7.4f %7.3f %4d %4d %5d %5d %6d %10ld %10ld\n",
                grid, mem.nodes_per_camera, e.node_max_px, e.coord_max_px, e.coord_mean_px,
                e.pixel_max, e.pixel_mean, 100.0 * e.pixel_over1, lb.rows, lb.rows_camera[0],
                lb.rows_camera[1], lb.max_lead, lb.ready[0], mem.table_bits, mem.line_buffer_bits);
#else
    std::printf("%4d %6ld %4d %4d %5d %5d %6d %10ld %10ld\n", grid, mem.nodes_per_camera, lb.rows,
                lb.rows_camera[0], lb.rows_camera[1], lb.max_lead, lb.ready[0], mem.table_bits,
                mem.line_buffer_bits);
#endif
    if (a.rows) {
      std::printf("  row: lo_L hi_L lo_R hi_R ready (raw rows; output row waits for `ready`)\n");
      for (int y = 0; y < t.height; ++y) {
        std::printf("  %3d: %4d %4d %4d %4d %5d\n", y, lb.lo[0][y], lb.hi[0][y], lb.lo[1][y],
                    lb.hi[1][y], lb.ready[y]);
      }
    }
  }
  std::printf(
      "nodes per camera; table bits = 2 cameras x nodes x 2 coordinates x signed bits; "
      "R = raw rows per camera (docs/stereo-pipeline.md, Line buffer); lead = max over y "
      "of ready(y) - y; wait0 = raw row output row 0 waits for; lines bit = 2 x R x W x 8\n");
  return kOk;
}

int run_rectify(const CalibArgs& a) {
#ifdef GLASSES_CALIB_DEV
  calib::StereoCalibration c = calib::read_calibration(a.calib);
  calib::stereo_rectify(c);
  calib::write_calibration(a.out, c);
  print_geometry(a.out, c);
  return kOk;
#else
  (void)a;
  throw Error("`glasses calib rectify` needs a development build (OpenCV calib3d)");
#endif
}

int run_make_default(const CalibArgs& a) {
#ifdef GLASSES_CALIB_DEV
  const int width = a.size == "752x480" ? 752 : 320;
  const int height = a.size == "752x480" ? 480 : 240;
  const calib::StereoCalibration c = calib::make_default_calibration(width, height);
  calib::write_calibration(a.out, c);
  print_geometry(a.out, c);
  return kOk;
#else
  (void)a;
  throw Error("`glasses calib make-default` needs a development build (OpenCV calib3d)");
#endif
}

/// Runs one tool, turning glasses::Error into a one-line message and exit status 2.
int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    std::fprintf(stderr, "glasses calib: %s\n", e.what());
    return kBadInput;
  }
}

}  // namespace

void add_calib_command(CLI::App& parent, std::function<int()>& run) {
  auto args = std::make_shared<CalibArgs>();
  CLI::App* cmd =
      parent.add_subcommand("calib", "stereo calibration and rectification table tools");
  cmd->require_subcommand(1);

  CLI::App* check = cmd->add_subcommand(
      "check", "error, line buffer and memory of the compressed rectification table");
  check->add_option("--calib", args->calib, "stereo calibration file (YAML/XML)")->required();
  check->add_option("--grid", args->grid, "node spacing (default: all of 8, 16, 32, 64)")
      ->check(CLI::IsMember({8, 16, 32, 64}));
  check->add_option("--image-left", args->image_left,
                    "raw left image for the pixel error (default: a synthetic pattern)");
  check->add_option("--image-right", args->image_right, "raw right image for the pixel error");
  check->add_flag("--rows", args->rows, "also list, per output row, the raw rows it needs");
  check->callback(
      [args, &run] { run = [args] { return guarded([&] { return run_check(*args); }); }; });

  CLI::App* rectify = cmd->add_subcommand(
      "rectify", "compute R1/R2/P1/P2/Q with cv::stereoRectify and write a complete file");
  rectify->add_option("--calib", args->calib, "input calibration (K1 D1 K2 D2 R T ...)")
      ->required();
  rectify->add_option("--out", args->out, "output calibration (.yaml, .yml, .xml or .json)")
      ->required();
  rectify->callback(
      [args, &run] { run = [args] { return guarded([&] { return run_rectify(*args); }); }; });

  CLI::App* make_default =
      cmd->add_subcommand("make-default", "write the default glasses calibration");
  make_default->add_option("--out", args->out, "output file (.yaml, .yml, .xml or .json)")
      ->required();
  make_default->add_option("--size", args->size, "image size")
      ->required()
      ->check(CLI::IsMember({"320x240", "752x480"}));
  make_default->callback(
      [args, &run] { run = [args] { return guarded([&] { return run_make_default(*args); }); }; });
}

}  // namespace glasses::app

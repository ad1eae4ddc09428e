// SPDX-License-Identifier: Apache-2.0
// `glasses calib ...` (host/app/cmd_calib.cpp): exit statuses and the files it writes.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "glasses/calib/calibration.hpp"
#include "test_util.hpp"

namespace glasses::app {
void add_calib_command(CLI::App& parent, std::function<int()>& run);
}

namespace glasses::calib {
namespace {

using testing::default_file;
using testing::ScratchDir;

/// Exit status of `glasses <args>`; -1 when the command line does not parse.
int run_cli(std::vector<std::string> args) {
  CLI::App app;
  std::function<int()> run;
  app::add_calib_command(app, run);
  args.insert(args.begin(), "glasses");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
    return -1;
  }
  return run ? run() : -2;
}

TEST(CalibCommand, MakeDefaultWritesTheShippedFile) {
  ScratchDir dir;
  const std::string out = dir.file("d.yaml");
  ASSERT_EQ(run_cli({"calib", "make-default", "--out", out, "--size", "320x240"}), 0);
  const StereoCalibration made = load_calibration(out);
  const StereoCalibration shipped = load_calibration(default_file("320x240"));
  EXPECT_EQ(made.left.K, shipped.left.K);
  EXPECT_NEAR(made.geometry().f, shipped.geometry().f, 1e-9);
  EXPECT_EQ(run_cli({"calib", "make-default", "--out", out, "--size", "640x480"}), -1);
  EXPECT_EQ(run_cli({"calib", "make-default", "--out", dir.file("x.txt"), "--size", "320x240"}), 2);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.txt")));
}

TEST(CalibCommand, RectifyCompletesAFileWithoutRectification) {
  ScratchDir dir;
  StereoCalibration raw = load_calibration(default_file("320x240"));
  raw.rectified = false;
  const std::string in = dir.file("raw.xml");
  write_calibration(in, raw);
  ASSERT_FALSE(read_calibration(in).rectified);
  const std::string out = dir.file("rectified.yaml");
  ASSERT_EQ(run_cli({"calib", "rectify", "--calib", in, "--out", out}), 0);
  const StereoCalibration c = load_calibration(out);
  EXPECT_TRUE(c.Q.has_value());
  EXPECT_NEAR(c.geometry().f, load_calibration(default_file("320x240")).geometry().f, 1e-9);
  // Bad input: exit 2, and no output file.
  const std::string out2 = dir.file("never.yaml");
  EXPECT_EQ(run_cli({"calib", "rectify", "--calib", dir.file("missing.yaml"), "--out", out2}), 2);
  EXPECT_FALSE(std::filesystem::exists(out2));
}

TEST(CalibCommand, CheckRunsOnTheDefaultsAndRefusesBadInput) {
  EXPECT_EQ(run_cli({"calib", "check", "--calib", default_file("320x240"), "--grid", "16"}), 0);
  EXPECT_EQ(run_cli({"calib", "check", "--calib", default_file("320x240"), "--grid", "12"}), -1);
  EXPECT_EQ(run_cli({"calib", "check", "--calib", "/nonexistent.yaml"}), 2);
  EXPECT_EQ(run_cli({"calib", "check", "--calib", default_file("320x240"), "--image-left",
                     default_file("320x240")}),
            2);
  EXPECT_EQ(run_cli({"calib"}), -1);
}

}  // namespace
}  // namespace glasses::calib

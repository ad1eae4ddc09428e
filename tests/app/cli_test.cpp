// SPDX-License-Identifier: Apache-2.0
// `glasses stereo` end to end: a real pair gives the 16-bit PNG of the specification; every bad
// input gives exit status 2, a one-line error naming the problem, and no output file.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "cli_support.hpp"

namespace fs = std::filesystem;

namespace {

using Result = glasses::test::CliResult;

Result run(const std::string& args) {
  return glasses::test::run_glasses(args);
}

int lines(const std::string& s) {
  return glasses::test::count_lines(s);
}

class StereoCli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("glasses-cli-{}", ::getpid());
    fs::create_directories(dir_);
    teddy_ = fs::path(GLASSES_SOURCE_DIR) / "tests" / "data" / "middlebury" / "teddy";
    cv::Mat noise(60, 80, CV_8UC1);
    cv::randu(noise, 0, 255);
    small_ = (dir_ / "small.png").string();
    cv::imwrite(small_, noise);
    cv::Mat wide(60, 100, CV_8UC1);
    cv::randu(wide, 0, 255);
    other_size_ = (dir_ / "other.png").string();
    cv::imwrite(other_size_, wide);
    cv::Mat deep(60, 80, CV_16UC1, cv::Scalar(1000));
    deep_ = (dir_ / "deep.png").string();
    cv::imwrite(deep_, deep);
    out_ = (dir_ / "out.png").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  void expect_refused(const std::string& args, const std::string& fragment) {
    const Result r = run(args);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_EQ(lines(r.output), 1) << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out_)) << "output written despite the error";
    EXPECT_FALSE(fs::exists(out_ + ".partial"));
  }

  fs::path dir_, teddy_;
  std::string small_, other_size_, deep_, out_;
};

TEST_F(StereoCli, TeddyGivesSixteenBitWordsAndColourPicture) {
  const std::string colour = (dir_ / "colour.png").string();
  const Result r =
      run(fmt::format("stereo --left {} --right {} --out {} --color {} --disparities 64",
                      (teddy_ / "imL.png").string(), (teddy_ / "imR.png").string(), out_, colour));
  ASSERT_EQ(r.status, 0) << r.output;
  const cv::Mat d = cv::imread(out_, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(d.cols, 450);
  EXPECT_EQ(d.rows, 375);
  double lo = 0, hi = 0;
  cv::minMaxLoc(d, &lo, &hi);
  EXPECT_LE(hi, 8 * 63);
  EXPECT_GT(cv::countNonZero(d), d.total() * 9 / 10);
  const cv::Mat c = cv::imread(colour, cv::IMREAD_COLOR);
  EXPECT_GT(c.cols, 450);  // the legend sits on the right
}

TEST_F(StereoCli, MissingFile) {
  expect_refused(
      fmt::format("stereo --left {}/nope.png --right {} --out {}", dir_.string(), small_, out_),
      "does not exist");
}

TEST_F(StereoCli, DifferentSizes) {
  expect_refused(fmt::format("stereo --left {} --right {} --out {} --disparities 32", small_,
                             other_size_, out_),
                 "right image is 100x60");
}

TEST_F(StereoCli, WidthNotLargerThanDisparityRange) {
  expect_refused(
      fmt::format("stereo --left {} --right {} --out {} --disparities 128", small_, small_, out_),
      "must be larger than the disparity range");
}

TEST_F(StereoCli, SixteenBitInput) {
  expect_refused(
      fmt::format("stereo --left {} --right {} --out {} --disparities 32", deep_, deep_, out_),
      "not 8-bit");
}

TEST_F(StereoCli, UnknownEngine) {
  expect_refused(fmt::format("stereo --left {} --right {} --out {} --disparities 32 --engine magic",
                             small_, small_, out_),
                 "unknown engine 'magic'");
}

TEST_F(StereoCli, BadParameter) {
  expect_refused(
      fmt::format("stereo --left {} --right {} --out {} --disparities 48", small_, small_, out_),
      "disparities must be 32, 64 or 128");
  expect_refused(fmt::format("stereo --left {} --right {} --out {} --disparities 32 --p2 999",
                             small_, small_, out_),
                 "P2 must be in");
}

TEST_F(StereoCli, NotAnImage) {
  const std::string text = (dir_ / "text.png").string();
  {
    std::FILE* f = std::fopen(text.c_str(), "w");
    std::fputs("hello", f);
    std::fclose(f);
  }
  expect_refused(
      fmt::format("stereo --left {} --right {} --out {} --disparities 32", text, small_, out_),
      "cannot be read as an image");
}

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// RTL regression: the Verilated stereo_top against the bit-exact model, word by word and clock by
// clock (glasses/rtl/harness.hpp), for D32 5x5, D64 9x7 and D128 9x7, with random bubbles and
// back-pressure, frames of different sizes, truncated frames, reset in the middle of a frame, crops
// of the real scenes and one whole teddy. A failing comparison writes an FST next to the test.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "glasses/model/model.hpp"
#include "glasses/rtl/dut.hpp"
#include "glasses/rtl/harness.hpp"
#include "glasses/rtl/rtl_engine.hpp"
#include "glasses/stereo/engine.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::rtl {
namespace {

using stereo::CensusWindow;
using stereo::StereoConfig;

// A textured scene: a background plane, a nearer box and a slanted strip; right = left shifted.
void synthetic_pair(int w, int h, int dmax, std::uint32_t seed, cv::Mat& left, cv::Mat& right) {
  std::mt19937 rng(seed);
  cv::Mat tex(h, w + dmax + 8, CV_8UC1);
  cv::randu(tex, 0, 256);
  cv::GaussianBlur(tex, tex, cv::Size(3, 3), 0.8);
  left.create(h, w, CV_8UC1);
  right.create(h, w, CV_8UC1);
  const int bx = w / 4 + static_cast<int>(rng() % 8), by = h / 4, bw = w / 3, bh = h / 2;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int d = dmax / 5;
      if (x >= bx && x < bx + bw && y >= by && y < by + bh) d = (dmax * 3) / 4;
      if (x > (3 * w) / 4) d = dmax / 5 + (x - (3 * w) / 4) / 6;
      d = std::min(d, dmax - 2);
      left.at<std::uint8_t>(y, x) = tex.at<std::uint8_t>(y, x + dmax);
      // right(x') = left(x' + d): the left pixel x maps to right pixel x - d.
      right.at<std::uint8_t>(y, x) = tex.at<std::uint8_t>(y, std::min(x + dmax + d, tex.cols - 1));
    }
  }
  cv::Mat noise(h, w, CV_8UC1);
  cv::randu(noise, 0, 3);
  cv::add(right, noise, right);
}

StereoConfig config_for(const BuildInfo& b, int w, int h) {
  StereoConfig c;
  c.width = w;
  c.height = h;
  c.disparities = b.disparities;
  c.census = b.census_w == 5                        ? CensusWindow::k5x5
             : (b.census_h == 7 && b.census_w == 7) ? CensusWindow::k7x7
                                                    : CensusWindow::k9x7;
  return c;
}

FrameSpec frame(const BuildInfo& b, int w, int h, std::uint32_t seed) {
  FrameSpec f;
  synthetic_pair(w, h, b.disparities, seed, f.left, f.right);
  f.config = config_for(b, w, h);
  return f;
}

std::string fst_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("glasses_rtl_" + name + ".fst")).string();
}

void expect_ok(const SessionReport& r) {
  EXPECT_TRUE(r.ok()) << r.first_error << (r.trace_written ? " (FST written)" : "");
  EXPECT_EQ(r.mismatches, 0);
  EXPECT_EQ(r.flag_errors, 0);
  EXPECT_EQ(r.timing_errors, 0);
}

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("GLASSES_DATA")) return env;
  return std::filesystem::path(GLASSES_SOURCE_DIR) / ".." / "shared" / "data" / "stereo";
}

bool load_pair(const std::string& scene, cv::Mat& left, cv::Mat& right) {
  const auto dir = data_dir() / "middlebury_v2" / scene;
  if (!std::filesystem::exists(dir / "imL.png")) return false;
  left = cv::imread((dir / "imL.png").string(), cv::IMREAD_GRAYSCALE);
  right = cv::imread((dir / "imR.png").string(), cv::IMREAD_GRAYSCALE);
  return !left.empty() && !right.empty();
}

// ---- D32 5x5 ----

TEST(RtlD32, MatchesModelWithoutStalls) {
  auto dut = make_dut("d32_5x5");
  const SessionReport r =
      run_session(*dut, {frame(dut->info(), 48, 12, 1)}, {0.0, 0.0, 1, fst_path("d32_plain")});
  expect_ok(r);
  // One pixel per clock: W*H input clocks + LAT + the FIFO's clock, nothing else.
  const long lat = latency_steps(dut->info(), 48);
  EXPECT_EQ(r.frames[0].last_out_cycle - r.frames[0].first_in_cycle,
            static_cast<std::uint64_t>(48 * 12 - 1 + lat + 1));
}

TEST(RtlD32, MatchesModelWithBubblesAndBackpressure) {
  auto dut = make_dut("d32_5x5");
  expect_ok(
      run_session(*dut, {frame(dut->info(), 64, 16, 2)}, {0.3, 0.4, 7, fst_path("d32_stall")}));
}

TEST(RtlD32, ConsecutiveFramesOfDifferentSizesAndParameters) {
  auto dut = make_dut("d32_5x5");
  std::vector<FrameSpec> frames;
  frames.push_back(frame(dut->info(), 40, 9, 3));
  frames.push_back(frame(dut->info(), 71, 14, 4));
  frames.back().config.p1 = 4;
  frames.back().config.p2 = 60;
  frames.back().config.fit = stereo::SubpixelFit::kParabola;
  frames.push_back(frame(dut->info(), 33, 6, 5));
  frames.back().config.median = false;
  frames.back().config.lr_tolerance = -1;
  frames.back().config.uniqueness = 0;
  frames.back().config.edge_threshold = 0;
  frames.push_back(frame(dut->info(), 56, 10, 6));
  frames.back().config.lr_tolerance = 0;
  frames.back().config.uniqueness = 20;
  frames.back().config.p1 = 127;
  frames.back().config.p2 = 255;
  expect_ok(run_session(*dut, frames, {0.2, 0.2, 11, fst_path("d32_frames")}));
}

TEST(RtlD32, RecoversFromTruncatedFrameAndReset) {
  auto dut = make_dut("d32_5x5");
  const BuildInfo& b = dut->info();
  std::vector<FrameSpec> frames;
  frames.push_back(frame(b, 48, 12, 8));
  frames.back().truncate_after = 48 * 7 + 5;  // stops in row 7; its first words still match
  frames.push_back(frame(b, 50, 10, 9));
  frames.push_back(frame(b, 48, 12, 10));
  frames.back().truncate_after = 48 * 5 + 17;
  frames.back().reset_after = true;  // reset in the middle of a frame
  frames.push_back(frame(b, 45, 11, 11));
  const SessionReport r = run_session(*dut, frames, {0.1, 0.1, 5, fst_path("d32_trunc")});
  expect_ok(r);
  EXPECT_GT(r.frames[0].words_out, 0);
  EXPECT_EQ(r.frames[1].words_out, 50 * 10);
  EXPECT_EQ(r.frames[3].words_out, 45 * 11);
  // The truncated frame 0 is counted; the reset cleared the sticky bits afterwards.
  EXPECT_EQ(r.status & 1u, 0u) << "busy after the last frame";
}

TEST(RtlD32, FlagsStatusOnWrongEndOfLine) {
  auto dut = make_dut("d32_5x5");
  std::vector<FrameSpec> frames{frame(dut->info(), 40, 8, 12)};
  frames[0].bad_eol = true;
  const SessionReport r = run_session(*dut, frames, {0.0, 0.0, 1, ""});
  expect_ok(r);  // the words still follow the registers' image size
  EXPECT_NE(r.status & 2u, 0u) << "STATUS bit 1 (end-of-line mismatch) not set";
}

TEST(RtlD32, RealSceneCrops) {
  cv::Mat l, r;
  if (!load_pair("tsukuba", l, r)) GTEST_SKIP() << "no stereo data at " << data_dir();
  auto dut = make_dut("d32_5x5");
  std::vector<FrameSpec> frames;
  for (const cv::Rect roi : {cv::Rect(100, 100, 96, 24), cv::Rect(0, 0, 64, 16)}) {
    FrameSpec f;
    f.left = l(roi).clone();
    f.right = r(roi).clone();
    f.config = config_for(dut->info(), roi.width, roi.height);
    frames.push_back(f);
  }
  expect_ok(run_session(*dut, frames, {0.1, 0.1, 3, fst_path("d32_tsukuba")}));
}

TEST(RtlD32, CoverageSummary) {
  auto dut = make_dut("d32_5x5");
  std::vector<FrameSpec> frames{frame(dut->info(), 48, 10, 21), frame(dut->info(), 40, 8, 22)};
  frames[1].config.median = false;
  frames[1].config.fit = stereo::SubpixelFit::kParabola;
  expect_ok(run_session(*dut, frames, {0.2, 0.2, 9, ""}));
  const std::string path =
      (std::filesystem::temp_directory_path() / "glasses_rtl_coverage.dat").string();
  ASSERT_TRUE(dut->write_coverage(path));
  const auto [hit, total] = coverage_summary(path);
  std::printf("rtl line coverage (d32_5x5): %ld of %ld points (%.1f %%)\n", hit, total,
              total ? 100.0 * static_cast<double>(hit) / static_cast<double>(total) : 0.0);
  EXPECT_GT(total, 0);
  EXPECT_GT(hit, total / 2);
}

// ---- D64 9x7 ----

TEST(RtlD64, MatchesModelWithBubblesAndBackpressure) {
  auto dut = make_dut("d64_9x7");
  std::vector<FrameSpec> frames{frame(dut->info(), 96, 16, 31), frame(dut->info(), 80, 9, 32)};
  frames[1].config.uniqueness = 15;
  frames[1].config.lr_tolerance = 2;
  expect_ok(run_session(*dut, frames, {0.25, 0.25, 13, fst_path("d64_stall")}));
}

TEST(RtlD64, RealSceneCrop) {
  cv::Mat l, r;
  if (!load_pair("teddy", l, r)) GTEST_SKIP() << "no stereo data at " << data_dir();
  auto dut = make_dut("d64_9x7");
  FrameSpec f;
  const cv::Rect roi(150, 150, 128, 24);
  f.left = l(roi).clone();
  f.right = r(roi).clone();
  f.config = config_for(dut->info(), roi.width, roi.height);
  expect_ok(run_session(*dut, {f}, {0.1, 0.1, 4, fst_path("d64_teddy_crop")}));
}

TEST(RtlD64, WholeTeddy) {
  cv::Mat l, r;
  if (!load_pair("teddy", l, r)) GTEST_SKIP() << "no stereo data at " << data_dir();
  auto dut = make_dut("d64_9x7_fast");
  FrameSpec f;
  f.left = l;
  f.right = r;
  f.config = config_for(dut->info(), l.cols, l.rows);
  const SessionReport rep = run_session(*dut, {f}, {0.0, 0.0, 1, ""});
  expect_ok(rep);
  std::printf("whole teddy %dx%d D64: %llu clocks\n", l.cols, l.rows,
              static_cast<unsigned long long>(rep.cycles));
}

// ---- D128 9x7 ----

TEST(RtlD128, MatchesModelWithBubblesAndBackpressure) {
  auto dut = make_dut("d128_9x7");
  std::vector<FrameSpec> frames{frame(dut->info(), 160, 10, 41), frame(dut->info(), 131, 8, 42)};
  frames[1].config.fit = stereo::SubpixelFit::kParabola;
  expect_ok(run_session(*dut, frames, {0.2, 0.2, 17, fst_path("d128_stall")}));
}

// ---- the engine ----

TEST(RtlEngine, AgreesWithModelEngine) {
  register_rtl_engine();
  stereo::EngineOptions o;
  o.config.width = 72;
  o.config.height = 12;
  o.config.disparities = 32;
  o.config.census = CensusWindow::k5x5;
  auto rtl = stereo::make_engine("rtl", o);
  cv::Mat l, r, d;
  synthetic_pair(72, 12, 32, 51, l, r);
  rtl->compute(l, r, d);
  rtl->compute(l, r, d);  // twice: the engine's design is reused
  // One Verilated instance per process here: Verilator 5.006 deadlocks in the destructor of a
  // model when a second instance of the same model was destroyed before it.
  glasses::model::register_model_engine();
  auto model = stereo::make_engine("model", o);
  cv::Mat expected;
  model->compute(l, r, expected);
  EXPECT_EQ(cv::countNonZero(d != expected), 0);
}

TEST(RtlEngine, RefusesUnbuiltParameters) {
  register_rtl_engine();
  stereo::EngineOptions o;
  o.config.width = 72;
  o.config.height = 12;
  o.config.disparities = 64;
  o.config.census = CensusWindow::k5x5;
  EXPECT_THROW((void)stereo::make_engine("rtl", o), glasses::Error);
  o.config.census = CensusWindow::k9x7;
  o.config.width = 2000;
  EXPECT_THROW((void)stereo::make_engine("rtl", o), glasses::Error);
}

}  // namespace
}  // namespace glasses::rtl

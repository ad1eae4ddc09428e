// SPDX-License-Identifier: Apache-2.0
// RTL regression: the Verilated stereo_top against the bit-exact model, word by word and clock by
// clock (glasses/rtl/harness.hpp), for D32 5x5, D64 9x7 and D128 9x7, with random bubbles and
// back-pressure, frames of different sizes, truncated frames, reset in the middle of a frame, crops
// of the real scenes and one whole teddy, the rectify stage on random tables and on the glasses'
// calibration. A failing comparison writes an FST next to the test.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "../app/cli_support.hpp"
#include "glasses/calib/calibration.hpp"
#include "glasses/calib/rect_build.hpp"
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

// A table that rectifies nothing real but exercises everything: nodes = identity, scaled about the
// centre (sources beyond the left and right borders: clamped taps), shifted and sheared vertically
// (sources above the top or below the bottom), plus a smooth wave and node noise (sub-pixel
// fractions of every kind). Both cameras differ.
std::shared_ptr<const stereo::RectTable> random_table(int w, int h, int grid_shift,
                                                      std::uint32_t seed, double dy_max) {
  auto t = std::make_shared<stereo::RectTable>(stereo::RectTable::identity(w, h, grid_shift));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int g = 1 << grid_shift;
  for (stereo::RectGrid* grid : {&t->left, &t->right}) {
    const double scale = 1.0 + 0.08 * u(rng), shift_y = dy_max * u(rng);
    const double shear = 0.02 * u(rng), wave = 1.5 * u(rng);
    for (int j = 0; j < t->nodes_y; ++j) {
      for (int i = 0; i < t->nodes_x; ++i) {
        const double x = i * g, y = j * g;
        const double sx =
            (w - 1) / 2.0 + (x - (w - 1) / 2.0) * scale + wave * std::sin(y / 7.0) + 0.3 * u(rng);
        const double sy =
            y + shift_y + shear * (x - w / 2.0) + 0.4 * std::sin(x / 9.0) + 0.3 * u(rng);
        const std::size_t k = static_cast<std::size_t>(j) * t->nodes_x + i;
        grid->x[k] = static_cast<std::int32_t>(std::lround(sx * 64.0));
        grid->y[k] = static_cast<std::int32_t>(std::lround(sy * 64.0));
      }
    }
  }
  return t;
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
  frames.back().config.p2 = stereo::max_p2(frames.back().config.census);  // the largest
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
  frames[1].rect = random_table(40, 8, 3, 5, 2.0);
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

TEST(RtlD32, RectifiesRandomTables) {
  auto dut = make_dut("d32_5x5");
  const BuildInfo& b = dut->info();
  std::vector<FrameSpec> frames;
  // Grids 8, 16, 32, 64; widths that are no multiple of the grid; an identity table through the
  // stage; a frame without rectification between two tables; the same table twice (not rewritten).
  const struct {
    int w, h, s;
    bool identity;
  } cases[] = {{61, 14, 3, false}, {77, 17, 4, false}, {50, 12, 4, true},
               {0, 0, 0, false},   {90, 13, 5, false}, {45, 19, 6, false}};
  for (const auto& c : cases) {
    if (c.w == 0) {
      frames.push_back(frame(b, 52, 11, 70));
      continue;
    }
    frames.push_back(frame(b, c.w, c.h, static_cast<std::uint32_t>(60 + c.s)));
    frames.back().rect =
        c.identity ? std::make_shared<stereo::RectTable>(stereo::RectTable::identity(c.w, c.h, c.s))
                   : random_table(c.w, c.h, c.s, static_cast<std::uint32_t>(c.w), 3.0);
  }
  frames.push_back(frames[4]);
  frames.back().config.p1 = 5;
  const SessionReport r = run_session(*dut, frames, {0.25, 0.3, 19, fst_path("d32_rectify")});
  expect_ok(r);
  for (const FrameReport& f : r.frames) EXPECT_EQ(f.words_out, f.expected_words);
}

TEST(RtlD32, RectifiesThroughTruncatedFrameAndReset) {
  auto dut = make_dut("d32_5x5");
  const BuildInfo& b = dut->info();
  std::vector<FrameSpec> frames;
  frames.push_back(frame(b, 64, 14, 81));
  frames.back().rect = random_table(64, 14, 4, 1, 2.0);
  frames.back().truncate_after = 64 * 9 + 3;
  frames.push_back(frame(b, 64, 14, 82));
  frames.back().rect = random_table(64, 14, 4, 2, 2.0);  // loaded after the truncated frame
  frames.back().truncate_after = 64 * 6 + 40;
  frames.back().reset_after = true;
  frames.push_back(frame(b, 70, 12, 83));
  frames.back().rect = random_table(70, 12, 3, 3, 2.0);  // loaded after the reset
  expect_ok(run_session(*dut, frames, {0.1, 0.2, 23, fst_path("d32_rect_trunc")}));
}

TEST(RtlD32, RectifySchedule) {
  const BuildInfo b = make_dut("d32_5x5")->info();
  // Identity: output row y reads raw rows y, y + 1, so K = 2 and the ring holds rows y .. y + 3.
  const RectSchedule id = rect_schedule(b, stereo::RectTable::identity(64, 20, 4));
  EXPECT_EQ(id.lag_rows, 2);
  EXPECT_EQ(id.ring_rows, 4);
  EXPECT_EQ(latency_steps(b, 64, id.lag_rows), latency_steps(b, 64) + 2 * 64);
  // A table reaching 70 rows below: more lag than the stage's 6-bit register.
  auto far = std::make_shared<stereo::RectTable>(stereo::RectTable::identity(64, 120, 4));
  for (auto& y : far->left.y) y += 70 * 64;
  EXPECT_THROW((void)rect_schedule(b, *far), glasses::Error);
  // 50 rows below: the lag (52) fits, the 48-row ring does not.
  for (auto& y : far->left.y) y -= 20 * 64;
  EXPECT_THROW((void)rect_schedule(b, *far), glasses::Error);
  // 30 rows below: fits (K = 32, ring 34).
  for (auto& y : far->left.y) y -= 20 * 64;
  const RectSchedule mid = rect_schedule(b, *far);
  EXPECT_EQ(mid.lag_rows, 32);
  EXPECT_LE(mid.ring_rows, b.rect_rows);
}

// ---- D64 9x7 ----

TEST(RtlD64, MatchesModelWithBubblesAndBackpressure) {
  auto dut = make_dut("d64_9x7");
  std::vector<FrameSpec> frames{frame(dut->info(), 96, 16, 31), frame(dut->info(), 80, 9, 32)};
  frames[1].config.uniqueness = 15;
  frames[1].config.lr_tolerance = 2;
  frames[1].rect = random_table(80, 9, 4, 31, 2.0);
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

// The shipped 320x240 glasses calibration through the design's rectify stage (K = 9 rows, 20 of
// the 48 ring rows), whole frames, with bubbles and back-pressure on the speed build.
TEST(RtlD64, RectifiesGlassesCalibration) {
  const std::string path =
      std::string(GLASSES_SOURCE_DIR) + "/host/calib/default/glasses-320x240.yaml";
  const calib::StereoCalibration cal = calib::load_calibration(path);
  auto table = std::make_shared<stereo::RectTable>(calib::build_rect_table(cal, 4));
  auto dut = make_dut("d64_9x7_fast");
  const RectSchedule sc = rect_schedule(dut->info(), *table);
  std::printf("glasses-320x240: rectify lag %d rows, ring %d of %d rows\n", sc.lag_rows,
              sc.ring_rows, dut->info().rect_rows);
  std::vector<FrameSpec> frames{frame(dut->info(), 320, 240, 91), frame(dut->info(), 320, 240, 92)};
  frames[0].rect = table;
  frames[1].rect = table;
  frames[1].config.fit = stereo::SubpixelFit::kParabola;
  expect_ok(run_session(*dut, frames, {0.05, 0.05, 29, ""}));
}

// ---- D128 9x7 ----

TEST(RtlD128, MatchesModelWithBubblesAndBackpressure) {
  auto dut = make_dut("d128_9x7");
  std::vector<FrameSpec> frames{frame(dut->info(), 160, 10, 41), frame(dut->info(), 131, 8, 42)};
  frames[1].config.fit = stereo::SubpixelFit::kParabola;
  frames[1].rect = random_table(131, 8, 5, 41, 2.0);
  expect_ok(run_session(*dut, frames, {0.2, 0.2, 17, fst_path("d128_stall")}));
}

// ---- folding (rtl/README.md, "Folding"): every folded regression build (F > 1) ----

std::vector<BuildInfo> folded_builds() {
  std::vector<BuildInfo> out;
  for (const BuildInfo& b : builds()) {
    if (b.fold > 1 && !b.fast) out.push_back(b);
  }
  return out;
}

// Every RTL build has the folded d32_5x5_f2 and d32_5x5_f4; -DGLASSES_RTL_FOLD=ON adds d64_9x7_f4,
// -DGLASSES_RTL_FULL=ON (make test-rtl-full) every F x D x window.
constexpr const char* kNoFoldedBuild = "no folded build (sim/verilator/CMakeLists.txt lists two)";

TEST(RtlFold, MatchesModelWithoutStallsAtFClocksPerPixel) {
  ASSERT_FALSE(folded_builds().empty()) << kNoFoldedBuild;
  for (const BuildInfo& b : folded_builds()) {
    SCOPED_TRACE(b.name);
    auto dut = make_dut(b.name);
    const int w = b.disparities + 16, h = b.census_h + 6;
    const SessionReport r =
        run_session(*dut, {frame(b, w, h, 51)}, {0.0, 0.0, 1, fst_path(b.name + "_plain")});
    expect_ok(r);
    // One pixel per F clocks: step k in clock F*k, word k pushed in step k + LAT, taken in the
    // clock after.
    const long lat = latency_steps(b, w);
    EXPECT_EQ(r.frames[0].last_out_cycle - r.frames[0].first_in_cycle,
              static_cast<std::uint64_t>(b.fold * (static_cast<long>(w) * h - 1 + lat) + 1));
  }
}

TEST(RtlFold, MatchesModelWithBubblesBackpressureAndParameters) {
  ASSERT_FALSE(folded_builds().empty()) << kNoFoldedBuild;
  for (const BuildInfo& b : folded_builds()) {
    SCOPED_TRACE(b.name);
    auto dut = make_dut(b.name);
    const int w = b.disparities + 24;
    std::vector<FrameSpec> frames{frame(b, w, 12, 61), frame(b, w + 7, 9, 62),
                                  frame(b, b.disparities + 3, 8, 63)};
    frames[1].config.uniqueness = 15;
    frames[1].config.lr_tolerance = 0;
    frames[1].config.p1 = 4;
    frames[1].config.p2 = 60;
    frames[1].config.fit = stereo::SubpixelFit::kParabola;
    frames[2].config.median = false;
    frames[2].config.lr_tolerance = -1;
    frames[2].config.edge_threshold = 0;
    frames[2].config.p1 = 127;
    frames[2].config.p2 = stereo::max_p2(frames[2].config.census);
    frames[2].rect = random_table(frames[2].config.width, 8, 4, 63, 2.0);
    expect_ok(run_session(*dut, frames, {0.3, 0.3, 19, fst_path(b.name + "_stall")}));
  }
}

TEST(RtlFold, RecoversFromTruncatedFrameAndReset) {
  ASSERT_FALSE(folded_builds().empty()) << kNoFoldedBuild;
  for (const BuildInfo& b : folded_builds()) {
    SCOPED_TRACE(b.name);
    auto dut = make_dut(b.name);
    const int w = b.disparities + 10;
    std::vector<FrameSpec> frames;
    frames.push_back(frame(b, w, 12, 71));
    frames.back().truncate_after = w * 7 + 5;
    frames.push_back(frame(b, w + 2, 10, 72));
    frames.back().truncate_after = w * 5 + 17;
    frames.back().reset_after = true;
    frames.push_back(frame(b, w - 3, 11, 73));
    const SessionReport r = run_session(*dut, frames, {0.1, 0.2, 5, fst_path(b.name + "_trunc")});
    expect_ok(r);
    EXPECT_EQ(r.frames[2].words_out, (w - 3) * 11);
  }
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

TEST(RtlEngine, RectifiesLikeModelEngine) {
  register_rtl_engine();
  glasses::model::register_model_engine();
  stereo::EngineOptions o;
  o.config.width = 80;
  o.config.height = 16;
  o.config.disparities = 32;
  o.config.census = CensusWindow::k5x5;
  o.rect = random_table(80, 16, 4, 7, 3.0);
  auto rtl = stereo::make_engine("rtl", o);
  auto model = stereo::make_engine("model", o);
  cv::Mat l, r, d, expected;
  for (std::uint32_t seed : {52u, 53u}) {  // the table is loaded once, used twice
    synthetic_pair(80, 16, 32, seed, l, r);
    rtl->compute(l, r, d);
    model->compute(l, r, expected);
    EXPECT_EQ(cv::countNonZero(d != expected), 0) << "seed " << seed;
  }
}

// The command line as a user runs it: a raw 320x240 pair with the glasses' calibration, rectified
// by the RTL's rectify stage, gives the same file as the model engine.
TEST(RtlEngine, CommandLineEqualsModelWithCalibration) {
  const auto dir = std::filesystem::temp_directory_path() / "glasses_rtl_cli";
  std::filesystem::create_directories(dir);
  cv::Mat l, r;
  synthetic_pair(320, 240, 64, 57, l, r);
  ASSERT_TRUE(cv::imwrite((dir / "l.png").string(), l));
  ASSERT_TRUE(cv::imwrite((dir / "r.png").string(), r));
  const std::string calib =
      std::string(GLASSES_SOURCE_DIR) + "/host/calib/default/glasses-320x240.yaml";
  for (const char* engine : {"rtl", "model"}) {
    const auto res = glasses::test::run_glasses(
        "stereo --engine " + std::string(engine) + " --calib " + calib + " --left " +
        (dir / "l.png").string() + " --right " + (dir / "r.png").string() + " --out " +
        (dir / (std::string(engine) + ".png")).string());
    ASSERT_EQ(res.status, 0) << res.output;
  }
  auto bytes = [](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string a = bytes(dir / "rtl.png"), b = bytes(dir / "model.png");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b) << "rtl and model outputs differ";
  std::filesystem::remove_all(dir);
}

TEST(RtlEngine, RefusesUnbuiltParameters) {
  register_rtl_engine();
  stereo::EngineOptions o;
  o.config.width = 72;
  o.config.height = 12;
  o.config.disparities = 64;
  o.config.census = CensusWindow::k5x5;
  bool d64_5x5_built = false;  // (the full matrix of make test-rtl-full builds every window)
  for (const BuildInfo& b : builds()) d64_5x5_built |= b.disparities == 64 && b.census_w == 5;
  if (!d64_5x5_built) {
    EXPECT_THROW((void)stereo::make_engine("rtl", o), glasses::Error);
  }
  o.config.census = CensusWindow::k9x7;
  o.config.width = 2000;
  EXPECT_THROW((void)stereo::make_engine("rtl", o), glasses::Error);
  // A table whose cameras are 60 rows apart: more lag than the rectify stage holds.
  o.config.width = 72;
  auto far = std::make_shared<stereo::RectTable>(stereo::RectTable::identity(72, 100, 4));
  for (auto& y : far->right.y) y += 60 * 64;
  o.config.height = 100;
  o.rect = far;
  EXPECT_THROW((void)stereo::make_engine("rtl", o), glasses::Error);
}

}  // namespace
}  // namespace glasses::rtl

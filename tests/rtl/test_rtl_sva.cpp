// SPDX-License-Identifier: Apache-2.0
// The concurrent SVA properties of rtl/sva/ bite: for each kind of property (stream rule, FIFO
// overflow, frame structure, left-right chain and record alignment; and aggregate's immediate
// path-value overflow check) one run breaks it on purpose (the source changes a stalled beat, or
// glasses::rtl::Dut::plant overwrites one register of the design between two clocks) and the
// failure is seen by the test exactly as the regression sees it (Dut::assertion_failed, which the
// harness turns into a failed session, and the assertion's message); the same run without the fault
// passes. The faults are planted in every build with the writable signals (BuildInfo::plant):
// d32_5x5 (F = 1) and d32_5x5_f4 (folded, F = 4). rtl/README.md, "Assertions", lists the properties
// and the test that breaks each.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "direct_frame.hpp"
#include "glasses/link/pipeline_registers.hpp"
#include "glasses/rtl/dut.hpp"
#include "glasses/rtl/harness.hpp"
#include "glasses/stereo/engine.hpp"

namespace glasses::rtl {
namespace {

// What the run breaks, at the first clock in which the source is stalled (in_valid && !in_ready)
// because the sink holds back a full output FIFO: F such clocks in a row (with F > 1 in_ready is
// also low in the F-1 later clocks of every step, whatever the FIFO holds).
enum class Breakage { kNone, kSourceChangesBeat, kPlant };

struct SvaRun {
  bool assertion_failed = false;
  std::string log;     // what the design printed (Verilator writes $error to stdout)
  long pixels = 0;     // W * H of the frame
  long words = 0;      // output beats taken
  bool broke = false;  // the breakage was applied
};

SvaRun run_frame_breaking(const std::string& build, Breakage breakage, Fault fault = Fault{}) {
  std::unique_ptr<Dut> dut = make_dut(build);
  const BuildInfo& b = dut->info();
  // A small frame: W > D, H > the census window; LAT (d32_5x5: 3 * 40 + 2 + 32 + 21 = 175 steps)
  // is below W * H, so words leave the pipeline while the last rows are still coming in.
  const int w = b.disparities + 8, h = b.census_h + 1;
  stereo::StereoConfig c;
  c.width = w;
  c.height = h;
  c.disparities = b.disparities;
  c.census = b.census_w == 5                        ? stereo::CensusWindow::k5x5
             : (b.census_h == 7 && b.census_w == 7) ? stereo::CensusWindow::k7x7
                                                    : stereo::CensusWindow::k9x7;
  // Before the capture: a configuration the build refuses throws here, and a throw while stdout
  // is captured would swallow the test's own failure message.
  const auto writes = register_writes(b, c);

  SvaRun run;
  testing::internal::CaptureStdout();
  dut->reset(4);
  for (const auto& [addr, value] : writes) {
    DutInputs wr;
    wr.reg_we = true;
    wr.reg_addr = addr;
    wr.reg_wdata = value;
    dut->clock(wr);
  }
  std::mt19937 rng(7);
  std::vector<std::uint8_t> left(static_cast<std::size_t>(w) * h), right(left.size());
  for (std::size_t i = 0; i < left.size(); ++i) {
    left[i] = static_cast<std::uint8_t>(rng());
    right[i] = static_cast<std::uint8_t>(rng());
  }
  const long pixels = static_cast<long>(w) * h;
  run.pixels = pixels;
  long k = 0;                      // next pixel to send
  bool stalling = false;           // the sink holds the output back
  std::optional<long> release_at;  // clock at which the sink takes words again
  bool stalled_last = false;       // in the last clock the source was stalled on a full FIFO
  int held = 0;                    // clocks in a row with the source stalled and the sink not ready
  std::uint8_t corrupt = 0;        // XOR applied to the offered left pixel (source breakage)
  for (long clk = 0; clk < 4L * b.fold * (pixels + latency_steps(b, w)) && run.words < pixels;
       ++clk) {
    if (stalled_last && !run.broke && breakage != Breakage::kNone) {
      run.broke = true;
      if (breakage == Breakage::kSourceChangesBeat) corrupt = 0x5a;
      if (breakage == Breakage::kPlant) {
        EXPECT_TRUE(dut->plant(fault)) << "build " << build;
      }
    }
    DutInputs in;
    in.in_valid = k < pixels;
    if (in.in_valid) {
      in.left = static_cast<std::uint8_t>(left[static_cast<std::size_t>(k)] ^ corrupt);
      in.right = right[static_cast<std::size_t>(k)];
      in.sof = k == 0;
      in.eol = k % w == w - 1;
    }
    if (release_at && clk >= *release_at) stalling = false;
    in.out_ready = !stalling;
    const DutOutputs out = dut->clock(in);
    if (in.in_valid && out.in_ready) {
      ++k;
      corrupt = 0;
    }
    if (out.out_valid && in.out_ready) ++run.words;
    // The first word holds the sink back until the FIFO is full and the source stalls; the sink
    // lets go a few clocks after that (after the breakage).
    if (out.out_valid && !release_at && !stalling) stalling = true;
    held = in.in_valid && !out.in_ready && out.out_valid && !in.out_ready ? held + 1 : 0;
    stalled_last = held >= b.fold;
    if (stalled_last && !release_at) release_at = clk + 4;
  }
  std::fflush(stdout);
  run.log = testing::internal::GetCapturedStdout();
  run.assertion_failed = dut->assertion_failed();
  return run;
}

// The builds that plant faults; at least one is unfolded and one folded.
std::vector<BuildInfo> plant_builds() {
  std::vector<BuildInfo> out;
  bool unfolded = false, folded = false;
  for (const BuildInfo& b : builds()) {
    if (!b.plant) continue;
    out.push_back(b);
    unfolded |= b.fold == 1;
    folded |= b.fold > 1;
  }
  EXPECT_TRUE(unfolded && folded) << "a plant build with F = 1 and one with F > 1 are expected";
  return out;
}

void expect_fires(const SvaRun& broken, const SvaRun& clean, const std::string& message) {
  EXPECT_TRUE(broken.broke) << "the run never reached a stalled source";
  EXPECT_TRUE(broken.assertion_failed);
  EXPECT_NE(broken.log.find(message), std::string::npos) << "log:\n" << broken.log;
  EXPECT_FALSE(clean.assertion_failed) << clean.log;
  EXPECT_EQ(clean.log.find("SVA"), std::string::npos) << clean.log;
  EXPECT_EQ(clean.words, clean.pixels);
}

TEST(RtlSva, InputStreamRuleFiresWhenTheSourceChangesAStalledBeat) {
  for (const BuildInfo& b : plant_builds()) {
    SCOPED_TRACE(b.name);
    const SvaRun broken = run_frame_breaking(b.name, Breakage::kSourceChangesBeat);
    const SvaRun clean = run_frame_breaking(b.name, Breakage::kNone);
    expect_fires(broken, clean, "SVA stream rule: input beat changed");
  }
}

TEST(RtlSva, OutputStreamRuleFiresWhenTheStalledBeatChanges) {
  for (const BuildInfo& b : plant_builds()) {
    SCOPED_TRACE(b.name);
    const SvaRun broken = run_frame_breaking(b.name, Breakage::kPlant, Fault::kFifoHeadChange);
    const SvaRun clean = run_frame_breaking(b.name, Breakage::kNone);
    expect_fires(broken, clean, "SVA stream rule: output beat changed");
    EXPECT_NE(broken.log.find("SVA FIFO order"), std::string::npos) << broken.log;
  }
}

TEST(RtlSva, FifoOverflowFiresWhenTheFullFifoTakesAWord) {
  for (const BuildInfo& b : plant_builds()) {
    SCOPED_TRACE(b.name);
    const SvaRun broken = run_frame_breaking(b.name, Breakage::kPlant, Fault::kFifoCountLow);
    const SvaRun clean = run_frame_breaking(b.name, Breakage::kNone);
    expect_fires(broken, clean, "SVA FIFO overflow");
  }
}

TEST(RtlSva, FrameStructureFiresOnAShortLine) {
  for (const BuildInfo& b : plant_builds()) {
    SCOPED_TRACE(b.name);
    const SvaRun broken = run_frame_breaking(b.name, Breakage::kPlant, Fault::kSkipColumn);
    const SvaRun clean = run_frame_breaking(b.name, Breakage::kNone);
    // The stages' positions jump (census first, then the token streams of the folded stages),
    // and a word is missing from the output line.
    expect_fires(broken, clean, "SVA frame structure: position");
    EXPECT_NE(broken.log.find("u_census.u_pos_sva"), std::string::npos) << broken.log;
    EXPECT_NE(broken.log.find("u_aggregate.u_pos_sva"), std::string::npos) << broken.log;
    EXPECT_NE(broken.log.find("pushed where"), std::string::npos) << broken.log;
  }
}

TEST(RtlSva, FrameStructureFiresOnAShortFrame) {
  for (const BuildInfo& b : plant_builds()) {
    SCOPED_TRACE(b.name);
    const SvaRun broken = run_frame_breaking(b.name, Breakage::kPlant, Fault::kSkipRow);
    const SvaRun clean = run_frame_breaking(b.name, Breakage::kNone);
    expect_fires(broken, clean, "SVA frame structure: input ended after");
  }
}

// F = 1: stage 3 claims a d of 4..7. Folded: lane 3 of the ring slot the last tick wrote (stage
// g*L + 3 of that tick's group g) changes its d.
TEST(RtlSva, LeftRightChainAlignmentFiresOnAMisplacedStage) {
  for (const BuildInfo& b : plant_builds()) {
    SCOPED_TRACE(b.name);
    const SvaRun broken = run_frame_breaking(b.name, Breakage::kPlant, Fault::kChainStage);
    const SvaRun clean = run_frame_breaking(b.name, Breakage::kNone);
    expect_fires(broken, clean, "SVA left-right chain misaligned at stage");
    const int lanes = b.disparities / b.fold;
    EXPECT_NE(broken.log.find("slot " + std::to_string(b.fold - 1) + " lane 3"), std::string::npos)
        << broken.log;
    if (b.fold == 1) {
      EXPECT_NE(broken.log.find("misaligned at stage 3 "), std::string::npos) << broken.log;
    } else {
      EXPECT_GT(lanes, 3);
    }
  }
}

// The record that reaches the left-right check D pixels later is not the winner and S(d*) of the
// pixel it is checked for (F = 1: D steps; folded: D pixel ticks, the winner a running minimum).
TEST(RtlSva, LeftRightRecordAlignmentFiresOnACorruptedRecord) {
  for (const BuildInfo& b : plant_builds()) {
    SCOPED_TRACE(b.name);
    const SvaRun broken = run_frame_breaking(b.name, Breakage::kPlant, Fault::kRecordDelay);
    const SvaRun clean = run_frame_breaking(b.name, Breakage::kNone);
    expect_fires(broken, clean, "SVA left-right record misaligned");
  }
}

// The path-value overflow check (stereo_aggregate, immediate assertions on every L before it is
// truncated to 8 bits) fires when P2 exceeds 255 - N: the P2 register's field is planted to 255
// after the register writes (which store the clamped 255 - N), so the wrong disparities' values
// climb to C + 255 > 255 along path A. The same frame with the clamp in force passes. F = 1 checks
// the plain step of path A, F = 4 the folded form.
TEST(RtlSva, PathValueOverflowFiresWithAnUnclampedP2) {
  using namespace link::pipeline_reg;
  for (const BuildInfo& info : plant_builds()) {
    SCOPED_TRACE(info.name);
    std::unique_ptr<Dut> dut = make_dut(info.name);
    const BuildInfo& b = dut->info();
    stereo::StereoConfig c;
    c.width = b.disparities + 64;
    c.height = b.census_h + 2;
    c.disparities = b.disparities;
    c.census = b.census_w == 5 ? stereo::CensusWindow::k5x5 : stereo::CensusWindow::k9x7;
    c.p1 = 100;
    c.p2 = stereo::max_p2(c.census);
    c.edge_threshold = 0;
    const auto [left, right] = test::high_cost_pair(c.width, c.height, 5);
    const auto writes = test::writes_with_p2(b, c, 255);

    testing::internal::CaptureStdout();
    const cv::Mat clean = test::run_direct_frame(*dut, writes, left, right);
    std::fflush(stdout);
    const std::string clean_log = testing::internal::GetCapturedStdout();
    EXPECT_FALSE(clean.empty());
    EXPECT_FALSE(dut->assertion_failed()) << clean_log;
    EXPECT_EQ(clean_log.find("overflow"), std::string::npos) << clean_log;

    dut = make_dut(info.name);  // a fresh context: its error flag is clear
    testing::internal::CaptureStdout();
    const cv::Mat broken = test::run_direct_frame(*dut, writes, left, right, Fault::kP2Unclamped);
    const std::uint32_t p2_read = dut->read_reg(kP2);
    std::fflush(stdout);
    const std::string log = testing::internal::GetCapturedStdout();
    EXPECT_EQ(p2_read, 255u) << "the plant did not reach the P2 field";
    EXPECT_TRUE(dut->assertion_failed());
    EXPECT_NE(log.find("path value overflow: path A"), std::string::npos) << log.substr(0, 2000);
  }
}

// Every regression build has the checkers bound (the speed build has none): the input rule fires
// in each, and passes when the source keeps the rule.
TEST(RtlSva, EveryRegressionBuildChecks) {
  for (const BuildInfo& b : builds()) {
    if (b.fast) continue;
    const SvaRun broken = run_frame_breaking(b.name, Breakage::kSourceChangesBeat);
    const SvaRun clean = run_frame_breaking(b.name, Breakage::kNone);
    EXPECT_TRUE(broken.assertion_failed) << b.name;
    EXPECT_NE(broken.log.find("SVA stream rule: input beat changed"), std::string::npos) << b.name;
    EXPECT_FALSE(clean.assertion_failed) << b.name << "\n" << clean.log;
  }
}

}  // namespace
}  // namespace glasses::rtl

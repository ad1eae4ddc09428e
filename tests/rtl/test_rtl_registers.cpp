// SPDX-License-Identifier: Apache-2.0
// stereo_top's register block (rtl/README.md, "Parameters (synthesis) and registers (run time)"):
// reset values against the specification's defaults, the LATENCY register (computed without a
// multiplier after every start of frame) for several widths and rectify lags, and the package's
// register map against the host's copy, and the P2 register's clamp to 255 - N (one small frame per
// regression build against the model: a few seconds).
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <map>
#include <regex>
#include <string>

#include "direct_frame.hpp"
#include "glasses/link/pipeline_registers.hpp"
#include "glasses/model/model.hpp"
#include "glasses/rtl/dut.hpp"
#include "glasses/rtl/harness.hpp"
#include "glasses/stereo/config.hpp"

namespace glasses::rtl {
namespace {

using test::write_reg;

// After reset the run-time registers hold the specification's defaults (docs/stereo-pipeline.md,
// section 1): the values the host writes for the model's default configuration at the build's
// largest image, and the numbers of the specification's table.
TEST(RtlRegisters, ResetValuesAreTheSpecificationDefaults) {
  auto dut = make_dut("d32_5x5");
  const BuildInfo& b = dut->info();
  dut->reset(2);
  // The model's default configuration (StereoConfig's initialisers) at the build's largest image.
  stereo::StereoConfig defaults;
  defaults.width = b.max_width;
  defaults.height = b.max_height;
  defaults.disparities = b.disparities;
  defaults.census = stereo::CensusWindow::k5x5;
  const auto writes = register_writes(b, defaults);
  ASSERT_EQ(writes.size(), 9u);
  for (const auto& [addr, value] : writes) {
    const std::uint32_t mask = link::pipeline_readback_mask(addr);
    ASSERT_NE(mask, 0u);
    EXPECT_EQ(dut->read_reg(addr) & mask, value & mask)
        << "register 0x" << std::hex << static_cast<int>(addr) << " after reset";
  }
  using namespace link::pipeline_reg;
  EXPECT_EQ(dut->read_reg(kP1), 12u);
  EXPECT_EQ(dut->read_reg(kP2), 120u);
  EXPECT_EQ(dut->read_reg(kEdge), 8u);
  EXPECT_EQ(dut->read_reg(kUniq), 0u);
  EXPECT_EQ(dut->read_reg(kLr), 0x103u);                        // T = 3, check on
  EXPECT_EQ(dut->read_reg(kCtrl), 0x1u);                        // median on, equiangular
  EXPECT_EQ(dut->read_reg(kRect) & kRectWritableMask, 0x204u);  // off, lag 2, grid 16
  EXPECT_EQ(dut->read_reg(kWidth), static_cast<std::uint32_t>(b.max_width));
  EXPECT_EQ(dut->read_reg(kHeight), static_cast<std::uint32_t>(b.max_height));
  // LATENCY holds the reset configuration's LAT (rectification off).
  EXPECT_EQ(dut->read_reg(kLatency), static_cast<std::uint32_t>(latency_steps(b, b.max_width)));
}

// LATENCY (0xA) is computed without a multiplier in the kLatencyRegisterClocks clocks after a
// start of frame: it reads 0 in them and the frame's LAT from the next clock on, until the next
// start of frame; for widths up to MAX_W and rectify lags up to the register's 63.
TEST(RtlRegisters, LatencyRegisterForWidthsAndLags) {
  using namespace link::pipeline_reg;
  auto dut = make_dut("d32_5x5");
  const BuildInfo& b = dut->info();
  dut->reset(2);
  write_reg(*dut, kHeight, 8);
  const struct {
    int width, lag;  // lag 0: rectification off
  } cases[] = {{33, 0}, {40, 2}, {320, 9}, {640, 0}, {752, 19}, {97, 31}, {1280, 63}, {1279, 1}};
  for (const auto& c : cases) {
    write_reg(*dut, kWidth, static_cast<std::uint32_t>(c.width));
    write_reg(*dut, kRect,
              c.lag > 0 ? (1u << 16) | (static_cast<std::uint32_t>(c.lag) << 8) | 4u : 0x204u);
    // A start-of-frame beat: a new frame (the one before it is truncated).
    DutInputs sof;
    sof.in_valid = true;
    sof.sof = true;
    sof.out_ready = true;
    ASSERT_TRUE(dut->clock(sof).in_ready);
    const auto want = static_cast<std::uint32_t>(latency_steps(b, c.width, c.lag));
    DutInputs idle;
    idle.out_ready = true;
    for (int k = 1; k <= kLatencyRegisterClocks; ++k) {
      EXPECT_EQ(dut->read_reg(kLatency), 0u)
          << "W " << c.width << " K " << c.lag << ", clock " << k << " after the start";
      (void)dut->clock(idle);
    }
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(dut->read_reg(kLatency), want) << "W " << c.width << " K " << c.lag;
      (void)dut->clock(idle);
    }
  }
}

// P2 is clamped at the register write to at most 255 - N (N the census code length: spec section
// 5, P2 <= 255 - N keeps every path value in 8 bits): the register reads back the clamped value
// and the pipeline runs with it. A write of 255 gives exactly the model's words at P2 = 255 - N
// (P1 100, edge adaptation off: the wrong disparities' path values climb to C + P2 = 255), and
// these words differ from the model's at a P2 32 lower, so the comparison sees P2. Every
// regression build (both forms of path A: F = 1 and folded).
TEST(RtlRegisters, P2IsClampedAtTheRegisterWrite) {
  using namespace link::pipeline_reg;
  for (const BuildInfo& info : builds()) {
    if (info.fast) continue;
    SCOPED_TRACE(info.name);
    auto dut = make_dut(info.name);
    const BuildInfo& b = dut->info();
    const auto window = b.census_w == 5   ? stereo::CensusWindow::k5x5
                        : b.census_w == 7 ? stereo::CensusWindow::k7x7
                                          : stereo::CensusWindow::k9x7;
    const auto p2_max = static_cast<std::uint32_t>(255 - (b.census_w * b.census_h - 1));
    ASSERT_EQ(p2_max, static_cast<std::uint32_t>(stereo::max_p2(window)));
    // Read-back of the field P2[7:0]: values up to 255 - N as written, larger ones clamped.
    dut->reset(2);
    for (const std::uint32_t v : {0u, 12u, 120u, p2_max - 1, p2_max}) {
      write_reg(*dut, kP2, v);
      EXPECT_EQ(dut->read_reg(kP2), v);
    }
    for (const std::uint32_t v : {p2_max + 1, 254u, 255u, 0x1ffu}) {
      write_reg(*dut, kP2, v);
      EXPECT_EQ(dut->read_reg(kP2), p2_max) << "written " << v;
    }
    write_reg(*dut, kP2, 0x100u);  // only bits [7:0] are the field
    EXPECT_EQ(dut->read_reg(kP2), 0u);

    stereo::StereoConfig c;
    c.width = b.disparities + 64;
    c.height = b.census_h + 4;
    c.disparities = b.disparities;
    c.census = window;
    c.p1 = 100;
    c.p2 = static_cast<int>(p2_max);
    c.edge_threshold = 0;
    const auto [left, right] = test::high_cost_pair(c.width, c.height, 11);
    const cv::Mat words =
        test::run_direct_frame(*dut, test::writes_with_p2(b, c, 255), left, right);
    ASSERT_FALSE(words.empty()) << "the frame did not finish";
    EXPECT_EQ(dut->read_reg(kP2), p2_max);
    EXPECT_FALSE(dut->assertion_failed());
    cv::Mat want;
    model::StereoModel(c, nullptr).compute(left, right, want);
    EXPECT_EQ(cv::countNonZero(words != want), 0)
        << "words differ from the model at P2 = " << p2_max;
    stereo::StereoConfig lower = c;
    lower.p2 = c.p2 - 32;
    cv::Mat other;
    model::StereoModel(lower, nullptr).compute(left, right, other);
    EXPECT_GT(cv::countNonZero(words != other), 0) << "the frame does not depend on P2";
  }
}

// The register map of rtl/stereo_pkg.sv (REG_*) and the host's copy (link::pipeline_reg) agree.
TEST(RtlRegisters, PackageAddressesEqualTheHostConstants) {
  std::ifstream in(std::string(GLASSES_SOURCE_DIR) + "/rtl/stereo_pkg.sv");
  ASSERT_TRUE(in);
  const std::string text(std::istreambuf_iterator<char>(in), {});
  const std::regex re(R"(localparam logic \[3:0\] REG_(\w+)\s*=\s*4'h([0-9A-Fa-f]);)");
  std::map<std::string, int> package;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it) {
    package[(*it)[1].str()] = std::stoi((*it)[2].str(), nullptr, 16);
  }
  using namespace link::pipeline_reg;
  const std::map<std::string, int> host{
      {"ID", kId},     {"WIDTH", kWidth},      {"HEIGHT", kHeight},   {"P1", kP1},
      {"P2", kP2},     {"EDGE", kEdge},        {"UNIQ", kUniq},       {"LR", kLr},
      {"CTRL", kCtrl}, {"STATUS", kStatus},    {"LATENCY", kLatency}, {"MAX", kMax},
      {"RECT", kRect}, {"NODE_SEL", kNodeSel}, {"NODE_X", kNodeX},    {"NODE_Y", kNodeY}};
  EXPECT_EQ(package, host);
}

}  // namespace
}  // namespace glasses::rtl

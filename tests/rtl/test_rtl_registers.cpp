// SPDX-License-Identifier: Apache-2.0
// stereo_top's register block (rtl/README.md, "Parameters (synthesis) and registers (run time)"):
// reset values against the specification's defaults, the LATENCY register (computed without a
// multiplier after every start of frame) for several widths and rectify lags, and the package's
// register map against the host's copy. No image data and no model run: well under a second.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <string>

#include "glasses/link/pipeline_registers.hpp"
#include "glasses/rtl/dut.hpp"
#include "glasses/rtl/harness.hpp"
#include "glasses/stereo/config.hpp"

namespace glasses::rtl {
namespace {

// Writes one register in one clock (inputs otherwise idle).
void write_reg(Dut& dut, std::uint8_t addr, std::uint32_t value) {
  DutInputs in;
  in.reg_we = true;
  in.reg_addr = addr;
  in.reg_wdata = value;
  in.out_ready = true;
  (void)dut.clock(in);
}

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

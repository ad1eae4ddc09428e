// SPDX-License-Identifier: Apache-2.0
// One frame through a Verilated stereo_top with the register writes given as they are (values the
// host's checked register_writes never sends, e.g. P2 = 255) and, optionally, a fault planted after
// them and before the frame's start; no bubbles, no model. For the tests of the P2 register's clamp
// (test_rtl_registers.cpp) and of the path-value overflow check (test_rtl_sva.cpp).
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "glasses/link/pipeline_registers.hpp"
#include "glasses/rtl/dut.hpp"
#include "glasses/rtl/harness.hpp"
#include "glasses/stereo/config.hpp"

namespace glasses::rtl::test {

using RegWrites = std::vector<std::pair<std::uint8_t, std::uint32_t>>;

/// A textured pair whose path values reach the top of their range: the right image is the left one
/// shifted by 7 pixels (one disparity matches with a low cost, the others cost ~N/2), so along
/// path A the values of the wrong disparities climb by ~N/2 per pixel until they saturate at
/// C + P2.
inline std::pair<cv::Mat, cv::Mat> high_cost_pair(int w, int h, std::uint32_t seed) {
  std::mt19937 rng(seed);
  cv::Mat left(h, w + 7, CV_8UC1);
  for (int y = 0; y < left.rows; ++y) {
    for (int x = 0; x < left.cols; ++x)
      left.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(rng());
  }
  cv::Mat right = left(cv::Rect(0, 0, w, h)).clone();
  // A quarter of the right pixels replaced: the matching costs are noisy, so the smoothness
  // penalties (P2 among them) decide some winners.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (rng() % 4 == 0) right.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(rng());
    }
  }
  return {left(cv::Rect(7, 0, w, h)).clone(), right};
}

/// The register writes of a config with the P2 write's value replaced by p2_written.
inline RegWrites writes_with_p2(const BuildInfo& b, const stereo::StereoConfig& c,
                                std::uint32_t p2_written) {
  RegWrites w = register_writes(b, c);
  for (auto& [addr, value] : w) {
    if (addr == link::pipeline_reg::kP2) value = p2_written;
  }
  return w;
}

/// Writes one register in one clock (inputs otherwise idle, the sink ready).
inline void write_reg(Dut& dut, std::uint8_t addr, std::uint32_t value) {
  DutInputs in;
  in.reg_we = true;
  in.reg_addr = addr;
  in.reg_wdata = value;
  in.out_ready = true;
  (void)dut.clock(in);
}

/// Resets, writes the registers in one clock each, plants the fault (if any), then streams the
/// frame (source always valid, sink always ready) and returns the words (CV_16UC1), or an empty
/// matrix if the frame did not finish within 3 x the clocks it needs.
inline cv::Mat run_direct_frame(Dut& dut, const RegWrites& writes, const cv::Mat& left,
                                const cv::Mat& right, std::optional<Fault> plant = std::nullopt) {
  const BuildInfo& b = dut.info();
  const int w = left.cols, h = left.rows;
  dut.reset(4);
  for (const auto& [addr, value] : writes) write_reg(dut, addr, value);
  if (plant && !dut.plant(*plant)) return {};
  const long n = static_cast<long>(w) * h;
  const long budget = 3L * b.fold * (n + latency_steps(b, w)) + 1000;
  cv::Mat words = cv::Mat::zeros(h, w, CV_16UC1);
  long sent = 0, got = 0;
  for (long clk = 0; got < n; ++clk) {
    if (clk > budget) return {};
    DutInputs in;
    in.out_ready = true;
    if (sent < n) {
      const int x = static_cast<int>(sent % w), y = static_cast<int>(sent / w);
      in.in_valid = true;
      in.left = left.at<std::uint8_t>(y, x);
      in.right = right.at<std::uint8_t>(y, x);
      in.sof = sent == 0;
      in.eol = x == w - 1;
    }
    const DutOutputs out = dut.clock(in);
    if (in.in_valid && out.in_ready) ++sent;
    if (out.out_valid) {
      words.at<std::uint16_t>(static_cast<int>(got / w), static_cast<int>(got % w)) = out.data;
      ++got;
    }
  }
  return words;
}

}  // namespace glasses::rtl::test

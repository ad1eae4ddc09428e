// SPDX-License-Identifier: Apache-2.0
// Cycle-accurate harness for the Verilated stereo_top: drives frames through the valid/ready
// input with random bubbles, takes words from the output with random back-pressure, and checks
// every clock against the documented timing (rtl/README.md, "Timing") and every word against
// the bit-exact model (sim/model), in order, value and flags.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "glasses/rtl/dut.hpp"
#include "glasses/stereo/config.hpp"
#include "glasses/stereo/rect_table.hpp"

namespace glasses::rtl {

/// One frame of a session.
struct FrameSpec {
  cv::Mat left;   ///< CV_8UC1, raw (rectified by the design when rect is set)
  cv::Mat right;  ///< CV_8UC1, same size
  /// Rectification table run by the design's rectify stage; null: rectify off. A table that
  /// differs from the one loaded is written between frames (after the previous frame's last word).
  std::shared_ptr<const stereo::RectTable> rect;
  stereo::StereoConfig config;  ///< width/height must match the images
  long truncate_after = -1;     ///< >= 0: only this many pixels are sent (a truncated frame)
  bool reset_after = false;     ///< after the (truncated) frame: pulse reset instead
  bool bad_eol = false;         ///< drive a wrong end-of-line flag once (status bit 1 must rise)
};

struct RunOptions {
  double in_bubble = 0.0;  ///< probability that the source withholds a beat in a clock
  double out_stall = 0.0;  ///< probability that the sink is not ready in a clock
  std::uint32_t seed = 1;
  std::string fst_on_failure;  ///< when set and something fails: a traced re-run writes it
};

struct FrameReport {
  cv::Mat words;  ///< CV_16UC1: words received (0 where none arrived)
  long words_out = 0;
  long expected_words = 0;  ///< W*H, or the prefix a truncated frame can deliver
  long mismatches = 0;      ///< words differing from the model
  long flag_errors = 0;
  std::uint64_t first_in_cycle = 0;  ///< clock of the start-of-frame beat
  std::uint64_t last_out_cycle = 0;  ///< clock in which the last word was taken
};

struct SessionReport {
  std::vector<FrameReport> frames;
  long mismatches = 0;
  long flag_errors = 0;
  long timing_errors = 0;  ///< clocks where in_ready/out_valid differ from the timing rule
  std::uint64_t cycles = 0;
  std::uint32_t status = 0;  ///< STATUS register at the end
  std::string first_error;   ///< description of the first failure
  bool trace_written = false;
  [[nodiscard]] bool ok() const {
    return mismatches == 0 && flag_errors == 0 && timing_errors == 0 && first_error.empty();
  }
};

/// How the rectify stage runs a table (rtl/README.md, "Rectify"): lag K in rows (output row y is
/// computed while raw row y + K arrives) and the raw rows the ring must hold.
struct RectSchedule {
  int lag_rows = 0;   ///< K = max(max over y of ready(y) - y, 1) + 1
  int ring_rows = 0;  ///< max over cameras and y of y + K + 2 - keep(y)
};
/// Schedule of a table; throws glasses::Error naming what the build cannot hold (grid, lag, ring).
RectSchedule rect_schedule(const BuildInfo& build, const stereo::RectTable& table);

/// LAT of rtl/README.md: word k of a frame is pushed in step k + LAT (rect_lag = K, 0 when off).
long latency_steps(const BuildInfo& build, int width, int rect_lag = 0);

/// The LATENCY register (rtl/README.md, 0xA) reads 0 in this many clocks after the clock of a
/// start-of-frame beat (it is being computed), then the frame's LAT until the next start of frame.
inline constexpr int kLatencyRegisterClocks = 8;

/// Register values of a config (address, value), with rectification on for a non-null table
/// (its schedule, zero without a table, into *schedule when given); throws glasses::Error if the
/// build cannot run it.
std::vector<std::pair<std::uint8_t, std::uint32_t>> register_writes(
    const BuildInfo& build, const stereo::StereoConfig& c, const stereo::RectTable* rect = nullptr,
    RectSchedule* schedule = nullptr);

/// Register writes that load a table's nodes into the rectify stage's memories.
std::vector<std::pair<std::uint8_t, std::uint32_t>> table_writes(const stereo::RectTable& table);

/// Runs the frames back to back and checks everything (see the file comment).
SessionReport run_session(Dut& dut, const std::vector<FrameSpec>& frames,
                          const RunOptions& options);

/// Runs one frame without bubbles and without the model: the rtl engine's path. With a table the
/// design rectifies (the nodes are written first when load_table is set; they survive reset).
void run_frame(Dut& dut, const stereo::StereoConfig& config, const stereo::RectTable* rect,
               bool load_table, const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity);

/// Fraction of covered points in a Verilator coverage file (hit, total).
std::pair<long, long> coverage_summary(const std::string& path);

}  // namespace glasses::rtl

// SPDX-License-Identifier: Apache-2.0
// One Verilated stereo_top (rtl/stereo_top.sv) behind a small clocked interface, so that the
// harness and the rtl engine are written once for every parameter set that is Verilated.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace glasses::rtl {

/// Synthesis parameters of one Verilated build.
struct BuildInfo {
  std::string name;     ///< e.g. "d64_9x7"
  int disparities = 0;  ///< D
  int census_w = 0;     ///< window width
  int census_h = 0;     ///< window height
  int max_width = 0;
  int max_height = 0;
  bool fast = false;       ///< speed build (-O3, no assertions, no trace)
  bool coverage = false;   ///< line coverage compiled in
  bool trace = false;      ///< FST tracing compiled in
  int rect_rows = 0;       ///< RROWS: raw rows per camera in the rectify ring
  int min_grid_shift = 0;  ///< MIN_GS: smallest rectify grid shift the node memories hold
  int fold = 1;        ///< F: D/F disparity lanes, F clocks per pixel (rtl/README.md, "Folding")
  bool plant = false;  ///< Dut::plant works (the writable signals of rtl/sva/stereo_plant.vlt)
};

/// Input pins driven for the next clock.
struct DutInputs {
  bool in_valid = false;
  std::uint8_t left = 0;
  std::uint8_t right = 0;
  bool sof = false;
  bool eol = false;
  bool out_ready = false;
  bool reg_we = false;
  std::uint8_t reg_addr = 0;
  std::uint32_t reg_wdata = 0;
};

/// Outputs seen during the clock (before its rising edge).
struct DutOutputs {
  bool in_ready = false;
  bool out_valid = false;
  std::uint16_t data = 0;
  bool sof = false;
  bool eol = false;
  std::uint32_t reg_rdata = 0;
};

/// Faults the assertion tests (tests/rtl/test_rtl_sva.cpp) plant on purpose: each overwrites one
/// register of the design between two clocks (rtl/sva/stereo_plant.vlt; rtl/README.md,
/// "Assertions").
enum class Fault {
  kFifoCountLow,    ///< output FIFO count one below the words held: the next word overflows it
  kFifoHeadChange,  ///< bit 0 of the word at the output FIFO's head flips: a stalled beat changes
  kSkipColumn,      ///< step sequencer's column + 1: a line one pixel short
  kSkipRow,         ///< step sequencer's row + 1: a frame one line short
  kChainStage,      ///< left-right chain: lane 3 of the slot the last tick wrote (F = 1: stage 3)
                    ///< gets bit 2 of its d flipped: the diagonal misaligned
  kRecordDelay,     ///< the record entering the left-right check's delay (select u_rec, stage 0)
                    ///< has its low 32 bits inverted (S(d*) among them): the record misaligned
  kP2Unclamped,     ///< the P2 register holds 255, above the write's clamp to 255 - N: path
                    ///< values can exceed 8 bits (plant it before the frame's start)
};

class Dut {
 public:
  virtual ~Dut() = default;
  [[nodiscard]] virtual const BuildInfo& info() const = 0;
  /// Holds reset low for `cycles` clocks (inputs idle), then releases it.
  virtual void reset(int cycles) = 0;
  /// Applies the inputs, evaluates, returns the outputs of this clock, then clocks once.
  virtual DutOutputs clock(const DutInputs& in) = 0;
  /// Combinational register read (no clock).
  virtual std::uint32_t read_reg(std::uint8_t addr) = 0;
  /// Asserts reset asynchronously for one clock in the middle of operation.
  virtual void pulse_reset() = 0;
  [[nodiscard]] virtual std::uint64_t cycles() const = 0;
  /// True once an assertion of the design has failed (regression builds).
  [[nodiscard]] virtual bool assertion_failed() const = 0;
  /// Plants the fault now (before the next clock); false on a build without the writable
  /// signals (BuildInfo::plant: d32_5x5 and d32_5x5_f4).
  virtual bool plant(Fault fault) = 0;
  /// FST waveform from now on (builds with trace only; false otherwise).
  virtual bool open_trace(const std::string& path) = 0;
  virtual void close_trace() = 0;
  /// Writes the coverage database (builds with coverage only; false otherwise).
  virtual bool write_coverage(const std::string& path) = 0;
};

/// The Verilated builds linked into this library.
std::vector<BuildInfo> builds();
/// Creates a Dut of the named build; throws glasses::Error for an unknown name.
std::unique_ptr<Dut> make_dut(std::string_view build);

}  // namespace glasses::rtl

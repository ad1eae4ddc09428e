// SPDX-License-Identifier: Apache-2.0
// The haptic controller's portable core: byte-stream framing, packet checks, the 300 ms link
// watchdog and the motor pattern state machine. The board layer only feeds received bytes and a
// millisecond clock in, and drives three motor pins from update()'s result.
// Freestanding C++14: no heap, no exceptions, no standard library containers.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "glasses/haptic/protocol.hpp"

namespace glasses {
namespace haptic {

constexpr uint32_t kWatchdogMs = 300;  ///< no valid packet for this long -> fault pattern
/// Fault pattern: all three motors pulse together, kFaultOnMs on then off, period kFaultPeriodMs.
constexpr uint32_t kFaultOnMs = 200;
constexpr uint32_t kFaultPeriodMs = 500;
/// Test pattern: left, centre, right in turn for kTestStepMs each, then kTestStepMs all off.
constexpr uint32_t kTestStepMs = 300;
/// Lost-camera pattern: the two outer motors (left and right) together, two kLostPulseMs pulses
/// kLostPulseMs apart, then off for the rest of kLostPeriodMs. Distinct from the fault pattern
/// (all three motors, one long pulse) and from the test pattern (one motor at a time).
constexpr uint32_t kLostPulseMs = 100;
constexpr uint32_t kLostPeriodMs = 1000;
/// Waiting-for-camera pattern: the centre motor alone, one kWaitingOnMs pulse per
/// kWaitingPeriodMs (a slow heartbeat; a normal state is steady and never pulses).
constexpr uint32_t kWaitingOnMs = 150;
constexpr uint32_t kWaitingPeriodMs = 1000;
/// Cannot-see pattern (firmware 2.1.0; normal mode, per region): each region whose ground the host
/// cannot see (Command::cannot_see, its motor bit clear) gives a short double tick,
/// kCannotSeeTickMs on, kCannotSeeGapMs off, kCannotSeeTickMs on, then off for the rest of
/// kCannotSeePeriodMs, the first tick when the cue starts. Distinct from steady on (never on longer
/// than a tick), the fault pattern (all three motors, 200 ms every 500 ms), the lost-camera pattern
/// (the outer pair, 100 ms pulses once a second), waiting (the centre, 150 ms once a second) and
/// test (300 ms steps): its ticks are half as long as any other pulse and it repeats half as often.
constexpr uint32_t kCannotSeeTickMs = 50;
constexpr uint32_t kCannotSeeGapMs = 100;
constexpr uint32_t kCannotSeePeriodMs = 2000;
/// Longest accepted frame on the wire (without delimiter); longer ones are dropped as corrupt.
constexpr size_t kMaxFrame = 16;

/// Splits the byte stream at 0x00 delimiters and decodes each frame.
class FrameReceiver {
 public:
  enum class Event : uint8_t { kNone, kPacket, kCorrupt, kRequest };

  /// Feeds one byte. Returns kPacket (and fills `out`) when a valid motor command completed,
  /// kRequest when a valid status request did, kCorrupt when a non-empty frame failed COBS,
  /// length, CRC, version or field checks, else kNone. Empty frames (consecutive delimiters) are
  /// ignored: the host may send 0x00 to resynchronise.
  Event push(uint8_t byte, Command& out);
  /// After kCorrupt: whether the frame failed its CRC (rather than COBS, length or a field).
  bool last_was_crc_error() const { return last_crc_error_; }

 private:
  uint8_t buf_[kMaxFrame] = {};
  size_t len_ = 0;
  bool overflow_ = false;
  bool last_crc_error_ = false;
};

enum class Mode : uint8_t {
  kNormal = 0,          ///< motors follow the last command
  kCommandedFault = 1,  ///< the host asked for the fault pattern (e.g. camera lost)
  kTest = 2,            ///< the host asked for the test pattern
  kWatchdogFault = 3,   ///< no valid packet for kWatchdogMs
  kLostCamera = 4,      ///< the host asked for the lost-camera pattern
  kWaiting = 5,         ///< the host asked for the waiting-for-camera pattern
  kOff = 6,             ///< the host stopped cleanly: motors off, watchdog disarmed
};

struct Stats {
  uint32_t packets_ok = 0;
  uint32_t packets_corrupt = 0;  ///< dropped frames (bad COBS / length / CRC / version / field)
  uint32_t seq_gaps = 0;         ///< valid packets whose sequence number was not last + 1
  uint32_t watchdog_faults = 0;  ///< entries into kWatchdogFault
  uint32_t crc_errors = 0;       ///< of packets_corrupt: frames that failed their CRC
  uint32_t requests = 0;         ///< valid status requests (they do not feed the watchdog)
};

class Controller {
 public:
  /// The watchdog starts armed at `now_ms`: without packets the fault pattern starts after 300 ms.
  explicit Controller(uint32_t now_ms)
      : last_valid_ms_(now_ms), mode_since_ms_(now_ms), start_ms_(now_ms) {}

  void on_byte(uint8_t byte, uint32_t now_ms);
  /// Evaluates the watchdog (not in kOff: it is re-armed by the next valid packet) and returns the
  /// motor outputs (kMotorLeft|kMotorCentre|kMotorRight). Call at least every millisecond or two;
  /// the clock may wrap (unsigned differences).
  uint8_t update(uint32_t now_ms);

  Mode mode() const { return mode_; }
  const Stats& stats() const { return stats_; }
  uint8_t commanded_motors() const { return motors_; }
  /// The regions showing the cannot-see pattern (commanded, motor bit clear).
  uint8_t commanded_cannot_see() const { return cannot_see_; }

  /// What the status report says about the board: set once by the board layer at start.
  void set_identity(const BuildInfo& build, ResetCause reset_cause, uint16_t watchdog_resets) {
    build_ = build;
    reset_cause_ = reset_cause;
    watchdog_resets_ = watchdog_resets;
  }
  /// A status report is owed: the host asked (a status request) or the board called
  /// request_report() (it sends one after every start). The board sends it when its transmitter
  /// is free (take_report); requests meanwhile are answered by that one report.
  bool report_due() const { return report_due_; }
  void request_report() { report_due_ = true; }
  /// The report as of `now_ms` (wire form, COBS + 0x00); clears report_due(). Returns the length.
  size_t take_report(uint32_t now_ms, uint8_t (&out)[kReportWireSize]);
  /// The same report, decoded (for the emulators and tests).
  StatusReport report(uint32_t now_ms) const;

 private:
  void enter(Mode m, uint32_t now_ms);

  FrameReceiver rx_;
  Stats stats_;
  uint32_t last_valid_ms_;
  uint32_t mode_since_ms_;
  uint32_t start_ms_;
  Mode mode_ = Mode::kNormal;
  uint8_t motors_ = 0;
  uint8_t cannot_see_ = 0;            ///< regions ticking (Command::cannot_see without motors_)
  uint32_t cannot_see_since_ms_ = 0;  ///< when the ticking started (the pattern's phase)
  uint8_t last_seq_ = 0;
  bool have_seq_ = false;
  bool report_due_ = false;
  BuildInfo build_;
  ResetCause reset_cause_ = ResetCause::kUnknown;
  uint16_t watchdog_resets_ = 0;
};

/// The pattern generator on its own (pure): outputs for `mode` at `elapsed_ms` after entering it.
uint8_t pattern_outputs(Mode mode, uint8_t motors, uint32_t elapsed_ms);
/// The cannot-see pattern on its own (pure): the outputs of the regions `cannot_see` at
/// `elapsed_ms` after the cue started (the double tick, kCannotSeePeriodMs).
uint8_t cannot_see_outputs(uint8_t cannot_see, uint32_t elapsed_ms);
/// Normal mode: the motors steady on, the other regions of `cannot_see` ticking.
uint8_t normal_outputs(uint8_t motors, uint8_t cannot_see, uint32_t cue_elapsed_ms);

}  // namespace haptic
}  // namespace glasses

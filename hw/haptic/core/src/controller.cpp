// SPDX-License-Identifier: Apache-2.0
#include "glasses/haptic/controller.hpp"

#include "glasses/haptic/cobs.hpp"

namespace glasses {
namespace haptic {

FrameReceiver::Event FrameReceiver::push(uint8_t byte, Command& out) {
  if (byte != 0) {
    if (len_ < kMaxFrame) {
      buf_[len_++] = byte;
    } else {
      overflow_ = true;
    }
    return Event::kNone;
  }
  const size_t len = len_;
  const bool overflow = overflow_;
  len_ = 0;
  overflow_ = false;
  if (len == 0 && !overflow) return Event::kNone;
  last_crc_error_ = false;
  if (overflow) return Event::kCorrupt;
  uint8_t payload[kMaxFrame];
  const size_t n = cobs_decode(buf_, len, payload, sizeof payload);
  if (n == 0) return Event::kCorrupt;
  const DecodeStatus status = parse_payload(payload, n, out);
  if (status == DecodeStatus::kOk) return Event::kPacket;
  if (status == DecodeStatus::kBadVersion) {
    uint8_t seq = 0;
    if (parse_request(payload, n, seq) == DecodeStatus::kOk) return Event::kRequest;
  }
  last_crc_error_ = status == DecodeStatus::kBadCrc;
  return Event::kCorrupt;
}

void Controller::enter(Mode m, uint32_t now_ms) {
  if (m == mode_) return;
  mode_ = m;
  mode_since_ms_ = now_ms;
  if (m == Mode::kWatchdogFault) ++stats_.watchdog_faults;
}

void Controller::on_byte(uint8_t byte, uint32_t now_ms) {
  Command cmd;
  const FrameReceiver::Event e = rx_.push(byte, cmd);
  if (e == FrameReceiver::Event::kCorrupt) {
    ++stats_.packets_corrupt;
    if (rx_.last_was_crc_error()) ++stats_.crc_errors;
    return;
  }
  if (e == FrameReceiver::Event::kRequest) {
    ++stats_.requests;
    report_due_ = true;
    return;
  }
  if (e != FrameReceiver::Event::kPacket) return;
  ++stats_.packets_ok;
  if (have_seq_ && cmd.seq != static_cast<uint8_t>(last_seq_ + 1)) ++stats_.seq_gaps;
  have_seq_ = true;
  last_seq_ = cmd.seq;
  last_valid_ms_ = now_ms;
  motors_ = cmd.motors;
  // A region whose motor is on shows the motor; the ticking starts afresh when it was off.
  const uint8_t cannot_see = static_cast<uint8_t>(cmd.cannot_see & ~cmd.motors & kMotorMask);
  const bool ticking = cannot_see_ != 0 && mode_ == Mode::kNormal;
  if (cannot_see != 0 && !(ticking && cmd.pattern == Pattern::kNormal)) {
    cannot_see_since_ms_ = now_ms;
  }
  cannot_see_ = cannot_see;
  switch (cmd.pattern) {
    case Pattern::kNormal:
      enter(Mode::kNormal, now_ms);
      break;
    case Pattern::kFault:
      enter(Mode::kCommandedFault, now_ms);
      break;
    case Pattern::kTest:
      enter(Mode::kTest, now_ms);
      break;
    case Pattern::kLostCamera:
      enter(Mode::kLostCamera, now_ms);
      break;
    case Pattern::kWaiting:
      enter(Mode::kWaiting, now_ms);
      break;
    case Pattern::kOff:
      enter(Mode::kOff, now_ms);
      break;
  }
}

StatusReport Controller::report(uint32_t now_ms) const {
  StatusReport r;
  r.protocol = kProtocolVersion;
  r.build = build_;
  r.reset_cause = reset_cause_;
  r.mode = static_cast<uint8_t>(mode_);
  r.uptime_ms = static_cast<uint32_t>(now_ms - start_ms_);
  r.packets_ok = stats_.packets_ok;
  r.packets_corrupt = stats_.packets_corrupt;
  r.crc_errors = stats_.crc_errors;
  r.seq_gaps = stats_.seq_gaps;
  r.watchdog_faults = stats_.watchdog_faults;
  r.watchdog_resets = watchdog_resets_;
  r.requests = stats_.requests;
  return r;
}

size_t Controller::take_report(uint32_t now_ms, uint8_t (&out)[kReportWireSize]) {
  report_due_ = false;
  return encode_report(report(now_ms), out);
}

uint8_t Controller::update(uint32_t now_ms) {
  if (mode_ != Mode::kWatchdogFault && mode_ != Mode::kOff &&
      static_cast<uint32_t>(now_ms - last_valid_ms_) >= kWatchdogMs) {
    enter(Mode::kWatchdogFault, now_ms);
  }
  if (mode_ == Mode::kNormal) {
    return normal_outputs(motors_, cannot_see_,
                          static_cast<uint32_t>(now_ms - cannot_see_since_ms_));
  }
  return pattern_outputs(mode_, motors_, static_cast<uint32_t>(now_ms - mode_since_ms_));
}

uint8_t cannot_see_outputs(uint8_t cannot_see, uint32_t elapsed_ms) {
  const uint32_t phase = elapsed_ms % kCannotSeePeriodMs;
  const uint32_t second = kCannotSeeTickMs + kCannotSeeGapMs;
  const bool on =
      phase < kCannotSeeTickMs || (phase >= second && phase < second + kCannotSeeTickMs);
  return on ? static_cast<uint8_t>(cannot_see & kMotorMask) : 0;
}

uint8_t normal_outputs(uint8_t motors, uint8_t cannot_see, uint32_t cue_elapsed_ms) {
  const uint8_t steady = static_cast<uint8_t>(motors & kMotorMask);
  return static_cast<uint8_t>(
      steady | cannot_see_outputs(static_cast<uint8_t>(cannot_see & ~steady), cue_elapsed_ms));
}

uint8_t pattern_outputs(Mode mode, uint8_t motors, uint32_t elapsed_ms) {
  switch (mode) {
    case Mode::kNormal:
      return static_cast<uint8_t>(motors & kMotorMask);
    case Mode::kCommandedFault:
    case Mode::kWatchdogFault:
      return (elapsed_ms % kFaultPeriodMs) < kFaultOnMs ? kMotorMask : 0;
    case Mode::kTest: {
      const uint32_t step = (elapsed_ms / kTestStepMs) % 4;
      return step < 3 ? static_cast<uint8_t>(1u << step) : 0;
    }
    case Mode::kLostCamera: {
      const uint32_t phase = elapsed_ms % kLostPeriodMs;
      const bool on =
          phase < kLostPulseMs || (phase >= 2 * kLostPulseMs && phase < 3 * kLostPulseMs);
      return on ? static_cast<uint8_t>(kMotorLeft | kMotorRight) : 0;
    }
    case Mode::kWaiting:
      return (elapsed_ms % kWaitingPeriodMs) < kWaitingOnMs ? kMotorCentre : 0;
    case Mode::kOff:
      return 0;
  }
  return kMotorMask;
}

}  // namespace haptic
}  // namespace glasses

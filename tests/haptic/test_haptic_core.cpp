// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "glasses/haptic/cobs.hpp"
#include "glasses/haptic/controller.hpp"
#include "glasses/haptic/crc16.hpp"
#include "glasses/haptic/protocol.hpp"

namespace glasses::haptic {
namespace {

std::vector<uint8_t> wire(const Command& c) {
  uint8_t out[kWireSize];
  const size_t n = encode_packet(c, out);
  return {out, out + n};
}

void feed(Controller& ctl, const std::vector<uint8_t>& bytes, uint32_t now) {
  for (uint8_t b : bytes) ctl.on_byte(b, now);
}

TEST(Crc16, CheckValueAndEmpty) {
  const uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc16_ccitt(text, sizeof text), 0x29B1);
  EXPECT_EQ(crc16_ccitt(text, 0), 0xFFFF);
  // Incremental equals one-shot.
  EXPECT_EQ(crc16_ccitt_update(crc16_ccitt(text, 4), text + 4, 5), 0x29B1);
}

TEST(Cobs, KnownVectors) {
  // From the COBS paper / Wikipedia examples.
  const std::vector<std::pair<std::vector<uint8_t>, std::vector<uint8_t>>> cases = {
      {{0x00}, {0x01, 0x01}},
      {{0x00, 0x00}, {0x01, 0x01, 0x01}},
      {{0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
      {{0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
      {{0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
  };
  for (const auto& [raw, enc] : cases) {
    uint8_t out[16];
    const size_t n = cobs_encode(raw.data(), raw.size(), out, sizeof out);
    EXPECT_EQ(std::vector<uint8_t>(out, out + n), enc);
    uint8_t dec[16];
    const size_t m = cobs_decode(enc.data(), enc.size(), dec, sizeof dec);
    EXPECT_EQ(std::vector<uint8_t>(dec, dec + m), raw);
  }
}

TEST(Cobs, RandomRoundTripsIncludingLongRuns) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    const size_t len = 1 + rng() % 600;
    std::vector<uint8_t> raw(len);
    const bool sparse_zeros = trial % 2 == 0;  // long non-zero runs exercise the 0xFF code
    for (auto& b : raw) b = static_cast<uint8_t>(sparse_zeros ? 1 + rng() % 255 : rng() % 4);
    std::vector<uint8_t> enc(cobs_max_encoded(len));
    const size_t n = cobs_encode(raw.data(), len, enc.data(), enc.size());
    ASSERT_GT(n, 0u);
    for (size_t i = 0; i < n; ++i) ASSERT_NE(enc[i], 0) << "zero in encoded data";
    std::vector<uint8_t> dec(len);
    ASSERT_EQ(cobs_decode(enc.data(), n, dec.data(), dec.size()), len);
    ASSERT_EQ(dec, raw);
  }
}

TEST(Cobs, RejectsMalformedFrames) {
  uint8_t out[16];
  const uint8_t zero_inside[] = {0x03, 0x11, 0x00};
  EXPECT_EQ(cobs_decode(zero_inside, sizeof zero_inside, out, sizeof out), 0u);
  const uint8_t overrun[] = {0x05, 0x11, 0x22};
  EXPECT_EQ(cobs_decode(overrun, sizeof overrun, out, sizeof out), 0u);
  EXPECT_EQ(cobs_decode(overrun, 0, out, sizeof out), 0u);
  const uint8_t fine[] = {0x05, 0x11, 0x22, 0x33, 0x44};
  EXPECT_EQ(cobs_decode(fine, sizeof fine, out, 3), 0u) << "does not fit";
  EXPECT_EQ(cobs_encode(fine, sizeof fine, out, 5), 0u) << "encoder capacity check";
}

TEST(Protocol, RoundTripAllCommands) {
  for (int motors = 0; motors < 8; ++motors) {
    for (int pattern = 0; pattern <= kPatternLast; ++pattern) {
      for (int seq : {0, 1, 0x7F, 0xFF}) {
        Command c;
        c.seq = static_cast<uint8_t>(seq);
        c.motors = static_cast<uint8_t>(motors);
        c.pattern = static_cast<Pattern>(pattern);
        const std::vector<uint8_t> w = wire(c);
        ASSERT_EQ(w.size(), kWireSize);
        ASSERT_EQ(w.back(), 0);
        for (size_t i = 0; i + 1 < w.size(); ++i) ASSERT_NE(w[i], 0);
        uint8_t payload[kMaxFrame];
        const size_t n = cobs_decode(w.data(), w.size() - 1, payload, sizeof payload);
        Command d;
        ASSERT_EQ(parse_payload(payload, n, d), DecodeStatus::kOk);
        EXPECT_EQ(d.seq, c.seq);
        EXPECT_EQ(d.motors, c.motors);
        EXPECT_EQ(d.pattern, c.pattern);
      }
    }
  }
}

TEST(Protocol, RejectsBadFields) {
  uint8_t p[kPayloadSize] = {kCommandVersion, 5, 0x40, 0, 0, 0};  // byte 2 bit 6 set
  auto seal = [&p]() {
    const uint16_t crc = crc16_ccitt(p, 4);
    p[4] = static_cast<uint8_t>(crc >> 8);
    p[5] = static_cast<uint8_t>(crc);
  };
  Command c;
  seal();
  EXPECT_EQ(parse_payload(p, kPayloadSize, c), DecodeStatus::kBadField);
  p[2] = 0x80;  // bit 7
  seal();
  EXPECT_EQ(parse_payload(p, kPayloadSize, c), DecodeStatus::kBadField);
  p[2] = 0x3F;  // all motor and cannot-see bits: valid since firmware 2.1.0
  seal();
  EXPECT_EQ(parse_payload(p, kPayloadSize, c), DecodeStatus::kOk);
  EXPECT_EQ(c.motors, kMotorMask);
  EXPECT_EQ(c.cannot_see, kMotorMask);
  p[2] = 0x01;
  p[3] = kPatternLast + 1;  // no such pattern
  seal();
  EXPECT_EQ(parse_payload(p, kPayloadSize, c), DecodeStatus::kBadField);
  p[3] = 0;
  p[0] = kRequestKind;  // not a motor command (a status request with a bad field)
  seal();
  EXPECT_EQ(parse_payload(p, kPayloadSize, c), DecodeStatus::kBadVersion);
  uint8_t seq = 0;
  EXPECT_EQ(parse_request(p, kPayloadSize, seq), DecodeStatus::kBadField);
  p[0] = kCommandVersion;
  seal();
  EXPECT_EQ(parse_payload(p, kPayloadSize, c), DecodeStatus::kOk);
  EXPECT_EQ(parse_payload(p, kPayloadSize - 1, c), DecodeStatus::kBadLength);
  p[1] ^= 0x10;
  EXPECT_EQ(parse_payload(p, kPayloadSize, c), DecodeStatus::kBadCrc);
}

// Every single-bit and every two-bit corruption of a packet's wire bytes is rejected: a plain
// motor command, and one carrying "cannot see" bits (byte 2 bits 3..5).
TEST(Protocol, BitFlipsAreNeverAccepted) {
  Command plain;
  plain.seq = 42;
  plain.motors = kMotorLeft | kMotorRight;
  Command blind;
  blind.seq = 43;
  blind.motors = kMotorLeft;
  blind.cannot_see = kMotorCentre | kMotorRight;
  for (const Command& c : {plain, blind}) {
    const std::vector<uint8_t> good = wire(c);
    const size_t bits = (good.size() - 1) * 8;  // the delimiter itself is not flipped
    int tried = 0;
    for (size_t a = 0; a < bits; ++a) {
      for (size_t b = a; b < bits; ++b) {
        std::vector<uint8_t> w = good;
        w[a / 8] ^= static_cast<uint8_t>(1u << (a % 8));
        if (b != a) w[b / 8] ^= static_cast<uint8_t>(1u << (b % 8));
        Controller ctl(0);
        feed(ctl, w, 0);
        ctl.on_byte(0, 0);  // a flip to 0x00 splits the frame: flush whatever is left
        ASSERT_EQ(ctl.stats().packets_ok, 0u) << "flip " << a << "," << b;
        ASSERT_GE(ctl.stats().packets_corrupt, 1u);
        ++tried;
      }
    }
    EXPECT_EQ(tried, 56 * 57 / 2);
    // The uncorrupted packet itself is accepted (the loop above could not pass vacuously).
    Controller ok(0);
    feed(ok, good, 0);
    EXPECT_EQ(ok.stats().packets_ok, 1u);
    EXPECT_EQ(ok.commanded_cannot_see(), static_cast<uint8_t>(c.cannot_see & ~c.motors));
  }
}

TEST(Protocol, CannotSeeBitsRoundTripInByte2Bits3To5) {
  for (int motors = 0; motors < 8; ++motors) {
    for (int blind = 0; blind < 8; ++blind) {
      Command c;
      c.seq = static_cast<uint8_t>(motors * 8 + blind);
      c.motors = static_cast<uint8_t>(motors);
      c.cannot_see = static_cast<uint8_t>(blind);
      const std::vector<uint8_t> w = wire(c);
      ASSERT_EQ(w.size(), kWireSize);
      uint8_t payload[kMaxFrame];
      ASSERT_EQ(cobs_decode(w.data(), w.size() - 1, payload, sizeof payload), kPayloadSize);
      EXPECT_EQ(payload[2], motors | (blind << 3));
      Command d;
      ASSERT_EQ(parse_payload(payload, kPayloadSize, d), DecodeStatus::kOk);
      EXPECT_EQ(d.motors, c.motors);
      EXPECT_EQ(d.cannot_see, c.cannot_see);
    }
  }
  // Without cannot-see bits the wire form is the one of firmware 2.0.0 (byte 2 = the motors):
  // known bytes of seq 7, left + right, normal.
  Command c;
  c.seq = 7;
  c.motors = kMotorLeft | kMotorRight;
  const std::vector<uint8_t> w = wire(c);
  uint8_t payload[kMaxFrame];
  ASSERT_EQ(cobs_decode(w.data(), w.size() - 1, payload, sizeof payload), kPayloadSize);
  const uint16_t crc = crc16_ccitt(payload, 4);
  EXPECT_EQ(payload[0], 1);
  EXPECT_EQ(payload[1], 7);
  EXPECT_EQ(payload[2], 0x05);
  EXPECT_EQ(payload[3], 0);
  EXPECT_EQ(payload[4], crc >> 8);
  EXPECT_EQ(payload[5], crc & 0xFF);
  // With them, bits 3..5 are set: firmware 2.0.0 required bits 3..7 to be 0 and drops the packet
  // (end to end with an emulated 2.0.0 controller: test_haptic_e2e, OlderControllerShowsTheFault).
  c.cannot_see = kMotorCentre;
  const std::vector<uint8_t> w2 = wire(c);
  ASSERT_EQ(cobs_decode(w2.data(), w2.size() - 1, payload, sizeof payload), kPayloadSize);
  EXPECT_NE(payload[2] & 0xF8, 0);
  EXPECT_EQ(kCommandVersion, 1) << "no version change: packets without the bits stay valid";
  EXPECT_EQ(kFirmwareVersion.major, 2);
  EXPECT_EQ(kFirmwareVersion.minor, 1);
}

TEST(FrameReceiver, ResynchronisesAfterGarbageAndOverflow) {
  Controller ctl(0);
  Command c;
  c.motors = kMotorCentre;
  // Garbage without delimiter longer than a frame, then a delimiter: one corrupt frame.
  feed(ctl, std::vector<uint8_t>(40, 0x55), 0);
  ctl.on_byte(0, 0);
  EXPECT_EQ(ctl.stats().packets_corrupt, 1u);
  // Empty frames are ignored, the next packet is accepted.
  feed(ctl, {0, 0, 0}, 0);
  feed(ctl, wire(c), 0);
  EXPECT_EQ(ctl.stats().packets_corrupt, 1u);
  EXPECT_EQ(ctl.stats().packets_ok, 1u);
  EXPECT_EQ(ctl.update(1), kMotorCentre);
  // A truncated packet followed by a good one: the truncated one is dropped and counted.
  std::vector<uint8_t> cut = wire(c);
  cut.erase(cut.begin() + 3, cut.end() - 1);
  feed(ctl, cut, 2);
  c.seq = 1;
  feed(ctl, wire(c), 2);
  EXPECT_EQ(ctl.stats().packets_corrupt, 2u);
  EXPECT_EQ(ctl.stats().packets_ok, 2u);
}

TEST(Controller, WatchdogFiresAt300msAndRecovers) {
  Controller ctl(1000);
  Command c;
  c.motors = kMotorLeft;
  feed(ctl, wire(c), 1000);
  EXPECT_EQ(ctl.update(1000), kMotorLeft);
  EXPECT_EQ(ctl.update(1299), kMotorLeft);
  EXPECT_EQ(ctl.mode(), Mode::kNormal);
  EXPECT_EQ(ctl.update(1300), kMotorMask) << "fault pattern starts with all motors on";
  EXPECT_EQ(ctl.mode(), Mode::kWatchdogFault);
  EXPECT_EQ(ctl.stats().watchdog_faults, 1u);
  EXPECT_EQ(ctl.update(1300 + kFaultOnMs - 1), kMotorMask);
  EXPECT_EQ(ctl.update(1300 + kFaultOnMs), 0);
  EXPECT_EQ(ctl.update(1300 + kFaultPeriodMs - 1), 0);
  EXPECT_EQ(ctl.update(1300 + kFaultPeriodMs), kMotorMask);
  // Corrupt packets do not feed the watchdog.
  std::vector<uint8_t> bad = wire(c);
  bad[3] ^= 0x40;
  feed(ctl, bad, 1900);
  EXPECT_EQ(ctl.mode(), Mode::kWatchdogFault);
  // The next valid packet restores normal operation at once.
  c.seq = 1;
  c.motors = kMotorRight;
  feed(ctl, wire(c), 2000);
  EXPECT_EQ(ctl.update(2000), kMotorRight);
  EXPECT_EQ(ctl.mode(), Mode::kNormal);
  EXPECT_EQ(ctl.stats().watchdog_faults, 1u);
}

TEST(Controller, StartsInFaultWithoutHostAndSurvivesClockWrap) {
  const uint32_t start = 0xFFFFFF00u;  // wraps 256 ms later
  Controller ctl(start);
  EXPECT_EQ(ctl.update(start + 299), 0);
  EXPECT_EQ(ctl.mode(), Mode::kNormal);
  EXPECT_EQ(ctl.update(start + 300), kMotorMask);
  EXPECT_EQ(ctl.mode(), Mode::kWatchdogFault);
  Command c;
  c.motors = kMotorCentre;
  feed(ctl, wire(c), start + 400);
  EXPECT_EQ(ctl.update(start + 400), kMotorCentre);
  EXPECT_EQ(ctl.update(start + 699), kMotorCentre);
  EXPECT_EQ(ctl.mode(), Mode::kNormal);
  EXPECT_EQ(ctl.update(start + 700), kMotorMask);
}

TEST(Controller, CommandedPatternsAndSequenceGaps) {
  Controller ctl(0);
  Command c;
  c.pattern = Pattern::kTest;
  const uint8_t expected[4] = {kMotorLeft, kMotorCentre, kMotorRight, 0};
  for (uint32_t step = 0; step < 4; ++step) {
    c.seq = static_cast<uint8_t>(step);
    feed(ctl, wire(c), step * kTestStepMs);  // repeated test packets keep the pattern's phase
    EXPECT_EQ(ctl.mode(), Mode::kTest);
    EXPECT_EQ(ctl.update(step * kTestStepMs), expected[step]) << "step " << step;
  }
  c.seq = 4;
  c.pattern = Pattern::kFault;
  c.motors = kMotorLeft;
  feed(ctl, wire(c), 1000);
  EXPECT_EQ(ctl.mode(), Mode::kCommandedFault);
  EXPECT_EQ(ctl.update(1000), kMotorMask);
  EXPECT_EQ(ctl.update(1000 + kFaultOnMs), 0);
  c.seq = 8;  // 5, 6, 7 lost
  c.pattern = Pattern::kNormal;
  feed(ctl, wire(c), 1250);
  EXPECT_EQ(ctl.update(1250), kMotorLeft);
  EXPECT_EQ(ctl.stats().seq_gaps, 1u);
  EXPECT_EQ(ctl.stats().watchdog_faults, 0u);
  EXPECT_EQ(ctl.stats().packets_ok, 6u);
}

TEST(Patterns, FaultIsDistinctFromEveryNormalState) {
  // Over one period the fault pattern turns all motors on and off together; a steady normal
  // state never changes, so no normal command can look like the fault.
  bool saw_on = false;
  bool saw_off = false;
  for (uint32_t t = 0; t < kFaultPeriodMs; ++t) {
    const uint8_t o = pattern_outputs(Mode::kWatchdogFault, 0, t);
    ASSERT_TRUE(o == 0 || o == kMotorMask);
    saw_on |= o == kMotorMask;
    saw_off |= o == 0;
  }
  EXPECT_TRUE(saw_on && saw_off);
  for (uint8_t m = 0; m < 8; ++m) {
    EXPECT_EQ(pattern_outputs(Mode::kNormal, m, 0), pattern_outputs(Mode::kNormal, m, 250));
  }
}

TEST(Patterns, LostCameraAndWaitingAreDistinctFromFaultTestAndNormal) {
  // Lost camera: left + right together, two pulses, then a pause; never the centre motor.
  const uint8_t outer = kMotorLeft | kMotorRight;
  EXPECT_EQ(pattern_outputs(Mode::kLostCamera, 0, 0), outer) << "starts with a pulse";
  EXPECT_EQ(pattern_outputs(Mode::kLostCamera, 0, kLostPulseMs - 1), outer);
  EXPECT_EQ(pattern_outputs(Mode::kLostCamera, 0, kLostPulseMs), 0);
  EXPECT_EQ(pattern_outputs(Mode::kLostCamera, 0, 2 * kLostPulseMs), outer);
  EXPECT_EQ(pattern_outputs(Mode::kLostCamera, 0, 3 * kLostPulseMs), 0);
  EXPECT_EQ(pattern_outputs(Mode::kLostCamera, 0, kLostPeriodMs - 1), 0);
  EXPECT_EQ(pattern_outputs(Mode::kLostCamera, 0, kLostPeriodMs), outer);
  // Waiting: the centre motor alone, one short pulse per period.
  EXPECT_EQ(pattern_outputs(Mode::kWaiting, 7, 0), kMotorCentre);
  EXPECT_EQ(pattern_outputs(Mode::kWaiting, 7, kWaitingOnMs), 0);
  EXPECT_EQ(pattern_outputs(Mode::kWaiting, 7, kWaitingPeriodMs), kMotorCentre);
  // Over a long window the three pulsing patterns never give the same output sequence.
  int lost_vs_fault = 0;
  int lost_vs_test = 0;
  int waiting_vs_fault = 0;
  for (uint32_t t = 0; t < 6000; ++t) {
    const uint8_t lost = pattern_outputs(Mode::kLostCamera, 0, t);
    const uint8_t waiting = pattern_outputs(Mode::kWaiting, 0, t);
    EXPECT_EQ(lost & kMotorCentre, 0) << t;
    EXPECT_EQ(waiting & outer, 0) << t;
    lost_vs_fault += lost != pattern_outputs(Mode::kWatchdogFault, 0, t);
    lost_vs_test += lost != pattern_outputs(Mode::kTest, 0, t);
    waiting_vs_fault += waiting != pattern_outputs(Mode::kWatchdogFault, 0, t);
  }
  EXPECT_GT(lost_vs_fault, 1000);
  EXPECT_GT(lost_vs_test, 1000);
  EXPECT_GT(waiting_vs_fault, 1000);
  for (uint8_t m = 0; m < 8; ++m) EXPECT_EQ(pattern_outputs(Mode::kOff, m, 0), 0);
}

/// The pulses of one motor's output over [0, span_ms): each pulse's length in ms.
template <typename Outputs>
std::vector<uint32_t> pulses(Outputs outputs, uint8_t motor, uint32_t span_ms) {
  std::vector<uint32_t> out;
  uint32_t run = 0;
  for (uint32_t t = 0; t <= span_ms; ++t) {
    const bool on = t < span_ms && (outputs(t) & motor) != 0;
    if (on) {
      ++run;
    } else if (run > 0) {
      out.push_back(run);
      run = 0;
    }
  }
  return out;
}

TEST(Patterns, CannotSeeIsAShortDoubleTickEveryTwoSeconds) {
  // Timing: tick [0, 50), gap, tick [150, 200), off until 2000, again.
  const uint8_t all = kMotorMask;
  EXPECT_EQ(cannot_see_outputs(all, 0), all) << "the first tick at once";
  EXPECT_EQ(cannot_see_outputs(all, kCannotSeeTickMs - 1), all);
  EXPECT_EQ(cannot_see_outputs(all, kCannotSeeTickMs), 0);
  EXPECT_EQ(cannot_see_outputs(all, kCannotSeeTickMs + kCannotSeeGapMs - 1), 0);
  EXPECT_EQ(cannot_see_outputs(all, kCannotSeeTickMs + kCannotSeeGapMs), all);
  EXPECT_EQ(cannot_see_outputs(all, 2 * kCannotSeeTickMs + kCannotSeeGapMs - 1), all);
  EXPECT_EQ(cannot_see_outputs(all, 2 * kCannotSeeTickMs + kCannotSeeGapMs), 0);
  EXPECT_EQ(cannot_see_outputs(all, kCannotSeePeriodMs - 1), 0);
  EXPECT_EQ(cannot_see_outputs(all, kCannotSeePeriodMs), all);
  // Per region: only the regions given tick.
  for (uint8_t r = 0; r < 8; ++r) EXPECT_EQ(cannot_see_outputs(r, 0), r);
  // A region whose motor is on shows the motor steady; the others tick.
  EXPECT_EQ(normal_outputs(kMotorLeft, kMotorLeft | kMotorRight, 0), kMotorLeft | kMotorRight);
  EXPECT_EQ(normal_outputs(kMotorLeft, kMotorLeft | kMotorRight, 100), kMotorLeft);
  EXPECT_EQ(normal_outputs(kMotorLeft, 0, 100), kMotorLeft);

  // Distinct from every other pattern felt on a motor: the pulse lengths over 6 s.
  const uint32_t span = 6000;
  const auto blind =
      pulses([](uint32_t t) { return cannot_see_outputs(kMotorMask, t); }, kMotorLeft, span);
  ASSERT_EQ(blind.size(), 6u) << "two ticks every 2 s";
  for (uint32_t p : blind) EXPECT_EQ(p, kCannotSeeTickMs);
  struct Other {
    const char* name;
    Mode mode;
    uint8_t motor;
  };
  for (const Other& o :
       {Other{"fault", Mode::kWatchdogFault, kMotorLeft},
        Other{"lost camera", Mode::kLostCamera, kMotorLeft},
        Other{"waiting", Mode::kWaiting, kMotorCentre}, Other{"test", Mode::kTest, kMotorLeft}}) {
    const auto other =
        pulses([&o](uint32_t t) { return pattern_outputs(o.mode, 0, t); }, o.motor, span);
    ASSERT_FALSE(other.empty()) << o.name;
    // Every other pattern's pulses are at least twice as long as a tick...
    for (uint32_t p : other) EXPECT_GE(p, 2 * kCannotSeeTickMs) << o.name;
    // ... and come at least as often as the ticks.
    EXPECT_GE(other.size(), blind.size() / 2) << o.name;
  }
  // Steady on is never a tick.
  const auto steady =
      pulses([](uint32_t) { return normal_outputs(kMotorLeft, 0, 0); }, kMotorLeft, span);
  ASSERT_EQ(steady.size(), 1u);
  EXPECT_EQ(steady[0], span);
}

TEST(Controller, CannotSeeTicksInNormalModeAndKeepsItsPhaseAcrossPackets) {
  Controller ctl(0);
  Command c;
  c.motors = kMotorLeft;
  c.cannot_see = kMotorCentre | kMotorLeft;  // the left motor wins in its own region
  feed(ctl, wire(c), 1000);
  EXPECT_EQ(ctl.mode(), Mode::kNormal);
  EXPECT_EQ(ctl.commanded_cannot_see(), kMotorCentre);
  EXPECT_EQ(ctl.update(1000), kMotorLeft | kMotorCentre) << "the first tick at the start";
  EXPECT_EQ(ctl.update(1000 + kCannotSeeTickMs), kMotorLeft);
  // Packets every 40 ms keep the phase: the second tick at 150 ms after the start.
  for (uint32_t t = 1040; t <= 1280; t += 40) {
    c.seq = static_cast<uint8_t>(c.seq + 1);
    feed(ctl, wire(c), t);
    const uint32_t phase = (t - 1000) % kCannotSeePeriodMs;
    const bool tick = phase < 50 || (phase >= 150 && phase < 200);
    EXPECT_EQ(ctl.update(t), tick ? kMotorLeft | kMotorCentre : kMotorLeft) << t;
  }
  // The cue ends: steady left only.
  c.seq = static_cast<uint8_t>(c.seq + 1);
  c.cannot_see = 0;
  feed(ctl, wire(c), 1300);
  EXPECT_EQ(ctl.update(1300), kMotorLeft);
  // It starts again later: the first tick at once.
  c.seq = static_cast<uint8_t>(c.seq + 1);
  c.cannot_see = kMotorRight;
  feed(ctl, wire(c), 1337);
  EXPECT_EQ(ctl.update(1337), kMotorLeft | kMotorRight);
  // Another pattern overrides the cue; back to normal restarts its phase.
  c.seq = static_cast<uint8_t>(c.seq + 1);
  c.pattern = Pattern::kFault;
  feed(ctl, wire(c), 1400);
  EXPECT_EQ(ctl.update(1400), kMotorMask);
  c.seq = static_cast<uint8_t>(c.seq + 1);
  c.pattern = Pattern::kNormal;
  c.motors = 0;
  feed(ctl, wire(c), 1460);
  EXPECT_EQ(ctl.update(1460), kMotorRight);
  EXPECT_EQ(ctl.update(1460 + kCannotSeeTickMs), 0);
  // The watchdog still guards it.
  EXPECT_EQ(ctl.update(1460 + kWatchdogMs), kMotorMask);
  EXPECT_EQ(ctl.mode(), Mode::kWatchdogFault);
  EXPECT_EQ(ctl.stats().packets_corrupt, 0u);
}

TEST(Controller, LostCameraAndWaitingAreCommandedAndFedByTheWatchdog) {
  Controller ctl(0);
  Command c;
  c.pattern = Pattern::kWaiting;
  feed(ctl, wire(c), 10);
  EXPECT_EQ(ctl.mode(), Mode::kWaiting);
  EXPECT_EQ(ctl.update(10), kMotorCentre);
  c.seq = 1;
  c.pattern = Pattern::kLostCamera;
  feed(ctl, wire(c), 200);
  EXPECT_EQ(ctl.mode(), Mode::kLostCamera);
  EXPECT_EQ(ctl.update(200), kMotorLeft | kMotorRight);
  // Repeated lost-camera packets keep the pattern's phase.
  c.seq = 2;
  feed(ctl, wire(c), 300);
  EXPECT_EQ(ctl.update(300), 0);
  EXPECT_EQ(ctl.update(400), kMotorLeft | kMotorRight);
  // The watchdog still guards these modes: a silent host is a fault.
  EXPECT_EQ(ctl.update(599), 0);
  EXPECT_EQ(ctl.mode(), Mode::kLostCamera);
  EXPECT_EQ(ctl.update(600), kMotorMask);
  EXPECT_EQ(ctl.mode(), Mode::kWatchdogFault);
}

TEST(Controller, OffSilencesTheMotorsAndDisarmsTheWatchdogUntilTheNextPacket) {
  Controller ctl(0);
  Command c;
  c.motors = kMotorMask;
  feed(ctl, wire(c), 0);
  EXPECT_EQ(ctl.update(0), kMotorMask);
  c.seq = 1;
  c.pattern = Pattern::kOff;
  feed(ctl, wire(c), 50);
  EXPECT_EQ(ctl.mode(), Mode::kOff);
  EXPECT_EQ(ctl.update(50), 0) << "off ignores the motor bits";
  for (uint32_t t = 50; t < 60000; t += 7) ASSERT_EQ(ctl.update(t), 0) << t;
  EXPECT_EQ(ctl.mode(), Mode::kOff);
  EXPECT_EQ(ctl.stats().watchdog_faults, 0u);
  // The next packet re-arms the watchdog.
  c.seq = 2;
  c.pattern = Pattern::kNormal;
  c.motors = kMotorLeft;
  feed(ctl, wire(c), 60000);
  EXPECT_EQ(ctl.update(60000), kMotorLeft);
  EXPECT_EQ(ctl.update(60299), kMotorLeft);
  EXPECT_EQ(ctl.update(60300), kMotorMask);
  EXPECT_EQ(ctl.mode(), Mode::kWatchdogFault);
}

TEST(ProtocolV2, MotorCommandsKeepTheirVersion1WireForm) {
  // A version 1 controller must obey every motor packet of a version 2 host: byte 0 stays 1.
  Command c;
  c.seq = 7;
  c.motors = kMotorLeft | kMotorRight;
  c.pattern = Pattern::kWaiting;
  const std::vector<uint8_t> w = wire(c);
  uint8_t payload[kMaxFrame];
  ASSERT_EQ(cobs_decode(w.data(), w.size() - 1, payload, sizeof payload), kPayloadSize);
  EXPECT_EQ(payload[0], 1);
  EXPECT_EQ(kCommandVersion, 1);
  EXPECT_EQ(kProtocolVersion, 2);
}

TEST(ProtocolV2, RequestAndReportRoundTrip) {
  uint8_t req[kWireSize];
  ASSERT_EQ(encode_request(42, req), kWireSize);
  uint8_t payload[64];
  ASSERT_EQ(cobs_decode(req, kWireSize - 1, payload, sizeof payload), kPayloadSize);
  uint8_t seq = 0;
  EXPECT_EQ(parse_request(payload, kPayloadSize, seq), DecodeStatus::kOk);
  EXPECT_EQ(seq, 42);
  Command cmd;
  EXPECT_EQ(parse_payload(payload, kPayloadSize, cmd), DecodeStatus::kBadVersion)
      << "a version 1 controller drops a request";

  StatusReport r;
  r.build.version = {2, 7, 9};
  r.build.build_id = 0xDEADBEEF;
  r.build.board = Board::kSam3x8e;
  r.reset_cause = ResetCause::kWatchdog;
  r.mode = 3;
  r.uptime_ms = 0x01020304;
  r.packets_ok = 1000000;
  r.packets_corrupt = 17;
  r.crc_errors = 5;
  r.seq_gaps = 2;
  r.watchdog_faults = 3;
  r.watchdog_resets = 0x1234;
  r.requests = 9;
  uint8_t out[kReportWireSize];
  const size_t n = encode_report(r, out);
  ASSERT_LE(n, kReportWireSize);
  EXPECT_EQ(out[n - 1], 0);
  ASSERT_EQ(cobs_decode(out, n - 1, payload, sizeof payload), kReportPayloadSize);
  StatusReport back;
  ASSERT_EQ(parse_report(payload, kReportPayloadSize, back), DecodeStatus::kOk);
  EXPECT_EQ(back.protocol, 2);
  EXPECT_EQ(back.build.version.minor, 7);
  EXPECT_EQ(back.build.build_id, 0xDEADBEEFu);
  EXPECT_EQ(back.build.board, Board::kSam3x8e);
  EXPECT_EQ(back.reset_cause, ResetCause::kWatchdog);
  EXPECT_EQ(back.uptime_ms, 0x01020304u);
  EXPECT_EQ(back.packets_ok, 1000000u);
  EXPECT_EQ(back.packets_corrupt, 17u);
  EXPECT_EQ(back.crc_errors, 5u);
  EXPECT_EQ(back.seq_gaps, 2u);
  EXPECT_EQ(back.watchdog_faults, 3u);
  EXPECT_EQ(back.watchdog_resets, 0x1234);
  EXPECT_EQ(back.requests, 9u);
  // Every single-bit flip of the report is caught.
  for (size_t bit = 0; bit < kReportPayloadSize * 8; ++bit) {
    uint8_t flipped[kReportPayloadSize];
    for (size_t i = 0; i < kReportPayloadSize; ++i) flipped[i] = payload[i];
    flipped[bit / 8] = static_cast<uint8_t>(flipped[bit / 8] ^ (1u << (bit % 8)));
    EXPECT_NE(parse_report(flipped, kReportPayloadSize, back), DecodeStatus::kOk) << bit;
  }
  EXPECT_EQ(parse_report(payload, kReportPayloadSize - 1, back), DecodeStatus::kBadLength);
}

TEST(ProtocolV2, VersionOrder) {
  EXPECT_LT(compare_versions({1, 9, 9}, {2, 0, 0}), 0);
  EXPECT_LT(compare_versions({2, 0, 0}, {2, 0, 1}), 0);
  EXPECT_LT(compare_versions({2, 0, 9}, {2, 1, 0}), 0);
  EXPECT_EQ(compare_versions({2, 1, 0}, {2, 1, 0}), 0);
  EXPECT_GT(compare_versions({3, 0, 0}, {2, 9, 9}), 0);
}

TEST(ProtocolV2, ControllerAnswersRequestsWithoutFeedingTheWatchdog) {
  Controller ctl(0);
  BuildInfo b;
  b.version = kFirmwareVersion;
  b.build_id = 0x1234ABCD;
  b.board = Board::kAtmega32u4;
  ctl.set_identity(b, ResetCause::kExternal, 4);
  EXPECT_FALSE(ctl.report_due());
  Command c;
  c.motors = kMotorCentre;
  feed(ctl, wire(c), 10);
  uint8_t req[kWireSize];
  encode_request(0, req);
  const std::vector<uint8_t> request(req, req + kWireSize);
  feed(ctl, request, 200);
  EXPECT_TRUE(ctl.report_due());
  EXPECT_EQ(ctl.stats().requests, 1u);
  EXPECT_EQ(ctl.stats().packets_ok, 1u);
  EXPECT_EQ(ctl.stats().packets_corrupt, 0u);
  // Requests alone do not keep the motors alive: 300 ms after the last motor command, the fault.
  feed(ctl, request, 305);
  EXPECT_EQ(ctl.update(310), kMotorMask);
  EXPECT_EQ(ctl.mode(), Mode::kWatchdogFault);
  // A bit-flipped command counts as corrupt and as a CRC error.
  std::vector<uint8_t> bad = wire(c);
  bad[3] ^= 0x01;
  feed(ctl, bad, 320);
  EXPECT_EQ(ctl.stats().packets_corrupt, 1u);
  EXPECT_EQ(ctl.stats().crc_errors, 1u);
  uint8_t out[kReportWireSize];
  const size_t n = ctl.take_report(1500, out);
  EXPECT_FALSE(ctl.report_due());
  uint8_t payload[64];
  const size_t m = cobs_decode(out, n - 1, payload, sizeof payload);
  StatusReport r;
  ASSERT_EQ(parse_report(payload, m, r), DecodeStatus::kOk);
  EXPECT_EQ(r.build.build_id, 0x1234ABCDu);
  EXPECT_EQ(r.build.board, Board::kAtmega32u4);
  EXPECT_EQ(r.reset_cause, ResetCause::kExternal);
  EXPECT_EQ(r.watchdog_resets, 4);
  EXPECT_EQ(r.uptime_ms, 1500u);
  EXPECT_EQ(r.packets_ok, 1u);
  EXPECT_EQ(r.requests, 2u);
  EXPECT_EQ(r.watchdog_faults, 1u);
  EXPECT_EQ(r.crc_errors, 1u);
  EXPECT_EQ(r.mode, static_cast<uint8_t>(Mode::kWatchdogFault));
}

}  // namespace
}  // namespace glasses::haptic

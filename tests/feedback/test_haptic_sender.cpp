// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>

#include <vector>

#include "glasses/feedback/haptic_link.hpp"
#include "glasses/haptic/cobs.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::feedback {
namespace {

class FakePort final : public SerialPort {
 public:
  bool write(const std::uint8_t* data, std::size_t len) override {
    if (broken) return false;
    writes.emplace_back(data, data + len);
    return true;
  }
  [[nodiscard]] std::string error() const override { return broken ? "haptic: fake broken" : ""; }
  bool broken = false;
  std::vector<std::vector<std::uint8_t>> writes;
};

/// Decodes the packets of one write (skipping a leading resync 0x00).
std::vector<haptic::Command> decode(const std::vector<std::uint8_t>& w) {
  std::vector<haptic::Command> out;
  haptic::FrameReceiver rx;
  for (std::uint8_t b : w) {
    haptic::Command c;
    if (rx.push(b, c) == haptic::FrameReceiver::Event::kPacket) out.push_back(c);
  }
  return out;
}

TEST(HapticSender, SendsEveryFrameAndKeepsAliveEvery100ms) {
  double now = 0.0;
  FakePort port;
  HapticSender s(port, [&now] { return now; });
  s.tick();  // nothing sent yet: the first tick sends the (all off) state at once
  ASSERT_EQ(port.writes.size(), 1u);
  EXPECT_EQ(port.writes[0][0], 0) << "first packet starts with a resync delimiter";
  s.send(haptic::kMotorLeft);
  ASSERT_EQ(port.writes.size(), 2u);
  EXPECT_EQ(port.writes[1].size(), haptic::kWireSize);
  now = 99.0;
  s.tick();
  EXPECT_EQ(port.writes.size(), 2u) << "99 ms: no keepalive yet";
  now = 100.0;
  s.tick();
  ASSERT_EQ(port.writes.size(), 3u) << "100 ms: keepalive repeats the last state";
  const auto c = decode(port.writes[2]);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].motors, haptic::kMotorLeft);
  EXPECT_EQ(c[0].seq, 2);
  now = 150.0;
  s.send(haptic::kMotorRight, haptic::Pattern::kTest);
  now = 249.0;
  s.tick();
  EXPECT_EQ(port.writes.size(), 4u) << "a frame resets the keepalive timer";
  now = 250.0;
  s.tick();
  ASSERT_EQ(port.writes.size(), 5u);
  const auto d = decode(port.writes[4]);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].motors, haptic::kMotorRight);
  EXPECT_EQ(d[0].pattern, haptic::Pattern::kTest);
  EXPECT_EQ(d[0].seq, 4);
  EXPECT_EQ(s.sent(), 5);
}

TEST(HapticSender, FailureIsCountedAndNextPacketResynchronises) {
  double now = 0.0;
  FakePort port;
  HapticSender s(port, [&now] { return now; });
  s.send(haptic::kMotorCentre);
  port.broken = true;
  s.send(haptic::kMotorCentre);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.failed(), 1);
  port.broken = false;
  s.send(haptic::kMotorCentre);
  EXPECT_TRUE(s.ok());
  ASSERT_EQ(port.writes.size(), 2u);
  EXPECT_EQ(port.writes[1][0], 0) << "after a failure, a delimiter first";
  EXPECT_EQ(decode(port.writes[1]).at(0).seq, 2) << "the lost packet keeps its number";
}

TEST(HapticLink, EmulatorRunsTheFirmwareCoreInProcess) {
  double now = 1000.0;
  auto link = make_haptic_link("emulator", [&now] { return now; });
  ASSERT_NE(link->emulator(), nullptr);
  link->send({true, false, true});
  EXPECT_EQ(link->emulator()->update(1000), haptic::kMotorLeft | haptic::kMotorRight);
  now = 1250.0;
  link->tick();  // keepalive
  EXPECT_EQ(link->emulator()->update(1540), haptic::kMotorLeft | haptic::kMotorRight);
  EXPECT_EQ(link->emulator()->update(1550), haptic::kMotorMask) << "300 ms after the keepalive";
  EXPECT_EQ(link->emulator()->mode(), haptic::Mode::kWatchdogFault);
  now = 1600.0;
  link->send({false, true, false});
  EXPECT_EQ(link->emulator()->update(1600), haptic::kMotorCentre);
  EXPECT_EQ(link->emulator()->stats().packets_corrupt, 0u);
  EXPECT_TRUE(link->ok());
  auto none = make_haptic_link("none");
  none->send({true, true, true});
  EXPECT_EQ(none->emulator(), nullptr);
  EXPECT_THROW(make_haptic_link("/dev/ttyGLASSES_NONE"), Error);
}

}  // namespace
}  // namespace glasses::feedback

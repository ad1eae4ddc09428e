// SPDX-License-Identifier: Apache-2.0
// End to end: the firmware core runs as a separate process (haptic_emulator) on a pseudo-terminal;
// the host's HapticSender writes to it through libserialport; the emulator's record of its
// "motors" is checked: commands applied, the 300 ms watchdog fault pattern, corrupt bytes dropped
// and counted, recovery after the fault, and the host's behaviour when the port disappears.
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/ioctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "glasses/feedback/haptic_link.hpp"
#include "glasses/stereo/error.hpp"
#include "haptic_emulator_fixture.hpp"

namespace glasses::feedback {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

using haptic_test::Emulator;
using haptic_test::Line;
using haptic_test::temp_dir;

std::string fmt_order(std::initializer_list<int> modes) {
  std::string s;
  for (int m : modes) s += static_cast<char>('0' + m);
  return s;
}

/// Sends `motors` every 40 ms (a 25 fps host) for `duration`.
void stream(HapticSender& s, std::uint8_t motors, std::chrono::milliseconds duration) {
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    s.send(motors);
    std::this_thread::sleep_for(40ms);
  }
}

TEST(HapticEndToEnd, CommandsWatchdogCorruptionAndRecovery) {
  const fs::path dir = temp_dir("haptic_e2e");
  Emulator emu(dir);
  LibSerialPort port(emu.port_name(), 38400, steady_clock_ms);
  HapticSender sender(port, steady_clock_ms);

  stream(sender, haptic::kMotorLeft, 300ms);
  stream(sender, haptic::kMotorCentre | haptic::kMotorRight, 200ms);
  // Two corrupt frames on the line: a packet with a flipped bit, and noise.
  haptic::Command c;
  c.motors = haptic::kMotorLeft;
  std::uint8_t bad[haptic::kWireSize];
  haptic::encode_packet(c, bad);
  bad[2] ^= 0x04;
  ASSERT_TRUE(port.write(bad, sizeof bad));
  const std::uint8_t noise[] = {0x13, 0x37, 0xFF, 0x42, 0x00};
  ASSERT_TRUE(port.write(noise, sizeof noise));
  stream(sender, haptic::kMotorCentre | haptic::kMotorRight, 200ms);
  std::this_thread::sleep_for(800ms);  // host silent: watchdog
  stream(sender, haptic::kMotorRight, 300ms);
  emu.stop();

  const std::vector<Line> lines = emu.lines();
  fs::remove_all(dir);
  ASSERT_FALSE(lines.empty());
  const Line& stats = lines.back();
  ASSERT_EQ(stats.kind, "stats") << stats.text;
  EXPECT_NE(stats.text.find("corrupt=2 "), std::string::npos) << stats.text;
  EXPECT_NE(stats.text.find("gaps=0 "), std::string::npos) << stats.text;

  // Walk through the record in order.
  std::size_t i = 0;
  auto find = [&](auto pred) {
    while (i < lines.size() && !pred(lines[i])) ++i;
    return i < lines.size();
  };
  ASSERT_TRUE(find([](const Line& l) { return l.kind == "out" && l.motors == 1 && l.mode == 0; }))
      << "left motor command applied";
  ASSERT_TRUE(find([](const Line& l) { return l.kind == "out" && l.motors == 6 && l.mode == 0; }))
      << "centre + right command applied";
  long last_rx = -1;
  while (i < lines.size() && !(lines[i].kind == "out" && lines[i].mode == 3)) {
    if (lines[i].kind == "rx") last_rx = lines[i].t;
    ++i;
  }
  ASSERT_LT(i, lines.size()) << "no watchdog fault after the host went silent";
  ASSERT_GE(last_rx, 0);
  const long fault_t = lines[i].t;
  EXPECT_GE(fault_t - last_rx, 300) << "fault before the 300 ms timeout";
  EXPECT_LE(fault_t - last_rx, 1000) << "fault far too late";
  EXPECT_EQ(lines[i].motors, 7) << "fault pattern starts with all motors on";
  // The fault pattern pulses: all off, then all on again, while still in fault.
  std::size_t j = i + 1;
  int transitions = 0;
  for (; j < lines.size() && lines[j].kind == "out" && lines[j].mode == 3; ++j) {
    EXPECT_TRUE(lines[j].motors == 0 || lines[j].motors == 7) << lines[j].text;
    ++transitions;
  }
  EXPECT_GE(transitions, 2) << "fault pattern did not pulse";
  i = j;
  ASSERT_TRUE(find([](const Line& l) { return l.kind == "out" && l.motors == 4 && l.mode == 0; }))
      << "no recovery after the fault";
}

/// Sends `motors` with `pattern` every 40 ms for `duration`.
void stream_pattern(HapticSender& s, haptic::Pattern pattern, std::chrono::milliseconds duration) {
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    s.send(0, pattern);
    std::this_thread::sleep_for(40ms);
  }
}

TEST(HapticEndToEnd, WaitingLostCameraAndASilentOff) {
  const fs::path dir = temp_dir("haptic_patterns");
  Emulator emu(dir);
  LibSerialPort port(emu.port_name(), 38400, steady_clock_ms);
  HapticSender sender(port, steady_clock_ms);
  stream_pattern(sender, haptic::Pattern::kWaiting, 1200ms);
  stream(sender, haptic::kMotorLeft, 200ms);
  stream_pattern(sender, haptic::Pattern::kLostCamera, 1200ms);
  stream(sender, haptic::kMotorRight, 200ms);
  sender.send(0, haptic::Pattern::kOff);
  std::this_thread::sleep_for(900ms);  // three watchdog timeouts: an off controller stays silent
  emu.stop();

  const std::vector<Line> lines = emu.lines();
  fs::remove_all(dir);
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.back().text.find("corrupt=0 "), std::string::npos) << lines.back().text;
  // Mode numbers as the emulator prints them (glasses::haptic::Mode).
  constexpr int kNormal = 0, kWatchdog = 3, kLost = 4, kWaiting = 5, kOff = 6;
  std::size_t first_rx = 0;
  while (first_rx < lines.size() && lines[first_rx].kind != "rx") ++first_rx;
  ASSERT_LT(first_rx, lines.size());
  int waiting_on = 0, waiting_off = 0, lost_on = 0, lost_off = 0;
  bool saw_off = false;
  std::string order;  // the modes in the order they appeared on the motors
  for (std::size_t i = first_rx; i < lines.size(); ++i) {
    const Line& l = lines[i];
    if (l.kind != "out") continue;
    EXPECT_NE(l.mode, kWatchdog) << l.text;
    if (order.empty() || order.back() != static_cast<char>('0' + l.mode)) {
      order += static_cast<char>('0' + l.mode);
    }
    if (l.mode == kWaiting) {
      EXPECT_TRUE(l.motors == haptic::kMotorCentre || l.motors == 0) << l.text;
      (l.motors != 0 ? waiting_on : waiting_off) += 1;
    } else if (l.mode == kLost) {
      EXPECT_TRUE(l.motors == (haptic::kMotorLeft | haptic::kMotorRight) || l.motors == 0)
          << l.text;
      (l.motors != 0 ? lost_on : lost_off) += 1;
    } else if (l.mode == kOff) {
      EXPECT_EQ(l.motors, 0) << l.text;
      saw_off = true;
    }
  }
  // Waiting pulses once a second (two pulses in 1.2 s), lost-camera twice a second.
  EXPECT_GE(waiting_on, 2);
  EXPECT_GE(waiting_off, 1);
  EXPECT_GE(lost_on, 3);
  EXPECT_GE(lost_off, 2);
  EXPECT_TRUE(saw_off);
  EXPECT_EQ(order, fmt_order({kWaiting, kNormal, kLost, kNormal, kOff})) << order;
  EXPECT_EQ(lines[lines.size() - 2].mode, kOff) << "the last output before the stats is off";
}

/// Sends `motors` with the cannot-see regions `blind` every 40 ms for `duration`.
void stream_blind(HapticSender& s, std::uint8_t motors, std::uint8_t blind,
                  std::chrono::milliseconds duration) {
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    s.send(motors, haptic::Pattern::kNormal, blind);
    std::this_thread::sleep_for(40ms);
  }
}

/// The lengths (ms) of the pulses of `motor` in the emulator's record, normal mode only.
std::vector<long> normal_pulses(const std::vector<Line>& lines, int motor) {
  std::vector<long> out;
  long since = -1;
  for (const Line& l : lines) {
    if (l.kind != "out") continue;
    const bool on = l.mode == 0 && (l.motors & motor) != 0;
    if (on && since < 0) since = l.t;
    if (!on && since >= 0) {
      out.push_back(l.t - since);
      since = -1;
    }
  }
  return out;
}

TEST(HapticEndToEnd, CannotSeeTicksOnItsRegionsWhileAMotorStaysSteady) {
  const fs::path dir = temp_dir("haptic_cannot_see");
  Emulator emu(dir);
  LibSerialPort port(emu.port_name(), 38400, steady_clock_ms);
  HapticSender sender(port, steady_clock_ms);
  // Left motor on, centre and right cannot see for 4.5 s (three double ticks), then clear.
  stream_blind(sender, haptic::kMotorLeft, haptic::kMotorCentre | haptic::kMotorRight, 4500ms);
  stream(sender, 0, 200ms);
  sender.send(0, haptic::Pattern::kOff);
  std::this_thread::sleep_for(100ms);
  emu.stop();
  const std::vector<Line> lines = emu.lines();
  fs::remove_all(dir);
  std::string log;
  for (const Line& l : lines) log += l.text + "\n";
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.back().text.find("corrupt=0 "), std::string::npos) << lines.back().text;
  bool saw_rx_bits = false;
  for (const Line& l : lines) {
    EXPECT_FALSE(l.kind == "out" && l.mode == 3) << "no watchdog fault\n" << log;
    saw_rx_bits |= l.kind == "rx" && l.text.find("cannot_see=6") != std::string::npos;
  }
  EXPECT_TRUE(saw_rx_bits) << log;
  for (int motor : {int{haptic::kMotorCentre}, int{haptic::kMotorRight}}) {
    const std::vector<long> ticks = normal_pulses(lines, motor);
    EXPECT_EQ(ticks.size(), 6u) << "three double ticks in 4.5 s\n" << log;
    // 50 ms each on the controller's clock (exact in test_haptic_core); the record's time stamps
    // follow the emulator's loop, late by a scheduling delay on a loaded machine: shorter than any
    // other pattern's pulse (lost camera 100 ms) is what is checked here.
    for (long t : ticks) {
      EXPECT_GE(t, 1) << log;
      EXPECT_LT(t, 100) << log;
    }
  }
  const std::vector<long> left = normal_pulses(lines, haptic::kMotorLeft);
  ASSERT_EQ(left.size(), 1u) << log;
  EXPECT_GE(left[0], 4400) << "steady while the other regions tick";
}

TEST(HapticEndToEnd, OlderControllerDropsCannotSeePacketsAndShowsTheFault) {
  // A controller with firmware 2.0.0 (bits 3..7 of byte 2 must be 0) drops every packet that
  // carries cannot-see bits as corrupt: its watchdog shows the fault pattern (safe), and it obeys
  // again as soon as the packets carry none.
  const fs::path dir = temp_dir("haptic_cannot_see_old");
  Emulator emu(dir, {"--firmware-version", "2.0.0"});
  LibSerialPort port(emu.port_name(), 38400, steady_clock_ms);
  HapticSender sender(port, steady_clock_ms);
  stream(sender, haptic::kMotorLeft, 300ms);
  stream_blind(sender, 0, haptic::kMotorCentre, 800ms);
  stream(sender, haptic::kMotorRight, 300ms);
  sender.send(0, haptic::Pattern::kOff);
  std::this_thread::sleep_for(100ms);
  emu.stop();
  const std::vector<Line> lines = emu.lines();
  fs::remove_all(dir);
  std::string log;
  for (const Line& l : lines) log += l.text + "\n";
  std::string order;
  for (const Line& l : lines) {
    if (l.kind != "out") continue;
    if (order.empty() || order.back() != static_cast<char>('0' + l.mode)) {
      order += static_cast<char>('0' + l.mode);
    }
  }
  // Normal (left), watchdog fault while the cannot-see packets are dropped, normal (right), off.
  EXPECT_NE(order.find(fmt_order({0, 3, 0, 6})), std::string::npos) << order << "\n" << log;
  ASSERT_FALSE(lines.empty());
  const std::string& stats = lines.back().text;
  const auto corrupt = stats.find("corrupt=");
  ASSERT_NE(corrupt, std::string::npos) << stats;
  EXPECT_GE(std::stol(stats.substr(corrupt + 8)), 15) << stats;
}

TEST(HapticEndToEnd, PortGoneGivesOneLineErrorAndSafeState) {
  const fs::path dir = temp_dir("haptic_gone");
  auto emu = std::make_unique<Emulator>(dir);
  LibSerialPort port(emu->port_name(), 38400, steady_clock_ms);
  HapticSender sender(port, steady_clock_ms);
  sender.send(haptic::kMotorLeft);
  EXPECT_TRUE(sender.ok());
  emu.reset();  // the controller is gone (cable pulled)
  for (int k = 0; k < 5; ++k) sender.send(haptic::kMotorLeft);
  EXPECT_FALSE(sender.ok());
  EXPECT_FALSE(port.is_open());
  const std::string e = port.error();
  EXPECT_NE(e.find("haptic: serial port"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "error must be one line";
  EXPECT_EQ(sender.failed(), 5);
  fs::remove_all(dir);
}

/// Drives a link like the run loop does (a frame every 40 ms) for `duration`; returns the longest
/// time one send() took.
double drive(HapticLink& link, std::chrono::milliseconds duration) {
  double longest = 0.0;
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    const double t0 = steady_clock_ms();
    link.send({true, false, false});
    longest = std::max(longest, steady_clock_ms() - t0);
    std::this_thread::sleep_for(40ms);
  }
  return longest;
}

int count_kind(const std::vector<Line>& lines, const std::string& kind) {
  int n = 0;
  for (const Line& l : lines) n += l.kind == kind ? 1 : 0;
  return n;
}

TEST(HapticProtocolV2, HostReadsTheBuildAndCountersAtStart) {
  const fs::path dir = temp_dir("haptic_v2");
  Emulator emu(dir, {"--build-id", "1234abcd"});
  std::vector<std::string> said;
  auto link = make_haptic_link(emu.port_name(), steady_clock_ms, 38400,
                               [&said](const std::string& l) { said.push_back(l); });
  EXPECT_EQ(link->controller_info(), HapticLink::ControllerInfo::kPending);
  const double longest = drive(*link, 600ms);
  ASSERT_EQ(link->controller_info(), HapticLink::ControllerInfo::kReported);
  const auto status = link->controller_status();
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(status->protocol, 2);
  EXPECT_EQ(status->build.build_id, 0x1234abcdu);
  EXPECT_EQ(status->build.board, haptic::Board::kEmulator);
  EXPECT_EQ(haptic::compare_versions(status->build.version, haptic::kFirmwareVersion), 0);
  EXPECT_GE(status->packets_ok, 1u) << "the counters come from the controller";
  EXPECT_EQ(status->packets_corrupt, 0u);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].rfind("haptic: controller firmware 2.1.0 build 1234abcd (emulator)", 0), 0u)
      << said[0];
  EXPECT_EQ(said[0].find('\n'), std::string::npos);
  EXPECT_LT(longest, 100.0) << "reading the status must never hold the run loop";
  emu.stop();
  const std::vector<Line> lines = emu.lines();
  fs::remove_all(dir);
  std::string log;
  for (const Line& l : lines) log += l.text + "\n";
  EXPECT_EQ(count_kind(lines, "request"), 1) << "answered at once: no second request\n" << log;
  EXPECT_EQ(count_kind(lines, "report"), 1) << log;
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.back().text.find("corrupt=0 "), std::string::npos) << lines.back().text;
  bool left_applied = false;
  for (const Line& l : lines) left_applied |= l.kind == "out" && l.motors == 1 && l.mode == 0;
  EXPECT_TRUE(left_applied);
}

TEST(HapticProtocolV2, AReportSentAtTheControllersStartIsTakenWithoutAsking) {
  const fs::path dir = temp_dir("haptic_v2_start");
  Emulator emu(dir, {"--start-report", "--board", "sam3x"});
  std::this_thread::sleep_for(50ms);  // the report is waiting when the host opens the port
  std::vector<std::string> said;
  auto link = make_haptic_link(emu.port_name(), steady_clock_ms, 38400,
                               [&said](const std::string& l) { said.push_back(l); });
  drive(*link, 200ms);
  EXPECT_EQ(link->controller_info(), HapticLink::ControllerInfo::kReported);
  emu.stop();
  const std::vector<Line> lines = emu.lines();
  fs::remove_all(dir);
  EXPECT_EQ(count_kind(lines, "request"), 0);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_NE(said[0].find("(sam3x8e)"), std::string::npos) << said[0];
}

TEST(HapticProtocolV2, OlderFirmwareGivesAOneLineWarning) {
  const fs::path dir = temp_dir("haptic_v2_old");
  Emulator emu(dir, {"--firmware-version", "1.9.0", "--board", "avr"});
  std::vector<std::string> said;
  auto link = make_haptic_link(emu.port_name(), steady_clock_ms, 38400,
                               [&said](const std::string& l) { said.push_back(l); });
  drive(*link, 400ms);
  emu.stop();
  fs::remove_all(dir);
  ASSERT_EQ(said.size(), 2u);
  EXPECT_NE(said[0].find("firmware 1.9.0"), std::string::npos) << said[0];
  EXPECT_NE(said[0].find("(atmega32u4)"), std::string::npos) << said[0];
  EXPECT_EQ(said[1],
            "haptic: warning: the controller runs firmware 1.9.0, older than the shipped 2.1.0: "
            "update it with `glasses flash haptic`");
}

TEST(HapticProtocolV2, Version1ControllerStillObeysAndTheHostSaysItCannotReadTheBuild) {
  const fs::path dir = temp_dir("haptic_v1");
  Emulator emu(dir, {"--protocol", "1"});
  std::vector<std::string> said;
  auto link = make_haptic_link(emu.port_name(), steady_clock_ms, 38400,
                               [&said](const std::string& l) { said.push_back(l); });
  const double longest = drive(*link, 1300ms);
  EXPECT_EQ(link->controller_info(), HapticLink::ControllerInfo::kNoReply);
  EXPECT_FALSE(link->controller_status().has_value());
  EXPECT_LT(longest, 100.0);
  emu.stop();
  const std::vector<Line> lines = emu.lines();
  fs::remove_all(dir);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_EQ(said[0].rfind("haptic: the controller does not report its build", 0), 0u) << said[0];
  EXPECT_EQ(count_kind(lines, "report"), 0);
  ASSERT_FALSE(lines.empty());
  // The three requests are dropped as corrupt frames; every motor packet was obeyed.
  EXPECT_NE(lines.back().text.find("corrupt=3 "), std::string::npos) << lines.back().text;
  int watchdog = 0;
  bool left_applied = false;
  for (const Line& l : lines) {
    watchdog += l.kind == "out" && l.mode == 3 && l.t > 400 ? 1 : 0;
    left_applied |= l.kind == "out" && l.motors == 1 && l.mode == 0;
  }
  EXPECT_TRUE(left_applied);
  EXPECT_EQ(watchdog, 0) << "the requests never disturbed the motors";
}

TEST(HapticProtocolV2, BlockingQueryForCommandsTimesOut) {
  const fs::path dir = temp_dir("haptic_v2_query");
  {
    Emulator emu(dir, {"--build-id", "00c0ffee"});
    LibSerialPort port(emu.port_name(), 38400, steady_clock_ms);
    const auto r = query_controller_status(port, steady_clock_ms, 2000.0);
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->build.build_id, 0x00c0ffeeu);
  }
  {
    Emulator emu(dir, {"--protocol", "1"});
    LibSerialPort port(emu.port_name(), 38400, steady_clock_ms);
    const double t0 = steady_clock_ms();
    EXPECT_FALSE(query_controller_status(port, steady_clock_ms, 500.0).has_value());
    const double took = steady_clock_ms() - t0;
    EXPECT_GE(took, 500.0);
    EXPECT_LT(took, 1500.0);
  }
  fs::remove_all(dir);
}

TEST(HapticEndToEnd, MissingPortThrowsOneLine) {
  try {
    LibSerialPort port("/dev/ttyDOES_NOT_EXIST", 38400, steady_clock_ms);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ttyDOES_NOT_EXIST"), std::string::npos);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace glasses::feedback

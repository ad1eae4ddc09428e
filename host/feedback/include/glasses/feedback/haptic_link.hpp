// SPDX-License-Identifier: Apache-2.0
// Host side of the haptic serial link (protocol: hw/haptic/core, docs/feedback.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "glasses/haptic/controller.hpp"
#include "glasses/haptic/protocol.hpp"

struct sp_port;  // libserialport

namespace glasses::feedback {

/// Milliseconds from any fixed origin; injectable for tests.
using ClockMs = std::function<double()>;
double steady_clock_ms();

/// A byte sink to the controller (libserialport, emulator or fake).
class SerialPort {
 public:
  virtual ~SerialPort() = default;
  /// Writes all bytes; false (and error() set) when the port failed.
  virtual bool write(const std::uint8_t* data, std::size_t len) = 0;
  [[nodiscard]] virtual std::string error() const = 0;
};

/// A serial port through libserialport, 8N1, no flow control. The constructor throws
/// glasses::Error (one line) when the port cannot be opened. When a write fails (cable pulled)
/// the port is closed, error() says why (printed once on stderr), and every later write first
/// tries to reopen it, at most once per second; meanwhile the controller's watchdog shows the
/// fault pattern.
class LibSerialPort final : public SerialPort {
 public:
  LibSerialPort(std::string name, int baud, ClockMs clock);
  ~LibSerialPort() override;
  LibSerialPort(const LibSerialPort&) = delete;
  LibSerialPort& operator=(const LibSerialPort&) = delete;

  bool write(const std::uint8_t* data, std::size_t len) override;
  [[nodiscard]] std::string error() const override { return error_; }
  [[nodiscard]] bool is_open() const { return port_ != nullptr; }

 private:
  bool open_port(std::string& why);
  void close_port();

  std::string name_;
  int baud_;
  ClockMs clock_;
  ::sp_port* port_ = nullptr;
  std::string error_;
  double last_attempt_ms_ = 0.0;
};

/// Builds and sends packets: one per send() (every frame) and, from tick(), a repeat of the last
/// state when nothing was sent for keepalive_ms. Call tick() from the main loop, never from a
/// separate thread, so that a hung pipeline lets the controller's watchdog fire.
class HapticSender {
 public:
  HapticSender(SerialPort& port, ClockMs clock, double keepalive_ms = 100.0);
  void send(std::uint8_t motors, haptic::Pattern pattern = haptic::Pattern::kNormal);
  void tick();
  [[nodiscard]] int sent() const { return sent_; }
  [[nodiscard]] int failed() const { return failed_; }
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  void transmit();

  SerialPort& port_;
  ClockMs clock_;
  double keepalive_ms_;
  haptic::Command cmd_;
  std::uint8_t next_seq_ = 0;
  double last_send_ms_ = 0.0;
  bool sent_any_ = false;
  bool ok_ = true;
  int sent_ = 0;
  int failed_ = 0;
};

class HapticLink {
 public:
  virtual ~HapticLink() = default;
  /// Sends the motor state now (call once per frame).
  virtual void send(const std::array<bool, 3>& motors,
                    haptic::Pattern pattern = haptic::Pattern::kNormal) = 0;
  /// Repeats the last state if nothing was sent for 100 ms (call from the main loop).
  virtual void tick() = 0;
  [[nodiscard]] virtual bool ok() const = 0;
  [[nodiscard]] virtual std::string error() const = 0;
  /// The in-process controller for "emulator" (its update(now) gives the motor outputs), else null.
  virtual haptic::Controller* emulator() { return nullptr; }
};

/// "PORT" (e.g. /dev/ttyACM0, through libserialport), "emulator" (the firmware core in-process,
/// driven by `clock`), "none". Throws glasses::Error (one line) when PORT cannot be opened.
std::unique_ptr<HapticLink> make_haptic_link(std::string_view spec, ClockMs clock = steady_clock_ms,
                                             int baud = 38400);

}  // namespace glasses::feedback

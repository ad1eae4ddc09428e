// SPDX-License-Identifier: Apache-2.0
// Host side of the haptic serial link (protocol: hw/haptic/core, docs/feedback.md).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "glasses/haptic/controller.hpp"
#include "glasses/haptic/protocol.hpp"

struct sp_port;  // libserialport

namespace glasses::feedback {

/// Milliseconds from any fixed origin; injectable for tests.
using ClockMs = std::function<double()>;
double steady_clock_ms();

/// A byte sink to the controller (libserialport, emulator or fake), and the controller's replies.
class SerialPort {
 public:
  virtual ~SerialPort() = default;
  /// Writes all bytes; false (and error() set) when the port failed.
  virtual bool write(const std::uint8_t* data, std::size_t len) = 0;
  /// Copies what the controller sent and nobody read yet into `data` (at most `cap` bytes)
  /// without waiting; 0 when nothing came (or the port cannot read). Write failures stay the
  /// only way a port reports that it is gone.
  virtual std::size_t read_available(std::uint8_t* data, std::size_t cap) {
    (void)data;
    (void)cap;
    return 0;
  }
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
  std::size_t read_available(std::uint8_t* data, std::size_t cap) override;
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

/// Splits the controller's byte stream at 0x00 delimiters and keeps the last valid status report
/// (protocol version 2). Fixed buffer, no allocation.
class StatusReceiver {
 public:
  /// Feeds bytes; true when at least one valid report completed among them.
  bool push(const std::uint8_t* data, std::size_t len);
  [[nodiscard]] const std::optional<haptic::StatusReport>& report() const { return report_; }
  /// Non-empty frames that were not a valid report (noise, a bad CRC, a longer future frame).
  [[nodiscard]] int dropped() const { return dropped_; }

 private:
  std::array<std::uint8_t, 2 * haptic::kReportWireSize> buf_{};
  std::size_t len_ = 0;
  bool overflow_ = false;
  std::optional<haptic::StatusReport> report_;
  int dropped_ = 0;
};

const char* board_name(haptic::Board board);
const char* reset_cause_name(haptic::ResetCause cause);
std::string version_string(const haptic::FirmwareVersion& version);
/// One line: "firmware 2.0.0 build e55b28a7 (atmega32u4), last reset: power-on, up 1.2 s,
/// packets 30 ok, 0 corrupt (0 CRC), 0 sequence gaps, 0 link watchdog faults, 0 watchdog resets".
std::string describe_status(const haptic::StatusReport& report);
/// Empty when `report` is as new as the shipped firmware (haptic::kFirmwareVersion), else the
/// one-line warning.
std::string firmware_age_warning(const haptic::StatusReport& report);

/// Asks the controller on `port` for its status report (a request every 200 ms) and waits for it
/// up to `timeout_ms` (blocking: for commands such as `glasses flash haptic`, not for the aid).
std::optional<haptic::StatusReport> query_controller_status(SerialPort& port, ClockMs clock,
                                                            double timeout_ms);

/// Builds and sends packets: one per send() (every frame) and, from tick(), a repeat of the last
/// state when nothing was sent for keepalive_ms. Call tick() from the main loop, never from a
/// separate thread, so that a hung pipeline lets the controller's watchdog fire.
class HapticSender {
 public:
  HapticSender(SerialPort& port, ClockMs clock, double keepalive_ms = 100.0);
  /// `cannot_see`: the regions whose ground cannot be seen (bits as `motors`; byte 2's bits 3..5
  /// on the wire, firmware 2.1.0), sent without the regions whose motor is on.
  void send(std::uint8_t motors, haptic::Pattern pattern = haptic::Pattern::kNormal,
            std::uint8_t cannot_see = 0);
  void tick();
  /// Sends a status request (protocol version 2; a version 1 controller drops it, counted).
  bool request_status();
  /// Reads what the controller sent, without waiting; true when a new status report came.
  bool poll_status();
  [[nodiscard]] const std::optional<haptic::StatusReport>& status() const {
    return status_rx_.report();
  }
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
  std::uint8_t next_request_seq_ = 0;
  StatusReceiver status_rx_;
  double last_send_ms_ = 0.0;
  bool sent_any_ = false;
  bool ok_ = true;
  int sent_ = 0;
  int failed_ = 0;
};

class HapticLink {
 public:
  virtual ~HapticLink() = default;
  /// Sends the motor state now (call once per frame); `cannot_see`: the regions that show the
  /// cannot-see pattern (Decision::cannot_see; a region whose motor is on shows the motor).
  virtual void send(const std::array<bool, 3>& motors,
                    haptic::Pattern pattern = haptic::Pattern::kNormal,
                    const std::array<bool, 3>& cannot_see = {}) = 0;
  /// Repeats the last state if nothing was sent for 100 ms (call from the main loop).
  virtual void tick() = 0;
  [[nodiscard]] virtual bool ok() const = 0;
  [[nodiscard]] virtual std::string error() const = 0;
  /// The in-process controller for "emulator" (its update(now) gives the motor outputs), else null.
  virtual haptic::Controller* emulator() { return nullptr; }

  /// The controller's build and counters as read at start (protocol version 2).
  enum class ControllerInfo {
    kNotApplicable,  ///< "emulator" and "none": there is no controller to ask
    kPending,        ///< asked, waiting (at most kStatusTimeoutMs after the link was made)
    kReported,       ///< controller_status() holds the report
    kNoReply,        ///< no report in time: a version 1 controller, or its TX line is not wired
  };
  [[nodiscard]] virtual ControllerInfo controller_info() const {
    return ControllerInfo::kNotApplicable;
  }
  [[nodiscard]] virtual std::optional<haptic::StatusReport> controller_status() const {
    return std::nullopt;
  }
};

/// How long the serial link waits for the controller's report after it was made: requests at 0,
/// 300 and 600 ms, read from send()/tick() without ever waiting.
inline constexpr double kStatusTimeoutMs = 1000.0;

/// Receives the link's one-line messages about the controller: its build and counters, a
/// warning when its firmware is older than the shipped one, that it cannot report its build, that
/// it restarted. The default (empty) prints them on stderr.
using StatusListener = std::function<void(const std::string& line)>;

/// "PORT" (e.g. /dev/ttyACM0, through libserialport), "emulator" (the firmware core in-process,
/// driven by `clock`), "none". Throws glasses::Error (one line) when PORT cannot be opened. On a
/// PORT the link reads the controller's build at start (see ControllerInfo) and tells `listener`.
std::unique_ptr<HapticLink> make_haptic_link(std::string_view spec, ClockMs clock = steady_clock_ms,
                                             int baud = 38400, StatusListener listener = {});

}  // namespace glasses::feedback

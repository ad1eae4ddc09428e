// SPDX-License-Identifier: Apache-2.0
#include "glasses/feedback/haptic_link.hpp"

#include <fmt/format.h>
#include <libserialport.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "glasses/haptic/cobs.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::feedback {

double steady_clock_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// ---------------------------------------------------------------- libserialport

namespace {

std::string sp_message() {
  char* m = sp_last_error_message();
  std::string s = m != nullptr ? m : "unknown error";
  sp_free_error_message(m);
  return s;
}

constexpr double kReopenIntervalMs = 1000.0;
constexpr unsigned kWriteTimeoutMs = 50;

}  // namespace

LibSerialPort::LibSerialPort(std::string name, int baud, ClockMs clock)
    : name_(std::move(name)), baud_(baud), clock_(std::move(clock)) {
  std::string why;
  if (!open_port(why)) throw Error(why);
  last_attempt_ms_ = clock_();
}

LibSerialPort::~LibSerialPort() {
  close_port();
}

bool LibSerialPort::open_port(std::string& why) {
  sp_port* p = nullptr;
  if (sp_get_port_by_name(name_.c_str(), &p) != SP_OK) {
    why = fmt::format("haptic: no serial port {}", name_);
    return false;
  }
  if (sp_open(p, SP_MODE_READ_WRITE) != SP_OK) {
    why = fmt::format("haptic: cannot open serial port {}: {}", name_, sp_message());
    sp_free_port(p);
    return false;
  }
  if (sp_set_baudrate(p, baud_) != SP_OK || sp_set_bits(p, 8) != SP_OK ||
      sp_set_parity(p, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(p, 1) != SP_OK ||
      sp_set_flowcontrol(p, SP_FLOWCONTROL_NONE) != SP_OK) {
    why = fmt::format("haptic: cannot configure serial port {} for {} 8N1: {}", name_, baud_,
                      sp_message());
    sp_close(p);
    sp_free_port(p);
    return false;
  }
  port_ = p;
  return true;
}

void LibSerialPort::close_port() {
  if (port_ == nullptr) return;
  sp_close(port_);
  sp_free_port(port_);
  port_ = nullptr;
}

bool LibSerialPort::write(const std::uint8_t* data, std::size_t len) {
  if (port_ == nullptr) {
    const double now = clock_();
    if (now - last_attempt_ms_ < kReopenIntervalMs) return false;
    last_attempt_ms_ = now;
    std::string why;
    if (!open_port(why)) return false;  // still gone: keep the first error
    std::fprintf(stderr, "haptic: serial port %s is back\n", name_.c_str());
    error_.clear();
  }
  const sp_return n = sp_blocking_write(port_, data, len, kWriteTimeoutMs);
  if (n == static_cast<int>(len)) return true;
  error_ = n < 0 ? fmt::format("haptic: serial port {} lost: {}", name_, sp_message())
                 : fmt::format("haptic: serial port {} stalled ({} of {} bytes written)", name_,
                               static_cast<int>(n), len);
  std::fprintf(stderr, "%s\n", error_.c_str());
  close_port();
  last_attempt_ms_ = clock_();
  return false;
}

std::size_t LibSerialPort::read_available(std::uint8_t* data, std::size_t cap) {
  if (port_ == nullptr || cap == 0) return 0;
  const sp_return n = sp_nonblocking_read(port_, data, cap);
  return n > 0 ? static_cast<std::size_t>(n) : 0;  // a lost port shows at the next write
}

// ---------------------------------------------------------------- status reports

bool StatusReceiver::push(const std::uint8_t* data, std::size_t len) {
  bool got = false;
  for (std::size_t i = 0; i < len; ++i) {
    const std::uint8_t byte = data[i];
    if (byte != 0) {
      if (len_ < buf_.size()) {
        buf_[len_++] = byte;
      } else {
        overflow_ = true;
      }
      continue;
    }
    const std::size_t frame_len = len_;
    const bool overflow = overflow_;
    len_ = 0;
    overflow_ = false;
    if (frame_len == 0 && !overflow) continue;
    std::array<std::uint8_t, 2 * haptic::kReportWireSize> payload{};
    const std::size_t n =
        overflow ? 0 : haptic::cobs_decode(buf_.data(), frame_len, payload.data(), payload.size());
    haptic::StatusReport r;
    if (n > 0 && haptic::parse_report(payload.data(), n, r) == haptic::DecodeStatus::kOk) {
      report_ = r;
      got = true;
    } else {
      ++dropped_;
    }
  }
  return got;
}

const char* board_name(haptic::Board board) {
  switch (board) {
    case haptic::Board::kAtmega32u4:
      return "atmega32u4";
    case haptic::Board::kSam3x8e:
      return "sam3x8e";
    case haptic::Board::kEmulator:
      return "emulator";
    case haptic::Board::kUnknown:
      break;
  }
  return "unknown board";
}

const char* reset_cause_name(haptic::ResetCause cause) {
  switch (cause) {
    case haptic::ResetCause::kPowerOn:
      return "power-on";
    case haptic::ResetCause::kExternal:
      return "reset pin";
    case haptic::ResetCause::kBrownOut:
      return "brown-out";
    case haptic::ResetCause::kWatchdog:
      return "hardware watchdog";
    case haptic::ResetCause::kSoftware:
      return "software";
    case haptic::ResetCause::kUnknown:
      break;
  }
  return "unknown";
}

std::string version_string(const haptic::FirmwareVersion& v) {
  return fmt::format("{}.{}.{}", v.major, v.minor, v.patch);
}

std::string describe_status(const haptic::StatusReport& r) {
  return fmt::format(
      "firmware {} build {:08x} ({}), protocol {}, last reset: {}, up {:.1f} s, packets {} ok, "
      "{} corrupt ({} CRC), {} sequence gaps, {} link watchdog faults, {} watchdog resets",
      version_string(r.build.version), r.build.build_id, board_name(r.build.board), r.protocol,
      reset_cause_name(r.reset_cause), r.uptime_ms / 1000.0, r.packets_ok, r.packets_corrupt,
      r.crc_errors, r.seq_gaps, r.watchdog_faults, r.watchdog_resets);
}

std::string firmware_age_warning(const haptic::StatusReport& r) {
  if (haptic::compare_versions(r.build.version, haptic::kFirmwareVersion) >= 0) return {};
  return fmt::format(
      "haptic: warning: the controller runs firmware {}, older than the shipped {}: update it "
      "with `glasses flash haptic`",
      version_string(r.build.version), version_string(haptic::kFirmwareVersion));
}

std::optional<haptic::StatusReport> query_controller_status(SerialPort& port, ClockMs clock,
                                                            double timeout_ms) {
  constexpr double kRepeatMs = 200.0;
  StatusReceiver rx;
  std::uint8_t seq = 0;
  const double start = clock();
  double last_request = start - kRepeatMs;
  std::array<std::uint8_t, 256> buf{};
  for (;;) {
    const double now = clock();
    if (now - start >= timeout_ms) return std::nullopt;
    if (now - last_request >= kRepeatMs) {
      std::uint8_t frame[haptic::kWireSize];
      const std::size_t len = haptic::encode_request(seq++, frame);
      const std::uint8_t delimiter = 0;  // ends whatever partial frame the controller holds
      port.write(&delimiter, 1);
      port.write(frame, len);
      last_request = now;
    }
    const std::size_t n = port.read_available(buf.data(), buf.size());
    if (n > 0 && rx.push(buf.data(), n)) return rx.report();
    if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// ---------------------------------------------------------------- sender

HapticSender::HapticSender(SerialPort& port, ClockMs clock, double keepalive_ms)
    : port_(port), clock_(std::move(clock)), keepalive_ms_(keepalive_ms) {}

void HapticSender::send(std::uint8_t motors, haptic::Pattern pattern, std::uint8_t cannot_see) {
  cmd_.motors = static_cast<std::uint8_t>(motors & haptic::kMotorMask);
  cmd_.pattern = pattern;
  cmd_.cannot_see = static_cast<std::uint8_t>(cannot_see & ~motors & haptic::kMotorMask);
  transmit();
}

void HapticSender::tick() {
  if (!sent_any_ || clock_() - last_send_ms_ >= keepalive_ms_) transmit();
}

bool HapticSender::request_status() {
  std::uint8_t frame[haptic::kWireSize];
  const std::size_t n = haptic::encode_request(next_request_seq_++, frame);
  return port_.write(frame, n);
}

bool HapticSender::poll_status() {
  std::array<std::uint8_t, 128> buf{};
  bool got = false;
  for (int i = 0; i < 4; ++i) {  // bounded: a babbling line cannot hold the main loop
    const std::size_t n = port_.read_available(buf.data(), buf.size());
    if (n == 0) break;
    got |= status_rx_.push(buf.data(), n);
  }
  return got;
}

void HapticSender::transmit() {
  cmd_.seq = next_seq_++;
  std::uint8_t wire[haptic::kWireSize + 1];
  std::uint8_t frame[haptic::kWireSize];
  const std::size_t n = haptic::encode_packet(cmd_, frame);
  // After a start or a failure, a leading 0x00 ends whatever partial frame the controller holds.
  std::size_t len = 0;
  if (!ok_ || !sent_any_) wire[len++] = 0;
  for (std::size_t i = 0; i < n; ++i) wire[len++] = frame[i];
  last_send_ms_ = clock_();
  sent_any_ = true;
  ok_ = port_.write(wire, len);
  if (ok_) {
    ++sent_;
  } else {
    ++failed_;
  }
}

// ---------------------------------------------------------------- links

namespace {

/// The firmware core in-process: every byte goes straight to a Controller.
class EmulatorPort final : public SerialPort {
 public:
  explicit EmulatorPort(ClockMs clock)
      : clock_(std::move(clock)), controller_(static_cast<std::uint32_t>(clock_())) {}
  bool write(const std::uint8_t* data, std::size_t len) override {
    const auto now = static_cast<std::uint32_t>(clock_());
    for (std::size_t i = 0; i < len; ++i) controller_.on_byte(data[i], now);
    return true;
  }
  [[nodiscard]] std::string error() const override { return {}; }
  haptic::Controller& controller() { return controller_; }

 private:
  ClockMs clock_;
  haptic::Controller controller_;
};

/// On a serial port: asks for the controller's report with the first packets and reads it from
/// send()/tick() (never waiting); tells the listener what came, or that nothing did.
class StatusWatch {
 public:
  StatusWatch(ClockMs clock, StatusListener listener)
      : clock_(std::move(clock)), listener_(std::move(listener)), start_ms_(clock_()) {}

  void step(HapticSender& sender) {
    if (sender.poll_status()) on_report(*sender.status());
    if (state_ != HapticLink::ControllerInfo::kPending) return;
    const double elapsed = clock_() - start_ms_;
    if (elapsed >= kStatusTimeoutMs) {
      state_ = HapticLink::ControllerInfo::kNoReply;
      tell(fmt::format(
          "haptic: the controller does not report its build (no reply in {:.0f} ms: firmware "
          "of protocol version 1, or its TX line is not connected); motor commands still work",
          kStatusTimeoutMs));
      return;
    }
    if (requests_ < 3 && elapsed >= requests_ * 300.0) {
      sender.request_status();
      ++requests_;
    }
  }

  [[nodiscard]] HapticLink::ControllerInfo state() const { return state_; }
  [[nodiscard]] const std::optional<haptic::StatusReport>& last() const { return last_; }

 private:
  void on_report(const haptic::StatusReport& r) {
    const bool restarted = last_.has_value() && r.uptime_ms < last_->uptime_ms;
    const bool first = !last_.has_value();
    last_ = r;
    state_ = HapticLink::ControllerInfo::kReported;
    if (first) {
      tell("haptic: controller " + describe_status(r));
      const std::string warning = firmware_age_warning(r);
      if (!warning.empty()) tell(warning);
    } else if (restarted) {
      tell("haptic: the controller restarted: " + describe_status(r));
    }
  }

  void tell(const std::string& line) {
    if (listener_) {
      listener_(line);
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
  }

  ClockMs clock_;
  StatusListener listener_;
  double start_ms_;
  int requests_ = 0;
  HapticLink::ControllerInfo state_ = HapticLink::ControllerInfo::kPending;
  std::optional<haptic::StatusReport> last_;
};

class SenderLink final : public HapticLink {
 public:
  SenderLink(std::unique_ptr<SerialPort> port, ClockMs clock, haptic::Controller* emulator,
             std::optional<StatusListener> status_listener = std::nullopt)
      : port_(std::move(port)), sender_(*port_, clock), emulator_(emulator) {
    if (status_listener) watch_.emplace(std::move(clock), std::move(*status_listener));
  }
  void send(const std::array<bool, 3>& motors, haptic::Pattern pattern,
            const std::array<bool, 3>& cannot_see) override {
    const auto bits = [](const std::array<bool, 3>& b) {
      return static_cast<std::uint8_t>((b[0] ? 1 : 0) | (b[1] ? 2 : 0) | (b[2] ? 4 : 0));
    };
    sender_.send(bits(motors), pattern, bits(cannot_see));
    if (watch_) watch_->step(sender_);
  }
  void tick() override {
    sender_.tick();
    if (watch_) watch_->step(sender_);
  }
  [[nodiscard]] ControllerInfo controller_info() const override {
    return watch_ ? watch_->state() : ControllerInfo::kNotApplicable;
  }
  [[nodiscard]] std::optional<haptic::StatusReport> controller_status() const override {
    return watch_ ? watch_->last() : std::nullopt;
  }
  [[nodiscard]] bool ok() const override { return sender_.ok(); }
  [[nodiscard]] std::string error() const override { return port_->error(); }
  haptic::Controller* emulator() override { return emulator_; }

 private:
  std::unique_ptr<SerialPort> port_;
  HapticSender sender_;
  haptic::Controller* emulator_;
  std::optional<StatusWatch> watch_;
};

class NullLink final : public HapticLink {
 public:
  void send(const std::array<bool, 3>&, haptic::Pattern, const std::array<bool, 3>&) override {}
  void tick() override {}
  [[nodiscard]] bool ok() const override { return true; }
  [[nodiscard]] std::string error() const override { return {}; }
};

}  // namespace

std::unique_ptr<HapticLink> make_haptic_link(std::string_view spec, ClockMs clock, int baud,
                                             StatusListener listener) {
  if (spec == "none") return std::make_unique<NullLink>();
  if (spec == "emulator") {
    auto port = std::make_unique<EmulatorPort>(clock);
    haptic::Controller* c = &port->controller();
    return std::make_unique<SenderLink>(std::move(port), std::move(clock), c);
  }
  if (spec.empty()) throw Error("haptic: empty link spec (PORT | emulator | none)");
  auto port = std::make_unique<LibSerialPort>(std::string(spec), baud, clock);
  return std::make_unique<SenderLink>(std::move(port), std::move(clock), nullptr,
                                      std::move(listener));
}

}  // namespace glasses::feedback

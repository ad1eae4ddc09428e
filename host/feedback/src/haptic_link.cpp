// SPDX-License-Identifier: Apache-2.0
#include "glasses/feedback/haptic_link.hpp"

#include <fmt/format.h>
#include <libserialport.h>

#include <chrono>
#include <cstdio>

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

// ---------------------------------------------------------------- sender

HapticSender::HapticSender(SerialPort& port, ClockMs clock, double keepalive_ms)
    : port_(port), clock_(std::move(clock)), keepalive_ms_(keepalive_ms) {}

void HapticSender::send(std::uint8_t motors, haptic::Pattern pattern) {
  cmd_.motors = static_cast<std::uint8_t>(motors & haptic::kMotorMask);
  cmd_.pattern = pattern;
  transmit();
}

void HapticSender::tick() {
  if (!sent_any_ || clock_() - last_send_ms_ >= keepalive_ms_) transmit();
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

class SenderLink final : public HapticLink {
 public:
  SenderLink(std::unique_ptr<SerialPort> port, ClockMs clock, haptic::Controller* emulator)
      : port_(std::move(port)), sender_(*port_, std::move(clock)), emulator_(emulator) {}
  void send(const std::array<bool, 3>& motors, haptic::Pattern pattern) override {
    sender_.send(
        static_cast<std::uint8_t>((motors[0] ? 1 : 0) | (motors[1] ? 2 : 0) | (motors[2] ? 4 : 0)),
        pattern);
  }
  void tick() override { sender_.tick(); }
  [[nodiscard]] bool ok() const override { return sender_.ok(); }
  [[nodiscard]] std::string error() const override { return port_->error(); }
  haptic::Controller* emulator() override { return emulator_; }

 private:
  std::unique_ptr<SerialPort> port_;
  HapticSender sender_;
  haptic::Controller* emulator_;
};

class NullLink final : public HapticLink {
 public:
  void send(const std::array<bool, 3>&, haptic::Pattern) override {}
  void tick() override {}
  [[nodiscard]] bool ok() const override { return true; }
  [[nodiscard]] std::string error() const override { return {}; }
};

}  // namespace

std::unique_ptr<HapticLink> make_haptic_link(std::string_view spec, ClockMs clock, int baud) {
  if (spec == "none") return std::make_unique<NullLink>();
  if (spec == "emulator") {
    auto port = std::make_unique<EmulatorPort>(clock);
    haptic::Controller* c = &port->controller();
    return std::make_unique<SenderLink>(std::move(port), std::move(clock), c);
  }
  if (spec.empty()) throw Error("haptic: empty link spec (PORT | emulator | none)");
  auto port = std::make_unique<LibSerialPort>(std::string(spec), baud, clock);
  return std::make_unique<SenderLink>(std::move(port), std::move(clock), nullptr);
}

}  // namespace glasses::feedback

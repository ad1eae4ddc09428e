// SPDX-License-Identifier: Apache-2.0
// haptic_emulator: the firmware's portable core on the host. Its "board" is a pseudo-terminal:
// it opens a pty pair, prints "pty <slave path>" on stdout, feeds every byte that arrives on the
// master side to glasses::haptic::Controller with a millisecond clock, and records the motor
// outputs with timestamps:
//   rx <t_ms> motors=<bits> mode=<n> cannot_see=<bits>   every valid packet
//   out <t_ms> motors=<bits> mode=<n> <name>      every change of the motor outputs or mode
//                                                 (name: normal, fault, test, watchdog,
//                                                 lost_camera, waiting, off)
//   start <steady_ms>                             first line: the steady clock (CLOCK_MONOTONIC,
//                                                 milliseconds, 3 decimals) at t_ms = 0, so that
//                                                 other processes can relate their times to it
//   request <t_ms>                                every valid status request (protocol version 2)
//   report <t_ms> bytes=<n>                       every status report written back to the host
//   baud <t_ms> <rate>                            the line's speed changed (e.g. the 1200-baud
//                                                 open and close that erases an Arduino Due)
//   stats ok=<n> corrupt=<n> gaps=<n> faults=<n> crc=<n> requests=<n>   at exit
// It sends a status report per request and, with --start-report, one after its start as the
// firmware does (a host that opens the port later would not see that one on real hardware). With
// --protocol 1 it behaves like a version 1 controller: it never writes, and counts status requests
// as corrupt frames. --firmware-version X.Y.Z and --build-id HEX set what it reports (defaults: the
// tree's kFirmwareVersion, build id 0), --board avr|sam3x|emulator the board it reports. A firmware
// version older than 2.1.0 also behaves like that firmware for motor commands: a packet with byte
// 2's "cannot see" bits (3..5) set is dropped as a corrupt frame, as 2.0.0 did (bits 3..7 must
// be 0).
// It stops when stdin reaches end of file, on SIGTERM/SIGINT, or after --duration-ms.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "glasses/haptic/cobs.hpp"
#include "glasses/haptic/controller.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) {
  g_stop = 1;
}

const char* mode_name(glasses::haptic::Mode mode) {
  switch (mode) {
    case glasses::haptic::Mode::kNormal:
      return "normal";
    case glasses::haptic::Mode::kCommandedFault:
      return "fault";
    case glasses::haptic::Mode::kTest:
      return "test";
    case glasses::haptic::Mode::kWatchdogFault:
      return "watchdog";
    case glasses::haptic::Mode::kLostCamera:
      return "lost_camera";
    case glasses::haptic::Mode::kWaiting:
      return "waiting";
    case glasses::haptic::Mode::kOff:
      return "off";
  }
  return "unknown";
}

int usage() {
  std::fprintf(
      stderr,
      "usage: haptic_emulator [--log FILE] [--duration-ms N] [--protocol 1|2] [--start-report]\n"
      "         [--firmware-version X.Y.Z] [--build-id HEX] [--board avr|sam3x|emulator]\n");
  return 2;
}

bool parse_version(const std::string& s, glasses::haptic::FirmwareVersion& v) {
  unsigned a = 0, b = 0, c = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%u.%u.%u%c", &a, &b, &c, &tail) != 3 || a > 255 || b > 255 ||
      c > 255) {
    return false;
  }
  v.major = static_cast<uint8_t>(a);
  v.minor = static_cast<uint8_t>(b);
  v.patch = static_cast<uint8_t>(c);
  return true;
}

long speed_of(speed_t s) {
  switch (s) {
    case B1200:
      return 1200;
    case B2400:
      return 2400;
    case B9600:
      return 9600;
    case B19200:
      return 19200;
    case B38400:
      return 38400;
    case B57600:
      return 57600;
    case B115200:
      return 115200;
    default:
      return static_cast<long>(s);
  }
}

/// Firmware before 2.1.0 required byte 2's bits 3..7 of a motor command to be 0. This framer
/// sits before the controller and turns such a frame into a corrupt one (one byte that is no
/// valid COBS frame), so the controller counts and drops it as that firmware did.
class Pre21Filter {
 public:
  /// Feeds one byte; calls `to_controller(byte)` for each byte the controller should see.
  template <typename Sink>
  void push(uint8_t byte, Sink&& to_controller) {
    if (byte != 0) {
      if (len_ < sizeof buf_) buf_[len_] = byte;
      ++len_;
      return;
    }
    uint8_t payload[glasses::haptic::kMaxFrame];
    const size_t n =
        len_ <= sizeof buf_ ? glasses::haptic::cobs_decode(buf_, len_, payload, sizeof payload) : 0;
    const bool carries_cannot_see = n == glasses::haptic::kPayloadSize &&
                                    payload[0] == glasses::haptic::kCommandVersion &&
                                    (payload[2] & glasses::haptic::kCannotSeeMask) != 0;
    if (carries_cannot_see) {
      to_controller(0x05);  // a COBS code that overruns: corrupt
    } else {
      for (size_t i = 0; i < len_ && i < sizeof buf_; ++i) to_controller(buf_[i]);
      for (size_t i = sizeof buf_; i < len_; ++i) to_controller(0x01);  // keep the overflow
    }
    to_controller(0);
    len_ = 0;
  }

 private:
  uint8_t buf_[glasses::haptic::kMaxFrame] = {};
  size_t len_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::string log_path;
  long duration_ms = 0;
  int protocol = glasses::haptic::kProtocolVersion;
  bool start_report = false;
  glasses::haptic::BuildInfo build;
  build.version = glasses::haptic::kFirmwareVersion;
  build.board = glasses::haptic::Board::kEmulator;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--log" && i + 1 < argc) {
      log_path = argv[++i];
    } else if (a == "--duration-ms" && i + 1 < argc) {
      duration_ms = std::strtol(argv[++i], nullptr, 10);
    } else if (a == "--start-report") {
      start_report = true;
    } else if (a == "--protocol" && i + 1 < argc) {
      protocol = static_cast<int>(std::strtol(argv[++i], nullptr, 10));
      if (protocol != 1 && protocol != 2) return usage();
    } else if (a == "--firmware-version" && i + 1 < argc) {
      if (!parse_version(argv[++i], build.version)) return usage();
    } else if (a == "--build-id" && i + 1 < argc) {
      build.build_id = static_cast<uint32_t>(std::strtoul(argv[++i], nullptr, 16));
    } else if (a == "--board" && i + 1 < argc) {
      const std::string b = argv[++i];
      if (b == "avr") {
        build.board = glasses::haptic::Board::kAtmega32u4;
      } else if (b == "sam3x") {
        build.board = glasses::haptic::Board::kSam3x8e;
      } else if (b == "emulator") {
        build.board = glasses::haptic::Board::kEmulator;
      } else {
        return usage();
      }
    } else {
      return usage();
    }
  }
  FILE* log = stdout;
  if (!log_path.empty()) {
    log = std::fopen(log_path.c_str(), "w");
    if (log == nullptr) {
      std::fprintf(stderr, "haptic_emulator: cannot write %s: %s\n", log_path.c_str(),
                   std::strerror(errno));
      return 1;
    }
  }
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) {
    std::fprintf(stderr, "haptic_emulator: cannot open a pseudo-terminal: %s\n",
                 std::strerror(errno));
    return 1;
  }
  const char* slave_name = ptsname(master);
  // Keep one slave descriptor open ourselves, in raw mode, so the master never reports a hang-up
  // when the host closes and reopens the port.
  const int slave = slave_name != nullptr ? open(slave_name, O_RDWR | O_NOCTTY) : -1;
  if (slave < 0) {
    std::fprintf(stderr, "haptic_emulator: cannot open the pty slave: %s\n", std::strerror(errno));
    return 1;
  }
  termios tio{};
  if (tcgetattr(slave, &tio) == 0) {
    cfmakeraw(&tio);
    tcsetattr(slave, TCSANOW, &tio);
  }
  // Reports never wait for a reader: a full pty drops them (logged), as a UART would overrun.
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  long last_baud = tcgetattr(slave, &tio) == 0 ? speed_of(cfgetospeed(&tio)) : 0;
  ::signal(SIGTERM, on_signal);
  ::signal(SIGINT, on_signal);
  ::signal(SIGPIPE, SIG_IGN);
  std::printf("pty %s\n", slave_name);
  std::fflush(stdout);

  const auto t0 = std::chrono::steady_clock::now();
  auto now_ms = [&t0]() {
    return static_cast<uint32_t>(
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0)
            .count());
  };
  std::fprintf(log, "start %.3f\n",
               std::chrono::duration<double, std::milli>(t0.time_since_epoch()).count());
  glasses::haptic::Controller ctl(now_ms());
  const bool pre21 = glasses::haptic::compare_versions(build.version, {2, 1, 0}) < 0;
  Pre21Filter pre21_filter;
  ctl.set_identity(build, glasses::haptic::ResetCause::kPowerOn, 0);
  // The firmware sends a report after every start; a host that opens the port later never sees it
  // (a USB-UART adapter drops what arrives while its port is closed), so only on request.
  if (protocol >= 2 && start_report) ctl.request_report();
  int last_out = -1;
  int last_mode = -1;
  bool stdin_open = true;
  uint8_t buf[256];
  while (g_stop == 0) {
    pollfd fds[2] = {{master, POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
    const int n = poll(fds, stdin_open ? 2 : 1, 1);
    if (n < 0 && errno != EINTR) break;
    if (n > 0 && (fds[0].revents & POLLIN) != 0) {
      const ssize_t got = read(master, buf, sizeof buf);
      const uint32_t t = now_ms();
      for (ssize_t i = 0; i < got; ++i) {
        const uint32_t ok_before = ctl.stats().packets_ok;
        const uint32_t requests_before = ctl.stats().requests;
        if (pre21) {
          pre21_filter.push(buf[i], [&ctl, t](uint8_t b) { ctl.on_byte(b, t); });
        } else {
          ctl.on_byte(buf[i], t);
        }
        if (ctl.stats().packets_ok != ok_before) {
          // Report the packet as the controller saw it (motors/pattern via mode).
          std::fprintf(log, "rx %u motors=%u mode=%u cannot_see=%u\n", t, ctl.commanded_motors(),
                       static_cast<unsigned>(ctl.mode()), ctl.commanded_cannot_see());
        }
        if (ctl.stats().requests != requests_before && protocol >= 2) {
          std::fprintf(log, "request %u\n", t);
        }
      }
    }
    if (protocol >= 2 && ctl.report_due()) {
      uint8_t report[glasses::haptic::kReportWireSize];
      const uint32_t t = now_ms();
      const size_t len = ctl.take_report(t, report);
      const ssize_t put = write(master, report, len);
      std::fprintf(log, "report %u bytes=%zd\n", t, put);
      std::fflush(log);
    }
    if (tcgetattr(slave, &tio) == 0) {
      const long baud = speed_of(cfgetospeed(&tio));
      if (baud != last_baud) {
        std::fprintf(log, "baud %u %ld\n", now_ms(), baud);
        std::fflush(log);
        last_baud = baud;
      }
    }
    if (stdin_open && n > 0 && (fds[1].revents & (POLLIN | POLLHUP)) != 0) {
      char c[64];
      if (read(STDIN_FILENO, c, sizeof c) <= 0) break;  // end of file: the test wants us to stop
    }
    const uint32_t t = now_ms();
    const int out = ctl.update(t);
    const int mode = static_cast<int>(ctl.mode());
    if (out != last_out || mode != last_mode) {
      std::fprintf(log, "out %u motors=%d mode=%d %s\n", t, out, mode, mode_name(ctl.mode()));
      std::fflush(log);
      last_out = out;
      last_mode = mode;
    }
    if (duration_ms > 0 && static_cast<long>(t) >= duration_ms) break;
  }
  const glasses::haptic::Stats& s = ctl.stats();
  // A version 1 controller drops status requests as corrupt frames.
  const uint32_t corrupt = s.packets_corrupt + (protocol >= 2 ? 0 : s.requests);
  const uint32_t requests = protocol >= 2 ? s.requests : 0;
  std::fprintf(log, "stats ok=%u corrupt=%u gaps=%u faults=%u crc=%u requests=%u\n", s.packets_ok,
               corrupt, s.seq_gaps, s.watchdog_faults, s.crc_errors, requests);
  std::fflush(log);
  if (log != stdout) std::fclose(log);
  close(slave);
  close(master);
  return 0;
}

// SPDX-License-Identifier: Apache-2.0
// Helpers of the tests that run `glasses` as a process: a child with a deadline, the haptic
// emulator on a pty (its record of the motors), link recordings into a FIFO or a file. Every wait
// has a deadline. Needs GLASSES_HAPTIC_EMULATOR (the emulator's path).
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "../common/test_emulator.hpp"
#include "glasses/link/stream.hpp"

extern char** environ;

namespace glasses::live_test {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

inline double steady_ms() {
  return std::chrono::duration<double, std::milli>(Clock::now().time_since_epoch()).count();
}

/// A child process with its output in a file; killed on destruction if still running.
class Child {
 public:
  Child(const std::vector<std::string>& args, const fs::path& output,
        const std::vector<std::string>& extra_env = {}, int* stdin_pipe = nullptr) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, output.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
    int in[2] = {-1, -1};
    if (stdin_pipe != nullptr) {
      if (pipe(in) != 0) throw std::runtime_error("pipe");
      posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
      posix_spawn_file_actions_addclose(&fa, in[1]);
    }
    std::vector<std::string> env(extra_env);
    for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
    // Under qemu-user the program is a target binary (../common/test_emulator.hpp).
    const std::vector<std::string> command = glasses::test::with_test_emulator(args);
    std::vector<char*> argv, envp;
    for (const auto& a : command) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    for (const auto& e : env) envp.push_back(const_cast<char*>(e.c_str()));
    envp.push_back(nullptr);
    const int rc = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("cannot start " + args[0]);
    if (stdin_pipe != nullptr) {
      close(in[0]);
      *stdin_pipe = in[1];
    }
  }
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// The exit status, or nothing when the process did not end within `timeout` (then killed).
  std::optional<int> wait(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (pid_ > 0) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      if (Clock::now() > end) {
        ::kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        pid_ = -1;
        return std::nullopt;
      }
      std::this_thread::sleep_for(5ms);
    }
    return std::nullopt;
  }
  void signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }

 private:
  pid_t pid_ = -1;
};

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct MotorLine {
  std::string kind;  // rx, out
  double t_ms = 0;   // steady clock of this machine (the emulator's start + its t)
  int motors = -1;
  int mode = -1;
};

// Controller modes (hw/haptic/core controller.hpp) as the emulator prints them.
constexpr int kModeNormal = 0;
constexpr int kModeWatchdog = 3;
constexpr int kModeLostCamera = 4;
constexpr int kModeWaiting = 5;
constexpr int kModeOff = 6;

/// The haptic emulator on a pty; closing its stdin stops it. The log's times are converted to
/// this machine's steady clock through its "start" line.
class Emulator {
 public:
  explicit Emulator(const fs::path& dir) : log_(dir / "emulator.log") {
    const fs::path out = dir / "emulator.out";
    child_.emplace(std::vector<std::string>{GLASSES_HAPTIC_EMULATOR, "--log", log_.string()}, out,
                   std::vector<std::string>{}, &stdin_);
    const auto end = Clock::now() + 10s;
    std::string text;
    while (Clock::now() < end) {
      text = read_text(out);
      if (text.find('\n') != std::string::npos) break;
      std::this_thread::sleep_for(5ms);
    }
    if (text.rfind("pty ", 0) != 0) throw std::runtime_error("emulator said: " + text);
    const std::string pty = text.substr(4, text.find('\n') - 4);
    // libserialport looks a port up in /sys/class/tty/<name>; ptys have none. A symlink reached
    // through "/dev/../../../.." resolves to itself for that lookup and to the pty for open().
    const fs::path link = dir / "ttyEMU";
    fs::remove(link);
    fs::create_symlink(pty, link);
    port_ = "/dev/../../../.." + fs::absolute(link).string();
  }
  const std::string& port() const { return port_; }
  void stop() {
    if (stdin_ >= 0) close(stdin_);
    stdin_ = -1;
    child_->wait(5s);
  }
  std::vector<MotorLine> lines() const {
    std::vector<MotorLine> out;
    std::ifstream f(log_);
    double start = 0;
    for (std::string s; std::getline(f, s);) {
      // The emulator may be writing its last line right now: only whole lines count.
      if (f.eof()) break;
      std::istringstream in(s);
      MotorLine l;
      in >> l.kind;
      if (l.kind == "start") in >> start;
      if (l.kind != "rx" && l.kind != "out") continue;
      std::string m, d;
      long t = 0;
      in >> t >> m >> d;
      if (!in || m.find('=') == std::string::npos || d.find('=') == std::string::npos) continue;
      l.t_ms = start + static_cast<double>(t);
      l.motors = std::stoi(m.substr(m.find('=') + 1));
      l.mode = std::stoi(d.substr(d.find('=') + 1));
      out.push_back(l);
    }
    return out;
  }

 private:
  fs::path log_;
  int stdin_ = -1;
  std::optional<Child> child_;
  std::string port_;
};

/// Writes a link recording (docs/protocol.md, "Recordings") into a FIFO, frame by frame, with a
/// deadline on every write so that a reader that died or hangs cannot hang the test.
class RecordingFifoWriter {
 public:
  RecordingFifoWriter(const fs::path& fifo, std::chrono::milliseconds open_timeout) {
    const auto end = Clock::now() + open_timeout;
    while ((fd_ = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK)) < 0) {
      if (errno != ENXIO || Clock::now() > end) throw std::runtime_error("no reader on the FIFO");
      std::this_thread::sleep_for(5ms);
    }
    std::vector<std::uint8_t> h = {'G', 'L', 'S', 'R', 'E', 'C', '0', '1'};
    put_u32(h, 1);
    put_u32(h, glasses::link::proto::kUsbMaxPacket);
    write_all(h);
    t0_ = steady_ms();
  }
  ~RecordingFifoWriter() { close_stream(); }
  RecordingFifoWriter(const RecordingFifoWriter&) = delete;
  RecordingFifoWriter& operator=(const RecordingFifoWriter&) = delete;

  /// One frame's packets, each as a record; returns the steady time when the last byte was written.
  double write_frame(const cv::Mat& disparity, std::uint32_t counter) {
    glasses::link::FrameHeader h;
    h.version = 1;
    h.format = glasses::link::proto::kFormatDisparity;
    h.frame = counter;
    h.timestamp_us = counter * 50000u;
    h.width = static_cast<std::uint16_t>(disparity.cols);
    h.height = static_cast<std::uint16_t>(disparity.rows);
    h.payload_size = static_cast<std::uint32_t>(disparity.total() * 2);
    payload_.resize(h.payload_size);
    for (int y = 0; y < disparity.rows; ++y) {
      for (int x = 0; x < disparity.cols; ++x) {
        const std::uint16_t w = disparity.at<std::uint16_t>(y, x);
        const std::size_t i = 2 * (static_cast<std::size_t>(y) * disparity.cols + x);
        payload_[i] = static_cast<std::uint8_t>(w & 0xFF);
        payload_[i + 1] = static_cast<std::uint8_t>(w >> 8);
      }
    }
    glasses::link::DeviceStatus status;
    status.frames_sent = counter + 1;
    records_.clear();
    const auto t_us = static_cast<std::uint32_t>((steady_ms() - t0_) * 1000.0);
    glasses::link::build_frame_packets(
        h, payload_, status, 0, payload_.size(), [&](std::span<const std::uint8_t> packet) {
          put_u32(records_, t_us);
          records_.push_back(packet.size() & 0xFF);
          records_.push_back((packet.size() >> 8) & 0xFF);
          records_.insert(records_.end(), packet.begin(), packet.end());
        });
    write_all(records_);
    return steady_ms();
  }
  void close_stream() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  static void put_u32(std::vector<std::uint8_t>& v, std::uint32_t x) {
    for (int i = 0; i < 4; ++i) v.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
  }
  void write_all(const std::vector<std::uint8_t>& bytes) {
    std::size_t done = 0;
    const auto end = Clock::now() + 10s;
    while (done < bytes.size()) {
      pollfd p{fd_, POLLOUT, 0};
      if (Clock::now() > end) throw std::runtime_error("the reader stopped reading the FIFO");
      if (::poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno != EAGAIN) throw std::runtime_error("the reader closed the FIFO");
      if (n > 0) done += static_cast<std::size_t>(n);
    }
  }
  int fd_ = -1;
  double t0_ = 0;
  std::vector<std::uint8_t> payload_;
  std::vector<std::uint8_t> records_;
};

/// A regular recording file: one frame every 50 ms of recorded time.
inline void write_recording_file(const fs::path& path, const cv::Mat& disparity, int frames) {
  std::ofstream out(path, std::ios::binary);
  auto put_u32 = [&out](std::uint32_t x) {
    for (int i = 0; i < 4; ++i) out.put(static_cast<char>((x >> (8 * i)) & 0xFF));
  };
  out.write("GLSREC01", 8);
  put_u32(1);
  put_u32(glasses::link::proto::kUsbMaxPacket);
  std::vector<std::uint8_t> payload(disparity.total() * 2);
  for (std::size_t i = 0; i < disparity.total(); ++i) {
    const std::uint16_t w = disparity.ptr<std::uint16_t>()[i];
    payload[2 * i] = static_cast<std::uint8_t>(w & 0xFF);
    payload[2 * i + 1] = static_cast<std::uint8_t>(w >> 8);
  }
  for (int k = 0; k < frames; ++k) {
    glasses::link::FrameHeader h;
    h.version = 1;
    h.format = glasses::link::proto::kFormatDisparity;
    h.frame = static_cast<std::uint32_t>(k);
    h.width = static_cast<std::uint16_t>(disparity.cols);
    h.height = static_cast<std::uint16_t>(disparity.rows);
    h.payload_size = static_cast<std::uint32_t>(payload.size());
    const auto t_us = static_cast<std::uint32_t>(k * 50000);
    glasses::link::build_frame_packets(h, payload, {}, 0, payload.size(),
                                       [&](std::span<const std::uint8_t> packet) {
                                         put_u32(t_us);
                                         out.put(static_cast<char>(packet.size() & 0xFF));
                                         out.put(static_cast<char>(packet.size() >> 8));
                                         out.write(reinterpret_cast<const char*>(packet.data()),
                                                   static_cast<std::streamsize>(packet.size()));
                                       });
  }
}

}  // namespace glasses::live_test

// SPDX-License-Identifier: Apache-2.0
// The haptic controller's firmware core as a separate process (hw/haptic/emulator) on a
// pseudo-terminal, for fault tests through the host's real libserialport path. Closing its stdin
// stops it; its log records the motor outputs with the steady clock they happened at.
#pragma once

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/test_emulator.hpp"

extern char** environ;

namespace glasses::feedback::test_support {

/// One "out" line of the emulator's log: the motors and mode from `steady_ms` on (host clock).
struct MotorOutput {
  double steady_ms = 0.0;
  int motors = -1;
  int mode = -1;
};

class HapticEmulatorProcess {
 public:
  HapticEmulatorProcess(const std::string& exe, const std::filesystem::path& log) : log_(log) {
    int in[2];
    int out[2];
    if (pipe(in) != 0 || pipe(out) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, in[1]);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    // Under qemu-user the emulator is a target program too (../common/test_emulator.hpp).
    std::vector<std::string> words =
        glasses::test::with_test_emulator({exe, "--log", log_.string()});
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    const int spawned = posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(in[0]);
    close(out[1]);
    if (spawned != 0) {
      close(in[1]);
      close(out[0]);
      throw std::runtime_error("cannot start " + exe);
    }
    stdin_ = in[1];
    std::string line;
    char c = 0;
    while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
    close(out[0]);
    if (line.rfind("pty ", 0) != 0) {
      stop();
      throw std::runtime_error("haptic emulator said: " + line);
    }
    pty_ = line.substr(4);
  }
  ~HapticEmulatorProcess() { stop(); }
  HapticEmulatorProcess(const HapticEmulatorProcess&) = delete;
  HapticEmulatorProcess& operator=(const HapticEmulatorProcess&) = delete;

  /// The slave side of its pseudo-terminal, e.g. /dev/pts/7.
  [[nodiscard]] const std::string& pty() const { return pty_; }

  /// Stops it and waits for it to exit: its pty disappears.
  void stop() {
    if (pid_ <= 0) return;
    close(stdin_);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  /// The motor outputs logged so far (whole lines only), in host steady-clock milliseconds.
  [[nodiscard]] std::vector<MotorOutput> outputs() const {
    std::vector<MotorOutput> out;
    std::ifstream f(log_);
    std::string s;
    std::optional<double> start_ms;
    while (std::getline(f, s)) {
      if (f.eof()) break;  // a line still being written
      std::istringstream in(s);
      std::string kind;
      in >> kind;
      if (kind == "start") {
        double t = 0.0;
        if (in >> t) start_ms = t;
      } else if (kind == "out" && start_ms) {
        long t = 0;
        std::string motors, mode;
        in >> t >> motors >> mode;
        if (!in || motors.rfind("motors=", 0) != 0 || mode.rfind("mode=", 0) != 0) continue;
        out.push_back({*start_ms + static_cast<double>(t), std::stoi(motors.substr(7)),
                       std::stoi(mode.substr(5))});
      }
    }
    return out;
  }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  int stdin_ = -1;
  std::string pty_;
};

}  // namespace glasses::feedback::test_support

// SPDX-License-Identifier: Apache-2.0
// The haptic emulator (hw/haptic/emulator) as a child process on a pseudo-terminal, reached
// through the real libserialport, for the haptic end-to-end and flashing tests. Include it in
// one source file per test binary (it defines the ioctl() shim below).
#pragma once

#include <spawn.h>
#include <sys/ioctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/test_emulator.hpp"

// libserialport 0.1.1 reads the modem lines (TIOCMGET) when it opens a port and gives up when
// that fails, which it always does on a pseudo-terminal. This test binary interposes ioctl() so
// that modem-line requests on a pty succeed with "no lines set"; everything else goes to the
// kernel unchanged. Real serial ports (ttyACM, ttyUSB) never take this path.
extern "C" int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  const long r = syscall(SYS_ioctl, fd, request, arg);
  if (r < 0 && (errno == ENOTTY || errno == EINVAL) &&
      (request == TIOCMGET || request == TIOCMSET || request == TIOCMBIS || request == TIOCMBIC)) {
    if (request == TIOCMGET) *static_cast<int*>(arg) = 0;
    return 0;
  }
  return static_cast<int>(r);
}

extern char** environ;

namespace glasses::haptic_test {

namespace fs = std::filesystem;

struct Line {
  std::string kind;  // rx, out, stats
  long t = 0;
  int motors = -1;
  int mode = -1;
  std::string text;
};

/// The emulator as a child process: stdin is a pipe (closing it stops the emulator), stdout gives
/// the pty path, the log file records the motors.
class Emulator {
 public:
  explicit Emulator(const fs::path& dir, const std::vector<std::string>& extra = {})
      : log_(dir / "emulator.log") {
    int in[2];
    int out[2];
    if (pipe(in) != 0 || pipe(out) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, in[1]);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    const std::string exe = GLASSES_HAPTIC_EMULATOR;
    std::vector<std::string> words = {exe, "--log", log_.string()};
    words.insert(words.end(), extra.begin(), extra.end());
    words = glasses::test::with_test_emulator(words);  // under qemu-user: a target program
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) {
      throw std::runtime_error("cannot start " + exe);
    }
    posix_spawn_file_actions_destroy(&fa);
    close(in[0]);
    close(out[1]);
    stdin_ = in[1];
    std::string line;
    char c = 0;
    while (read(out[0], &c, 1) == 1 && c != '\n') line += c;
    close(out[0]);
    if (line.rfind("pty ", 0) != 0) throw std::runtime_error("emulator said: " + line);
    pty_ = line.substr(4);
    // libserialport looks a port up as /sys/class/tty/<name after /dev/>; pseudo-terminals have
    // no entry there. A symlink reached through "/dev/../../../.." resolves both to itself (for
    // the sysfs lookup, via lstat) and to the pty (for open), so the real library code is used.
    link_ = dir / "ttyEMU";
    fs::remove(link_);
    fs::create_symlink(pty_, link_);
    port_name_ = "/dev/../../../.." + fs::absolute(link_).string();
  }
  ~Emulator() { stop(); }

  const std::string& port_name() const { return port_name_; }

  void stop() {
    if (pid_ <= 0) return;
    close(stdin_);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  std::vector<Line> lines() const {
    std::vector<Line> out;
    std::ifstream f(log_);
    std::string s;
    while (std::getline(f, s)) {
      // The emulator may be writing its last line right now: only whole lines count.
      if (f.eof()) break;
      Line l;
      l.text = s;
      std::istringstream in(s);
      in >> l.kind;
      if (l.kind == "rx" || l.kind == "out") {
        std::string m, d;
        in >> l.t >> m >> d;
        if (!in || m.find('=') == std::string::npos || d.find('=') == std::string::npos) continue;
        l.motors = std::stoi(m.substr(m.find('=') + 1));
        l.mode = std::stoi(d.substr(d.find('=') + 1));
      }
      out.push_back(l);
    }
    return out;
  }

 private:
  fs::path log_;
  fs::path link_;
  pid_t pid_ = -1;
  int stdin_ = -1;
  std::string pty_;
  std::string port_name_;
};

inline fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("glasses_" + name + "_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace glasses::haptic_test

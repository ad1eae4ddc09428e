// SPDX-License-Identifier: Apache-2.0
// Audio faults through the real ALSA code path (alsa-lib's own plugins stand in for a device):
// a missing device, a device wedged while opening and one wedged while playing, each with a
// deadline; a healthy device ("null") as the baseline. The wedges are the `file` plugin writing to
// a FIFO: with no reader its open() blocks inside alsa-lib, with a reader that never reads its
// write() blocks once the pipe is full - both block inside the library, past any non-blocking
// mode, as a driver that stopped answering would.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>

#include "../common/test_emulator.hpp"
#include "glasses/feedback/audio.hpp"

namespace glasses::feedback {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

// The deadlines of docs/faults.md.
constexpr auto kMissingDeviceDeadline = 200ms;  // factory to "speech off" reported
// On the board's CPU; under qemu-user (make test-arm: an instruction-set emulator, about ten times
// slower at opening ALSA's configuration) the same sequence gets ten times as long.
int emulator_slack() {
  return glasses::test::under_test_emulator() ? 10 : 1;
}
int missing_device_deadline_ms() {
  return static_cast<int>(kMissingDeviceDeadline.count()) * emulator_slack();
}
// say() only hands the message to the audio thread.
double say_limit_ms() {
  return 5.0 * emulator_slack();
}
constexpr auto kShutdownDeadline = 400ms;  // destructor returns, whatever the device does
static_assert(AsyncAudioOutput::kDefaultShutdownMs < 400);

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

int count_lines_with(const std::string& text, const std::string& needle) {
  int n = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    if (text.substr(start, end - start).find(needle) != std::string::npos) ++n;
    start = end + 1;
  }
  return n;
}

class AudioFault : public ::testing::Test {
 protected:
  void SetUp() override {
    std::signal(SIGPIPE, SIG_IGN);  // a FIFO's reader closing must never kill the test
    dir_ = fs::temp_directory_path() / ("glasses_audio_faults_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    fifo_ = dir_ / "device.fifo";
    fs::remove(fifo_);
    ASSERT_EQ(mkfifo(fifo_.c_str(), 0600), 0);
  }
  void TearDown() override {
    if (reader_ >= 0) close(reader_);
    fs::remove_all(dir_);
  }
  /// An ALSA device whose samples go to the FIFO (alsa.conf's pcm.file, slave "null").
  [[nodiscard]] std::string fifo_device() const {
    return "alsa:file:FILE=" + fifo_.string() + ",FORMAT=raw";
  }
  void open_reader() {
    reader_ = open(fifo_.c_str(), O_RDONLY | O_NONBLOCK);
    ASSERT_GE(reader_, 0);
  }
  /// Reads the FIFO until every writer has closed it (the audio thread released the device);
  /// false when that did not happen within `limit`.
  bool read_until_closed(std::chrono::milliseconds limit) {
    const auto end = Clock::now() + limit;
    char buf[4096];
    while (Clock::now() < end) {
      const ssize_t n = read(reader_, buf, sizeof buf);
      if (n == 0) return true;
      if (n < 0 && errno != EAGAIN) return false;
      if (n < 0) {
        pollfd p{reader_, POLLIN, 0};
        poll(&p, 1, 20);
      }
    }
    return false;
  }

  fs::path dir_;
  fs::path fifo_;
  int reader_ = -1;
};

TEST_F(AudioFault, HealthyDevicePlaysAndStopsPromptly) {
  const auto t0 = Clock::now();
  {
    auto out = make_audio_output("alsa:null", "en");
    out->say("Obstacle, 2 metres");
    ASSERT_TRUE(out->wait_idle(20000)) << out->error();
    EXPECT_EQ(out->stats().played, 1) << out->error();
    EXPECT_EQ(out->stats().failed, 0);
    EXPECT_EQ(out->error(), "");
  }
  EXPECT_LT(ms_since(t0), 20000.0);
}

TEST_F(AudioFault, MissingDeviceIsOneLineAndSpeechOff) {
  ::testing::internal::CaptureStderr();
  const auto t0 = Clock::now();
  std::string error;
  {
    auto out = make_audio_output("alsa:glasses_no_such_device", "en");  // no throw: the aid goes on
    const double factory_ms = ms_since(t0);
    const bool idle = out->wait_idle(missing_device_deadline_ms());
    error = out->error();
    const double reported_ms = ms_since(t0);
    EXPECT_TRUE(idle);
    EXPECT_LT(reported_ms, static_cast<double>(missing_device_deadline_ms()))
        << "factory " << factory_ms << " ms";
    for (int i = 0; i < 3; ++i) {
      const auto t_say = Clock::now();
      out->say("Obstacle, 2 metres");
      EXPECT_LT(ms_since(t_say), say_limit_ms()) << "say() never waits";
    }
    EXPECT_TRUE(out->wait_idle(missing_device_deadline_ms()));
    EXPECT_EQ(out->stats().played, 0);
    EXPECT_GE(out->stats().failed, 1) << "each message tries the device again";
  }
  const double total_ms = ms_since(t0);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(error.find("audio: cannot open ALSA device glasses_no_such_device"), std::string::npos)
      << error;
  EXPECT_NE(error.find("speech is off"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_EQ(count_lines_with(err, "audio:"), 1) << "printed once, not per message:\n" << err;
  EXPECT_EQ(count_lines_with(err, "ALSA lib"), 0) << "ALSA's own chatter is silenced:\n" << err;
  EXPECT_LT(total_ms, 2.0 * static_cast<double>(missing_device_deadline_ms()));
}

TEST_F(AudioFault, DeviceWedgedWhileOpeningNeverHangsShutdown) {
  ::testing::internal::CaptureStderr();
  {
    const auto t0 = Clock::now();
    auto out = make_audio_output(fifo_device(), "en");  // the audio thread blocks in the open
    out->say("Obstacle, 2 metres");
    EXPECT_LT(ms_since(t0), 500.0) << "the caller never waits for the device";
    EXPECT_FALSE(out->wait_idle(100)) << "still opening: the wedge is in place";
    const auto t_stop = Clock::now();
    out.reset();
    const double stop_ms = ms_since(t_stop);
    EXPECT_LT(stop_ms, static_cast<double>(kShutdownDeadline.count()));
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(count_lines_with(err, "audio: the audio thread did not stop within"), 1) << err;
  // The device comes back: the abandoned thread finishes, exits and closes it.
  open_reader();
  EXPECT_TRUE(read_until_closed(3000ms)) << "the abandoned thread never released the device";
}

TEST_F(AudioFault, DeviceWedgedWhilePlayingNeverHangsShutdown) {
  open_reader();
  ASSERT_GE(fcntl(reader_, F_SETPIPE_SZ, 4096), 4096);  // full after 0.1 s of speech
  ::testing::internal::CaptureStderr();
  {
    auto out = make_audio_output(fifo_device(), "en");
    ASSERT_TRUE(out->wait_idle(5000)) << "the device opens";
    ASSERT_EQ(out->error(), "");
    const auto t0 = Clock::now();
    out->say("Obstacle, 2 metres. Obstacle, 1 metre.");
    EXPECT_LT(ms_since(t0), say_limit_ms()) << "say() never waits";
    // Wait until the pipe is full: the audio thread is then blocked in the plugin's write().
    int queued = 0;
    const auto end = Clock::now() + 20s;
    while (Clock::now() < end && (ioctl(reader_, FIONREAD, &queued) != 0 || queued < 4096)) {
      std::this_thread::sleep_for(10ms);
    }
    ASSERT_GE(queued, 4096) << "the wedge never formed";
    EXPECT_FALSE(out->wait_idle(300)) << "the message cannot finish";
    const auto t_stop = Clock::now();
    out.reset();
    EXPECT_LT(ms_since(t_stop), static_cast<double>(kShutdownDeadline.count()));
  }
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(count_lines_with(err, "audio: the audio thread did not stop within"), 1) << err;
  // The device drains again: the thread sees the cancel, drops the rest and closes the device.
  EXPECT_TRUE(read_until_closed(5000ms)) << "the abandoned thread never released the device";
}

}  // namespace
}  // namespace glasses::feedback

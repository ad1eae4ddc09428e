// SPDX-License-Identifier: Apache-2.0
// A frame whose processing throws, through the real `glasses run` loop in process (a fake source
// through RunExtensions, a haptic link that records what it was told): one failing frame is
// counted, gives the fault pattern and the loop goes on; kMaxConsecutiveFrameFaults (5) in a row
// end the run with status 1 so that systemd restarts the program. Each run has a deadline (SIGINT
// stops a run that overruns it, and the test fails).
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "glasses/calib/calibration.hpp"
#include "glasses/feedback/haptic_link.hpp"
#include "glasses/ground/synthetic.hpp"
#include "glasses/haptic/protocol.hpp"
#include "program.hpp"
#include "run_extensions.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using glasses::haptic::Pattern;

/// What the run told the motors, in order.
struct HapticRecord {
  std::mutex mutex;
  std::vector<Pattern> patterns;
};

class RecordingHaptic final : public glasses::feedback::HapticLink {
 public:
  explicit RecordingHaptic(std::shared_ptr<HapticRecord> record) : record_(std::move(record)) {}
  void send(const std::array<bool, 3>&, Pattern pattern, const std::array<bool, 3>&) override {
    const std::lock_guard<std::mutex> lock(record_->mutex);
    record_->patterns.push_back(pattern);
  }
  void tick() override {}
  bool ok() const override { return true; }
  std::string error() const override { return {}; }

 private:
  std::shared_ptr<HapticRecord> record_;
};

/// `frames` frames of free ground; those in `failing` carry 8-bit words, which the ground stage
/// refuses with an exception (glasses::Error) inside the frame's processing.
class FaultySource final : public glasses::app::FrameSource {
 public:
  FaultySource(cv::Mat ground, int frames, std::set<int> failing)
      : ground_(std::move(ground)), frames_(frames), failing_(std::move(failing)) {}
  glasses::app::NextFrame next(glasses::app::Frame& f) override {
    if (pos_ >= frames_) return glasses::app::NextFrame::kEnd;
    f = glasses::app::Frame{};
    f.index = pos_;
    f.t_ms = 50.0 * pos_;
    f.name = "fake";
    if (failing_.count(pos_) != 0) {
      ground_.convertTo(f.disparity, CV_8U, 1.0 / 256);
    } else {
      f.disparity = ground_.clone();
    }
    ++pos_;
    return glasses::app::NextFrame::kFrame;
  }
  bool live() const override { return false; }
  bool stereo() const override { return false; }
  std::optional<cv::Size> size() const override { return ground_.size(); }

 private:
  cv::Mat ground_;
  int frames_;
  std::set<int> failing_;
  int pos_ = 0;
};

class FrameFault : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("glasses-fault-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    calib_ = (fs::path(GLASSES_SOURCE_DIR) / "host" / "calib" / "default" / "glasses-320x240.yaml")
                 .string();
    const auto g = glasses::calib::read_calibration(calib_).geometry();
    const glasses::ground::CameraGeometry geometry{
        g.f,     g.cx,    g.cy, g.baseline_m, g.mount_height_m, g.mount_tilt_deg * CV_PI / 180.0,
        g.width, g.height};
    glasses::ground::synthetic::Scene scene;
    scene.noise_px = 0.1;
    glasses::ground::synthetic::render(geometry, scene, ground_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `glasses run --source fake:` in process; nothing when the deadline passed.
  std::optional<int> run(int frames, std::set<int> failing, std::chrono::milliseconds deadline) {
    glasses::app::RunExtensions ext;
    ext.open_source = [this, frames, failing](
                          const std::string& kind, const std::string&,
                          double) -> std::unique_ptr<glasses::app::FrameSource> {
      if (kind != "fake") return nullptr;
      return std::make_unique<FaultySource>(ground_, frames, failing);
    };
    ext.source_kinds = "fake";
    ext.open_haptic = [record = record_](std::string_view) {
      return std::make_unique<RecordingHaptic>(record);
    };
    auto result = std::async(std::launch::async, [&] {
      CLI::App app;
      glasses::app::CommandRunner runner;
      glasses::app::add_run_command(app, runner, ext);
      const std::string log = (dir_ / "run.jsonl").string();
      std::vector<std::string> args = {"glasses", "run",  "--source", "fake:x",
                                       "--calib", calib_, "--log",    log};
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      return glasses::app::run_program(app, runner, static_cast<int>(argv.size()), argv.data());
    });
    if (result.wait_for(deadline) != std::future_status::ready) {
      std::raise(SIGINT);  // the run's own stop; then the test fails
      result.wait();
      return std::nullopt;
    }
    return result.get();
  }

  int fault_events() const {
    int n = 0;
    std::ifstream in(dir_ / "run.jsonl");
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      n += j.contains("event") && j["event"] == "fault";
    }
    return n;
  }
  std::vector<Pattern> patterns() {
    const std::lock_guard<std::mutex> lock(record_->mutex);
    return record_->patterns;
  }

  fs::path dir_;
  std::string calib_;
  cv::Mat ground_;
  std::shared_ptr<HapticRecord> record_ = std::make_shared<HapticRecord>();
};

TEST_F(FrameFault, OneFailingFrameIsCountedFeltAndTheLoopGoesOn) {
  const std::optional<int> status = run(12, {3, 7}, 5s);
  ASSERT_TRUE(status.has_value()) << "the run did not end within 5 s";
  EXPECT_EQ(*status, 0);
  EXPECT_EQ(fault_events(), 2);
  const std::vector<Pattern> p = patterns();
  ASSERT_EQ(p.size(), 13u) << "10 frames, 2 faults and the stop";
  EXPECT_EQ(p[3], Pattern::kFault);
  EXPECT_EQ(p[7], Pattern::kFault);
  EXPECT_EQ(p[4], Pattern::kNormal) << "the frame after a fault drives the motors again";
  EXPECT_EQ(std::count(p.begin(), p.end(), Pattern::kNormal), 10);
  EXPECT_EQ(p.back(), Pattern::kOff);
}

TEST_F(FrameFault, FiveFailingFramesInARowEndTheRunWithStatusOne) {
  // Four in a row are survived; the fifth of the next run of failures ends it.
  const std::optional<int> status = run(40, {2, 3, 4, 5, 10, 11, 12, 13, 14, 15, 16}, 5s);
  ASSERT_TRUE(status.has_value()) << "the run did not end within 5 s";
  EXPECT_EQ(*status, 1);
  EXPECT_EQ(fault_events(), 9) << "4 survived, then 5 in a row";
  const std::vector<Pattern> p = patterns();
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(p.back(), Pattern::kFault) << "a failure leaves the motors to the fault pattern";
}

}  // namespace

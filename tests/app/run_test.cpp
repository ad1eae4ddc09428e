// SPDX-License-Identifier: Apache-2.0
// `glasses run` end to end on recorded sequences: a rendered walk towards a box (disparity frames),
// the default glasses calibration, the haptic emulator, WAV speech, the JSON log and the video.
// Also the bad inputs: missing source, bad config keys and values, corrupt frames.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "glasses/calib/calibration.hpp"
#include "glasses/ground/synthetic.hpp"

namespace fs = std::filesystem;

namespace {

using Result = glasses::test::CliResult;

Result run(const std::string& args) {
  return glasses::test::run_glasses(args);
}

std::vector<nlohmann::json> read_log(const fs::path& p) {
  std::vector<nlohmann::json> lines;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

class RunCli : public testing::Test {
 protected:
  static constexpr int kFrames = 30;

  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("glasses-run-{}", ::getpid());
    fs::create_directories(dir_ / "disparity");
    calib_ = (fs::path(GLASSES_SOURCE_DIR) / "host" / "calib" / "default" / "glasses-320x240.yaml")
                 .string();
    const auto g = glasses::calib::read_calibration(calib_).geometry();
    geometry_ = {
        g.f,     g.cx,    g.cy, g.baseline_m, g.mount_height_m, g.mount_tilt_deg * CV_PI / 180.0,
        g.width, g.height};
    // A 0.5 m high, 0.4 m wide box straight ahead, approached from 3.0 m to 0.68 m (8 cm per
    // frame at 20 fps). Tilted 45 degrees down from 1.6 m, the lower half of the image (the
    // regions) sees the ground from about 0.55 m to 1.6 m ahead, so the box enters the regions at
    // ~1.5 m.
    for (int i = 0; i < kFrames; ++i) {
      glasses::ground::synthetic::Scene scene;
      const double z = 3.0 - 0.08 * i;
      scene.boxes.push_back({-0.2, 0.2, z, z + 0.3, 0.0, 0.5});
      scene.noise_px = 0.1;
      scene.seed = static_cast<std::uint64_t>(i + 1);
      cv::Mat d;
      glasses::ground::synthetic::render(geometry_, scene, d);
      cv::imwrite((dir_ / "disparity" / fmt::format("{:04d}.png", i)).string(), d);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  std::string calib_;
  glasses::ground::CameraGeometry geometry_;
};

TEST_F(RunCli, WalkTowardsABoxGivesCentreAlarmSpeechLogAndVideo) {
  const fs::path log = dir_ / "run.jsonl", wav = dir_ / "wav", video = dir_ / "walk.avi";
  const Result r = run(fmt::format(
      "run --source disparity:{} --calib {} --haptic emulator --audio wav:{} --log {} --video {}",
      (dir_ / "disparity").string(), calib_, wav.string(), log.string(), video.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto lines = read_log(log);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames));
  const std::vector<std::string> keys = {"frame",  "t_ms",       "ground",
                                         "motors", "cannot_see", "center_distance_m",
                                         "speech", "latency_ms", "dropped"};
  int fit = 0, centre_on = 0, sides_on = 0, spoken = 0, centre_on_far = 0, centre_off_near = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& j = lines[i];
    for (const auto& k : keys) ASSERT_TRUE(j.contains(k)) << "line " << i << " lacks " << k;
    EXPECT_EQ(j["frame"], static_cast<int>(i));
    EXPECT_DOUBLE_EQ(j["t_ms"].get<double>(), 50.0 * static_cast<double>(i));
    for (const auto& k : {"found", "a", "b", "roll_deg", "source", "inliers"}) {
      ASSERT_TRUE(j["ground"].contains(k)) << k;
    }
    fit += j["ground"]["source"] == "fit";
    const bool centre = j["motors"]["center"].get<bool>();
    centre_on += centre;
    const double z = 3.0 - 0.08 * static_cast<double>(i);
    if (z > 2.0 && centre) ++centre_on_far;
    if (z < 1.25 && !centre) ++centre_off_near;
    sides_on += j["motors"]["left"].get<bool>() || j["motors"]["right"].get<bool>();
    if (!j["speech"].is_null()) ++spoken;
    EXPECT_EQ(j["dropped"], 0);
  }
  EXPECT_GE(fit, kFrames * 9 / 10) << r.output;
  // The centre motor is off while the box is far, on once it is in the regions; sides stay off.
  EXPECT_EQ(centre_on_far, 0);
  EXPECT_EQ(centre_off_near, 0);
  EXPECT_GE(centre_on, 8);
  EXPECT_EQ(sides_on, 0);
  // Speech: announced when the alarm starts, again only after a change of at least a metre.
  EXPECT_GE(spoken, 1);
  EXPECT_LE(spoken, 2);
  int wavs = 0;
  for (const auto& e : fs::directory_iterator(wav)) wavs += e.path().extension() == ".wav";
  EXPECT_EQ(wavs, spoken);
  EXPECT_GT(fs::file_size(video), 10000u);
  EXPECT_FALSE(fs::exists(dir_ / "walk.partial.avi"));
  // The spoken distances follow the box.
  double last = 100;
  for (const auto& j : lines) {
    if (j["center_distance_m"].is_null() || !j["motors"]["center"].get<bool>()) continue;
    const double dist = j["center_distance_m"].get<double>();
    EXPECT_LT(dist, last + 0.3);
    last = dist;
  }
  EXPECT_LT(last, 1.5);
}

TEST_F(RunCli, CorruptFrameIsSkippedAndCounted) {
  {
    std::ofstream bad(dir_ / "disparity" / "0010.png");
    bad << "not a png";
  }
  const fs::path log = dir_ / "run.jsonl";
  const Result r = run(fmt::format("run --source disparity:{} --calib {} --log {}",
                                   (dir_ / "disparity").string(), calib_, log.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("0010.png' cannot be read (skipped)"), std::string::npos) << r.output;
  const auto lines = read_log(log);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames - 1));
  EXPECT_EQ(lines.back()["dropped"], 1);
}

TEST_F(RunCli, BadInputsGiveOneLineAndStatusTwoOrConfigStatus78) {
  const std::string disp = (dir_ / "disparity").string();
  auto refused = [&](const std::string& args, const std::string& fragment, int status = 2) {
    const Result r = run(args);
    EXPECT_EQ(r.status, status) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << r.output;
    EXPECT_EQ(glasses::test::count_lines(r.output), 1) << r.output;
  };
  refused(fmt::format("run --source disparity:{}/nope --calib {}", dir_.string(), calib_),
          "does not exist");
  refused(fmt::format("run --source video:{} --calib {}", disp, calib_), "kind 'video' is unknown");
  refused(fmt::format("run --source disparity:{} --calib {}/missing.yaml", disp, dir_.string()),
          "missing.yaml");
  // A bad configuration file: EX_CONFIG, which the systemd unit does not restart on.
  constexpr int kConfigStatus = 78;
  const fs::path cfg = dir_ / "bad.yaml";
  { std::ofstream(cfg) << "ground:\n  ransac:\n    threshold: 9\n"; }
  refused(
      fmt::format("run --source disparity:{} --calib {} --config {}", disp, calib_, cfg.string()),
      "ground.ransac.threshold must be in (0, 8]", kConfigStatus);
  { std::ofstream(cfg) << "feedback:\n  alarm_fraction: lots\n"; }
  refused(
      fmt::format("run --source disparity:{} --calib {} --config {}", disp, calib_, cfg.string()),
      "feedback.alarm_fraction", kConfigStatus);
  { std::ofstream(cfg) << "ground:\n  no_such_key: 1\n"; }
  refused(
      fmt::format("run --source disparity:{} --calib {} --config {}", disp, calib_, cfg.string()),
      "unknown key 'ground.no_such_key'", kConfigStatus);
  { std::ofstream(cfg) << "stereo:\n  disparities: 48\n"; }
  refused(
      fmt::format("run --source disparity:{} --calib {} --config {}", disp, calib_, cfg.string()),
      "disparities must be 32, 64 or 128", kConfigStatus);
  refused(fmt::format("run --source disparity:{} --calib {} --haptic /dev/nonexistent-tty", disp,
                      calib_),
          "nonexistent-tty");
  // A calibration of another size than the frames.
  const std::string kitti =
      (fs::path(GLASSES_SOURCE_DIR) / "tests" / "data" / "calib" / "kitti-000005.yaml").string();
  refused(fmt::format("run --source disparity:{} --calib {}", disp, kitti),
          "calibration is for 1242x375");
}

TEST_F(RunCli, ConfigFileChangesTheDecisions) {
  const fs::path cfg = dir_ / "strict.yaml";
  // No hazard is 2 m wide with 10,000 pixels (and an alarm fraction of 0.99, the rule of maps
  // that cannot be measured, never triggers): no motor, no speech.
  {
    std::ofstream(cfg) << "feedback:\n  alarm_fraction: 0.99\n  hazard:\n    min_width_m: 2\n"
                          "    min_pixels: 10000\nrun:\n  queue_frames: 2\n";
  }
  const fs::path log = dir_ / "run.jsonl";
  const Result r =
      run(fmt::format("run --source disparity:{} --calib {} --config {} --log {}",
                      (dir_ / "disparity").string(), calib_, cfg.string(), log.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const auto& j : read_log(log)) {
    EXPECT_FALSE(j["motors"]["center"].get<bool>());
    EXPECT_TRUE(j["speech"].is_null());
  }
}

}  // namespace

namespace {

glasses::test::CliResult run_device(const std::string& args) {
  return glasses::test::run_program(GLASSES_DEVICE_BIN, args);
}

// The device program reads the PNGs with libspng; its decisions equal the development program's
// on the same frames (written here by OpenCV's imgcodecs).
TEST_F(RunCli, DeviceProgramReplaysDisparityFilesLikeTheDevelopmentProgram) {
  const fs::path dev_log = dir_ / "dev.jsonl", device_log = dir_ / "device.jsonl";
  const std::string args = fmt::format("run --source disparity:{} --calib {} --log ",
                                       (dir_ / "disparity").string(), calib_);
  const Result dev = run(args + dev_log.string());
  const Result device = run_device(args + device_log.string());
  ASSERT_EQ(dev.status, 0) << dev.output;
  ASSERT_EQ(device.status, 0) << device.output;
  const auto a = read_log(dev_log), b = read_log(device_log);
  ASSERT_EQ(a.size(), static_cast<std::size_t>(kFrames));
  ASSERT_EQ(b.size(), a.size());
  int centre_on = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i]["motors"], a[i]["motors"]) << "frame " << i;
    EXPECT_EQ(b[i]["speech"], a[i]["speech"]) << "frame " << i;
    centre_on += b[i]["motors"]["center"].get<bool>();
  }
  EXPECT_GT(centre_on, 0) << "the box never reached the centre motor";
}

TEST_F(RunCli, DeviceProgramHasNoDevelopmentCommandsOrSources) {
  EXPECT_EQ(run_device("stereo").status, 2);
  EXPECT_EQ(run_device("sim").status, 2);
  const Result sim = run_device(fmt::format("run --source sim:x.yaml --calib {}", calib_));
  EXPECT_EQ(sim.status, 2);
  EXPECT_NE(sim.output.find("kind 'sim' is unknown"), std::string::npos) << sim.output;
  const Result video = run_device(fmt::format("run --source disparity:{} --calib {} --video v.avi",
                                              (dir_ / "disparity").string(), calib_));
  EXPECT_EQ(video.status, 2) << video.output;
  const Result help = run_device("--help");
  EXPECT_EQ(help.status, 0);
  for (const char* command : {"run", "link", "calib"})
    EXPECT_NE(help.output.find(command), std::string::npos) << help.output;
}

}  // namespace

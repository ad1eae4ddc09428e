// SPDX-License-Identifier: Apache-2.0
// `glasses sim render` as a user runs it: the folder layout, PNG formats, truth.jsonl, calib.yaml,
// and bad inputs (exit 2, one line, nothing written).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "../app/cli_support.hpp"
#include "glasses/calib/calibration.hpp"
#include "glasses/sim/scene.hpp"

namespace {

namespace fs = std::filesystem;
using glasses::test::count_lines;
using glasses::test::run_glasses;

class SimRenderCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("sim_render_cli_{}_{}", ::getpid(),
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    scenario_ = (dir_ / "scene.yaml").string();
    write(scenario_,
          "# test scene\nname: cli\nseed: 9\nfps: 20\nframes: 6\n"
          "objects:\n  - {kind: box, name: b, position: [0.2, 1.4], size: [0.4, 0.4, 0.3]}\n"
          "  - {kind: hole, position: [-0.8, 1.3], size: [0.5, 0.5], depth_m: 0.4}\n");
  }
  void TearDown() override { fs::remove_all(dir_); }

  static void write(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
  }

  fs::path dir_;
  std::string scenario_;
};

TEST_F(SimRenderCli, WritesTheFolderLayout) {
  const fs::path out = dir_ / "out";
  const auto r = run_glasses(
      fmt::format("sim render --scenario {} --out {} --frames 3", scenario_, out.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* sub : {"left", "right", "gt", "labels"}) {
    int files = 0;
    for (const auto& e : fs::directory_iterator(out / sub)) files += e.is_regular_file();
    EXPECT_EQ(files, 3) << sub;
  }
  const cv::Mat left = cv::imread((out / "left" / "000002.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat gt = cv::imread((out / "gt" / "000002.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat labels = cv::imread((out / "labels" / "000002.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(left.type(), CV_8UC1);
  ASSERT_EQ(gt.type(), CV_16UC1);
  ASSERT_EQ(labels.type(), CV_8UC1);

  // The files hold exactly what the library renders.
  glasses::sim::Renderer renderer(glasses::sim::load_scenario(scenario_));
  glasses::sim::SimFrame frame;
  renderer.render(2, frame);
  EXPECT_EQ(cv::norm(left, frame.left, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(gt, frame.disparity_words, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(labels, frame.labels, cv::NORM_INF), 0.0);

  std::ifstream in(out / "truth.jsonl");
  std::string line;
  int n = 0;
  nlohmann::json last;
  while (std::getline(in, line)) {
    last = nlohmann::json::parse(line);
    EXPECT_EQ(last["frame"].get<int>(), n);
    ++n;
  }
  EXPECT_EQ(n, 3);
  for (const char* key :
       {"frame", "t_s", "x_m", "z_m", "heading_deg", "roll_deg", "pitch_deg", "ground_a",
        "ground_b", "region_hazard_fraction", "region_alarm", "centre_distance_m", "objects"}) {
    EXPECT_TRUE(last.contains(key)) << key;
  }
  EXPECT_NEAR(last["ground_a"].get<double>(), frame.truth.ground_a, 1e-12);
  EXPECT_EQ(last["region_alarm"][1].get<bool>(), frame.truth.region_alarm[1]);
  ASSERT_EQ(last["objects"].size(), frame.truth.objects.size());
  EXPECT_EQ(last["objects"][0]["name"].get<std::string>(), "b");
  for (const char* key : {"id", "name", "kind", "hanging", "dropoff", "height_m", "distance_m",
                          "pixels", "region_pixels", "in_range"}) {
    EXPECT_TRUE(last["objects"][0].contains(key)) << key;
  }

  const glasses::calib::StereoCalibration c =
      glasses::calib::read_calibration((out / "calib.yaml").string());
  const glasses::calib::RectifiedGeometry g = c.geometry();
  EXPECT_NEAR(g.f, renderer.geometry().focal_px, 1e-9);
  EXPECT_NEAR(g.baseline_m, renderer.geometry().baseline_m, 1e-12);
  EXPECT_NEAR(g.mount_tilt_deg, 45.0, 1e-12);
  EXPECT_EQ(g.width, 320);

  // Rendering again replaces the previous render.
  const auto again =
      run_glasses(fmt::format("sim render --scenario {} --out {}", scenario_, out.string()));
  ASSERT_EQ(again.status, 0) << again.output;
  int files = 0;
  for (const auto& e : fs::directory_iterator(out / "left")) files += e.is_regular_file();
  EXPECT_EQ(files, 6);
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos);
    EXPECT_EQ(e.path().filename().string().find(".old"), std::string::npos);
  }
}

void expect_bad(const glasses::test::CliResult& r, const std::string& needle) {
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_EQ(count_lines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
}

TEST_F(SimRenderCli, BadInputWritesNothing) {
  const fs::path out = dir_ / "out";
  expect_bad(run_glasses(fmt::format("sim render --scenario {} --out {}",
                                     (dir_ / "missing.yaml").string(), out.string())),
             "missing.yaml");
  const std::string bad = (dir_ / "bad.yaml").string();
  write(bad, "frames: 3\nobjects:\n  - {kind: box, position: [0, 1], size: [1, 1, 1], hue: 3}\n");
  expect_bad(run_glasses(fmt::format("sim render --scenario {} --out {}", bad, out.string())),
             "objects[0].hue");
  write(bad, "frames: 3\nimaging: {noise_sigma: loud}\n");
  expect_bad(run_glasses(fmt::format("sim render --scenario {} --out {}", bad, out.string())),
             "imaging.noise_sigma");
  expect_bad(run_glasses(fmt::format("sim render --scenario {} --out {} --frames 7", scenario_,
                                     out.string())),
             "--frames 7");
  EXPECT_FALSE(fs::exists(out));

  // A folder that is not a previous render is never replaced.
  fs::create_directories(out);
  write((out / "precious.txt").string(), "keep");
  expect_bad(run_glasses(fmt::format("sim render --scenario {} --out {}", scenario_, out.string())),
             "no truth.jsonl");
  EXPECT_TRUE(fs::exists(out / "precious.txt"));
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos);
  }
}

TEST_F(SimRenderCli, RunWorksOnARenderedFolder) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run_glasses(fmt::format("sim render --scenario {} --out {} --frames 2", scenario_,
                                    out.string()))
                .status,
            0);
  const auto r = run_glasses(fmt::format("run --source stereo:{} --calib {}", out.string(),
                                         (out / "calib.yaml").string()));
  EXPECT_EQ(r.status, 0) << r.output;
}

}  // namespace

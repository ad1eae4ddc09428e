// SPDX-License-Identifier: Apache-2.0
// `glasses sim evaluate --size 752x480` (issue 13, item 4): a short walk rendered at the sensor's
// native size with its shipped calibration runs through the whole aid and detects a box; a bad
// size or a size together with a calibration exits 2 with one line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../app/cli_support.hpp"

namespace {

namespace fs = std::filesystem;

class SimEvaluateNative : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("glasses_sim_native_{}_{}", ::getpid(),
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// 3 s at 1 m/s over asphalt towards a 0.30 m box 3.5 m ahead: it comes within the 3 m alarm range
// after 0.5 s and within the analysed lower image half (about 1.4 m) after about 2 s.
const char* const kBoxWalk =
    "name: native_box\nseed: 7\nfps: 20\nduration_s: 3\n"
    "ground: {texture: asphalt}\n"
    "motion: {start: [0, 0], heading_deg: 0, speed_mps: 1.0}\n"
    "objects:\n  - {kind: box, name: crate, position: [0, 3.5], size: [0.5, 0.4, 0.3]}\n";

TEST_F(SimEvaluateNative, ShortWalkAtTheNativeSizeDetectsABox) {
  const std::string scenario = write("box.yaml", kBoxWalk);
  const auto r = glasses::test::run_glasses(fmt::format(
      "sim evaluate --size 752x480 --scenario {} --json {}", scenario, path("box.json")));
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(path("box.json"));
  const nlohmann::json all = nlohmann::json::parse(in)["all"];
  EXPECT_EQ(all["frames"], 60);
  ASSERT_GE(all["standing_020_1to3"]["frames"].get<int>(), 3) << r.output;
  // Every in-range frame but the first, which the motor's 2-frame persistence cannot signal.
  const int frames = all["standing_020_1to3"]["frames"].get<int>();
  EXPECT_GE(all["standing_020_1to3"]["hits"].get<int>(), frames - 1) << r.output;
  ASSERT_EQ(all["warnings"].size(), 1u) << r.output;
  EXPECT_TRUE(all["warnings"][0]["signalled"].get<bool>()) << r.output;
  EXPECT_LE(all["false_alarms"].get<int>(), 1) << r.output;
  EXPECT_LE(all["ground_line_error_px"]["median"].get<double>(), 0.25) << r.output;
}

TEST_F(SimEvaluateNative, BadSizeExitsTwoWithOneLine) {
  const std::string scenario = write("box.yaml", kBoxWalk);
  const std::pair<std::string, std::string> cases[] = {
      {fmt::format("sim evaluate --size 640x480 --scenario {}", scenario),
       "--size = '640x480' must be 320x240 or 752x480"},
      {fmt::format("sim evaluate --size 752x480 --rig-calibration {} --scenario {}", scenario,
                   scenario),
       "--size and --rig-calibration exclude each other"},
      {fmt::format("sim render --size 1x1 --scenario {} --out {}", scenario, path("out")),
       "--size = '1x1'"},
  };
  for (const auto& [args, fragment] : cases) {
    const auto r = glasses::test::run_glasses(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(glasses::test::count_lines(r.output), 1) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(path("out")));
}

}  // namespace

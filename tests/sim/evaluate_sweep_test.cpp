// SPDX-License-Identifier: Apache-2.0
// `glasses sim evaluate --sweep quick` on the first 50 frames of the two sweep base walks (the
// `make test` subset of `make eval-sweep`): the grid's walks are run, and what a wearer feels is
// computed and consistent: motor-on time in obstacle-free stretches against the per-frame region
// counts, "cannot see" on the plain floor, the visibility distance against its closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../app/cli_support.hpp"

namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

class SimSweep : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / fmt::format("glasses_sim_sweep_{}", ::getpid());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string scenario(const char* name) {
  return fmt::format("{}/sim/scenarios/{}", GLASSES_SOURCE_DIR, name);
}

TEST_F(SimSweep, QuickSweepComputesWhatAWearerFeels) {
  // With the disparity confidence on (the default, pinned here; docs/ground.md "Confidence"): it is
  // what turns a plain floor into "unknown" and so into the cannot-see cue checked below.
  {
    std::ofstream config(path("confidence.yaml"));
    config << "ground:\n  obstacle: {support_radius_px: 4, invalid_ground_fraction: 0.5}\n";
  }
  const auto r = glasses::test::run_glasses(fmt::format(
      "sim evaluate --sweep quick --max-frames 50 --config {} --scenario {} {} --json {}",
      path("confidence.yaml"), scenario("sweep_free.yaml"), scenario("sweep_obstacles.yaml"),
      path("sweep.json")));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("| walk | texture |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("motor on, free walk"), std::string::npos) << r.output;
  std::ifstream in(path("sweep.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["sweep"].size(), 6u);
  ASSERT_EQ(j["scenarios"].size(), 6u);
  bool plain_seen = false, box_seen = false;
  for (std::size_t i = 0; i < 6; ++i) {
    const nlohmann::json& w = j["sweep"][i];
    const nlohmann::json& c = j["scenarios"][i]["counts"];
    EXPECT_EQ(j["scenarios"][i]["name"], w["name"]);
    EXPECT_EQ(c["frames"], 50);
    const nlohmann::json& free = c["obstacle_free"];
    long false_turn_ons = 0;
    for (const char* region : {"left", "centre", "right"}) {
      const double on = free[region]["motor_on_share"].is_null()
                            ? 0.0
                            : free[region]["motor_on_share"].get<double>();
      EXPECT_GE(on, 0.0);
      EXPECT_LE(on, 1.0);
      false_turn_ons += free[region]["false_turn_ons"].get<long>();
      if (w["base"] == "sweep_free") {
        // No truth alarm anywhere: every frame is obstacle-free and every motor-on frame is a
        // false positive of the per-frame region table.
        EXPECT_EQ(free["frames"], 50);
        EXPECT_EQ(free[region]["motor_on_frames"], c["regions"][region]["fp"]) << w["name"];
      }
    }
    EXPECT_EQ(false_turn_ons, c["false_alarms_obstacle_free"].get<long>()) << w["name"];
    const double blind = c["cannot_see"]["share"].get<double>();
    EXPECT_GE(blind, 0.0);
    EXPECT_LE(blind, 1.0);
    EXPECT_LE(c["cannot_see"]["all_three_without_cause_frames"].get<long>(),
              c["frames"].get<long>());
    if (w["texture"] == "plain" && w["base"] == "sweep_free") {
      plain_seen = true;
      // A plain floor at contrast 0.3 under noise 5: the stereo finds no ground line, the aid
      // gives the cannot-see cue and never all three motors (issue 13's target).
      EXPECT_GT(blind, 0.5) << r.output;
      EXPECT_EQ(c["cannot_see"]["all_three_without_cause_frames"].get<long>(), 0) << r.output;
    }
    for (const nlohmann::json& obj : c["warnings"]) {
      if (obj["object"] != "box_030") continue;
      box_seen = true;
      // Top of the 0.30 m box inside the analysed rows (from row 120 of 240): 1.6 m high rig
      // tilted 45 degrees, f 246.81 px, cy 119.60 px.
      const double depression =
          45.0 * kPi / 180.0 + std::atan((120 - 119.59973049163818) / 246.81018796669852);
      EXPECT_NEAR(obj["visibility_m"].get<double>(), 1.3 / std::tan(depression), 1e-6);
      if (obj["signalled"].get<bool>()) {
        const double ratio = obj["warning_over_visibility"].get<double>();
        EXPECT_NEAR(ratio,
                    obj["signal_distance_m"].get<double>() / obj["visibility_m"].get<double>(),
                    1e-9);
        EXPECT_GT(ratio, 0.0);
        EXPECT_LT(ratio, 2.5);  // signalled no farther than the 3 m alarm range allows
      }
    }
  }
  EXPECT_TRUE(plain_seen);
  EXPECT_TRUE(box_seen) << "the 0.30 m box 2.6 m ahead comes into range within 50 frames";
}

TEST_F(SimSweep, BadSweepOrRigExitsTwoWithOneLine) {
  const std::pair<std::string, std::string> cases[] = {
      {fmt::format("sim evaluate --sweep huge --scenario {}", scenario("sweep_free.yaml")),
       "--sweep must be quick or full"},
      {fmt::format("sim evaluate --rig-calibration {} --scenario {}", path("none.yaml"),
                   scenario("sweep_free.yaml")),
       "--rig-calibration"},
  };
  for (const auto& [args, fragment] : cases) {
    const auto r = glasses::test::run_glasses(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(glasses::test::count_lines(r.output), 1) << args << "\n" << r.output;
  }
}

}  // namespace

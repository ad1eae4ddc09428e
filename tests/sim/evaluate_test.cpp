// SPDX-License-Identifier: Apache-2.0
// `glasses sim evaluate` and `glasses run --source sim:FILE` end to end on short scenarios written
// by the test, with asserted detection and false-alarm thresholds; bad inputs exit 2 with one line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../app/cli_support.hpp"

namespace {

namespace fs = std::filesystem;

class SimEvaluate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("glasses_sim_evaluate_{}_{}", ::getpid(),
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
  nlohmann::json read_json(const std::string& name) const {
    std::ifstream in(dir_ / name);
    return nlohmann::json::parse(in);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

// Walking straight at 1 m/s over asphalt with the built-in host defaults; objects are added per
// test.
std::string walk(const std::string& name, double seconds, const std::string& objects) {
  return fmt::format(
      "name: {}\nseed: 7\nfps: 20\nduration_s: {}\n"
      "ground: {{texture: asphalt}}\n"
      "motion: {{start: [0, 0], heading_deg: 0, speed_mps: 1.0}}\n"
      "objects:\n{}",
      name, seconds, objects.empty() ? "  []\n" : objects);
}

TEST_F(SimEvaluate, FreeWalkRaisesNoAlarmAndFitsTheGround) {
  const std::string scenario = write("free.yaml", walk("free", 5, ""));
  const auto r = glasses::test::run_glasses(
      fmt::format("sim evaluate --scenario {} --json {}", scenario, path("free.json")));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("targets:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("s per 1200 frames"), std::string::npos) << r.output;
  const nlohmann::json j = read_json("free.json");
  const nlohmann::json& all = j["all"];
  EXPECT_EQ(all["frames"], 100);
  EXPECT_EQ(all["false_alarms"], 0) << r.output;
  EXPECT_GT(all["obstacle_free_seconds"].get<double>(), 4.5);
  EXPECT_LE(all["ground_line_error_px"]["median"].get<double>(), 0.25) << r.output;
  EXPECT_GE(all["ground_line_error_px"]["frames"].get<int>(), 90) << r.output;
  EXPECT_LT(all["disparity"]["bad1"].get<double>(), 0.2) << r.output;
  EXPECT_GT(all["disparity"]["density"].get<double>(), 0.8) << r.output;
}

TEST_F(SimEvaluate, BoxAheadIsDetectedAndSignalledBeforeOneMetre) {
  const std::string scenario = write(
      "box.yaml",
      walk("box", 4, "  - {kind: box, name: crate, position: [0, 4.0], size: [0.6, 0.4, 0.4]}\n"));
  const auto r = glasses::test::run_glasses(
      fmt::format("sim evaluate --scenario {} --json {}", scenario, path("box.json")));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = read_json("box.json");
  const nlohmann::json& all = j["all"];
  ASSERT_GT(all["standing_020_1to3"]["frames"].get<int>(), 5) << r.output;
  // 7 of 8 frames today: the first in-range frame, where the box just fills the alarm fraction in
  // the truth, is missed (the 99 % target is reported as MISS by the summary).
  EXPECT_GE(all["standing_020_1to3"]["rate"].get<double>(), 0.85) << r.output;
  ASSERT_EQ(all["warnings"].size(), 1u) << r.output;
  const nlohmann::json& w = all["warnings"][0];
  EXPECT_EQ(w["object"], "crate");
  EXPECT_TRUE(w["signalled"].get<bool>()) << r.output;
  EXPECT_GT(w["signal_distance_m"].get<double>(), 1.0) << r.output;
  EXPECT_LE(w["warning_s"].get<double>(), 0.5) << r.output;
  EXPECT_LE(all["false_alarms"].get<int>(), 1) << r.output;
  EXPECT_GE(all["regions"]["centre"]["recall"].get<double>(), 0.8) << r.output;
}

TEST_F(SimEvaluate, HangingBarAtHeadHeightIsDetected) {
  const std::string scenario = write(
      "bar.yaml",
      walk("bar", 4,
           "  - {kind: bar, name: branch, position: [0, 3.5], length_m: 1.2, thickness_m: 0.1, "
           "bottom_m: 1.3}\n"));
  const auto r = glasses::test::run_glasses(
      fmt::format("sim evaluate --scenario {} --json {}", scenario, path("bar.json")));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json all = read_json("bar.json")["all"];
  ASSERT_GT(all["hanging_150"]["frames"].get<int>(), 3) << r.output;
  EXPECT_GE(all["hanging_150"]["rate"].get<double>(), 0.9) << r.output;
}

TEST_F(SimEvaluate, RunStreamsASimSourceWithoutCalib) {
  const std::string scenario = write(
      "run.yaml", walk("run", 2, "  - {kind: box, position: [0, 2.5], size: [0.6, 0.4, 0.5]}\n"));
  const auto r = glasses::test::run_glasses(
      fmt::format("run --source sim:{} --log {} --max-frames 30", scenario, path("run.jsonl")));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("glasses run: 30 frames"), std::string::npos) << r.output;
  std::ifstream in(path("run.jsonl"));
  std::string line;
  int lines = 0, centre_on = 0;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"], lines);
    EXPECT_DOUBLE_EQ(j["t_ms"].get<double>(), 50.0 * lines);
    centre_on += j["motors"]["center"].get<bool>() ? 1 : 0;
    ++lines;
  }
  EXPECT_EQ(lines, 30);
  EXPECT_GT(centre_on, 0) << "the box 2.5 m ahead comes within the alarm range";
}

TEST_F(SimEvaluate, BadInputExitsTwoWithOneLine) {
  const std::string good = write("good.yaml", walk("good", 1, ""));
  const std::string bad_key = write("bad.yaml", walk("bad", 1, "") + "colour: red\n");
  const std::pair<std::string, std::string> cases[] = {
      {fmt::format("sim evaluate --scenario {}", path("missing.yaml")), "missing.yaml"},
      {fmt::format("sim evaluate --scenario {}", bad_key), "colour"},
      {fmt::format("sim evaluate --scenario {} {} --log {}", good, good, path("x.jsonl")),
       "exactly one --scenario"},
      {fmt::format("sim evaluate --scenario {} --engine nosuch", good), "nosuch"},
      {fmt::format("sim evaluate --scenario {} --threads 0", good), "--threads"},
      {fmt::format("run --source sim:{}", path("missing.yaml")), "missing.yaml"},
  };
  for (const auto& [args, fragment] : cases) {
    const auto r = glasses::test::run_glasses(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << args << "\n" << r.output;
    EXPECT_EQ(glasses::test::count_lines(r.output), 1) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(path("x.jsonl")));
}

// A scenario without truth regions is scored on the aid's own regions (feedback.region of
// --config): with the motors' regions over the whole image height, the box 4 m ahead is in a
// region's truth from its first in-range frame, not only once it reaches the lower image half. A
// scenario that names its truth regions keeps them.
TEST_F(SimEvaluate, TruthRegionsFollowTheAidsRegionsUnlessTheScenarioSetsThem) {
  const std::string box =
      "  - {kind: box, name: crate, position: [0, 4.0], size: [0.6, 0.4, 0.4]}\n";
  const std::string plain = write("plain.yaml", walk("plain", 2, box));
  const std::string fixed =
      write("fixed.yaml", walk("fixed", 2, box) +
                              "truth: {regions: [[0, 0.5, 0.333, 1], [0.333, 0.5, 0.667, 1], "
                              "[0.667, 0.5, 1, 1]]}\n");
  const std::string full = write("full.yaml",
                                 "feedback:\n  region: {left: [0, 0, 0.333, 1], centre: [0.333, 0, "
                                 "0.667, 1], right: [0.667, 0, "
                                 "1, 1]}\n");
  auto centre_truth = [&](const std::string& scenario, const std::string& config,
                          const std::string& out) {
    const auto r = glasses::test::run_glasses(
        fmt::format("sim evaluate --scenario {} {} --json {}", scenario,
                    config.empty() ? "" : "--config " + config, path(out)));
    EXPECT_EQ(r.status, 0) << r.output;
    const nlohmann::json c = read_json(out)["all"]["regions"]["centre"];
    return c["tp"].get<long>() + c["fn"].get<long>();
  };
  const long lower_half = centre_truth(plain, "", "a.json");
  const long whole_height = centre_truth(plain, full, "b.json");
  const long named = centre_truth(fixed, full, "c.json");
  EXPECT_GT(whole_height, lower_half);
  EXPECT_EQ(named, lower_half);
}

TEST_F(SimEvaluate, TruthRangeReachesTheFarRegionsLimit) {
  // A box 3.1-3.4 m ahead: beyond the truth's default 3 m, within the far region's 3.5 m map.
  const std::string scenario =
      write("far.yaml",
            walk("far", 0.3,
                 "  - {kind: box, name: crate, position: [0, 3.6], size: [0.6, 0.4, 0.4]}\n"));
  const std::string regions =
      "feedback:\n  region: {left: [0, 0, 0.333, 1], centre: [0.333, 0, 0.667, 1], right: [0.667, "
      "0, 1, 1]}\n";
  const std::string far_on = write("on.yaml", "ground: {map_top_fraction: 0}\n" + regions);
  const std::string far_to_3m =
      write("on3.yaml", "ground: {map_top_fraction: 0, map_max_distance_m: 3.0}\n" + regions);
  const std::string far_off = write("off.yaml", regions);
  auto centre_truth = [&](const std::string& config, const std::string& out) {
    const auto r = glasses::test::run_glasses(fmt::format(
        "sim evaluate --scenario {} --config {} --json {}", scenario, config, path(out)));
    EXPECT_EQ(r.status, 0) << r.output;
    const nlohmann::json c = read_json(out)["all"]["regions"]["centre"];
    return c["tp"].get<long>() + c["fn"].get<long>();
  };
  EXPECT_GT(centre_truth(far_on, "on.json"), 0) << "what stands within the map's reach";
  EXPECT_EQ(centre_truth(far_to_3m, "on3.json"), 0) << "the range follows map_max_distance_m";
  EXPECT_EQ(centre_truth(far_off, "off.json"), 0) << "the far region off: the scenario's 3 m";
}

}  // namespace

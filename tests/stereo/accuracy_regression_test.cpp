// SPDX-License-Identifier: Apache-2.0
// Fails when the model's bad-or-missing on a shared real scene rises more than 0.5 points above the
// value recorded with the default pipeline (README, "Accuracy on real scenes").
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "glasses/eval/stereo_scenes.hpp"
#include "glasses/model/model.hpp"
#include "glasses/stereo/engine.hpp"

namespace {

// Recorded with the defaults of glasses::stereo::StereoConfig (build/bin/bench_accuracy).
const std::map<std::string, double> kRecordedBadOrMissing = {{"tsukuba", 6.89},
                                                             {"venus", 2.69},
                                                             {"teddy", 10.11},
                                                             {"kitti-000005", 20.08},
                                                             {"playground", 7.86}};
constexpr double kAllowedRise = 0.5;

class AccuracyRegression : public testing::TestWithParam<std::string> {};

TEST_P(AccuracyRegression, ModelBadOrMissingDoesNotRise) {
  const std::string dir = glasses::eval::find_data_dir("");
  if (dir.empty())
    GTEST_SKIP() << "no shared stereo data (set GLASSES_DATA or provide ../shared/data/stereo)";
  const glasses::eval::StereoScene scene = glasses::eval::load_scene(dir, GetParam());
  glasses::model::register_model_engine();
  glasses::stereo::EngineOptions o;
  o.config.width = scene.left.cols;
  o.config.height = scene.left.rows;
  o.config.disparities = scene.disparities;
  auto engine = glasses::stereo::make_engine("model", o);
  cv::Mat words;
  engine->compute(scene.left, scene.right, words);
  const auto s = glasses::eval::score(scene, words);
  const double recorded = kRecordedBadOrMissing.at(GetParam());
  EXPECT_LE(s.bad_or_missing_pct, recorded + kAllowedRise)
      << GetParam() << ": bad-or-missing " << s.bad_or_missing_pct << " % against recorded "
      << recorded << " %";
  // A large improvement is good news, but the recorded value (and the README) must follow it.
  EXPECT_GE(s.bad_or_missing_pct, recorded - kAllowedRise)
      << GetParam() << " improved to " << s.bad_or_missing_pct << " %: update the recorded value";
}

INSTANTIATE_TEST_SUITE_P(SharedScenes, AccuracyRegression,
                         testing::Values("tsukuba", "venus", "teddy", "kitti-000005", "playground"),
                         [](const testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n) {
                             if (c == '-') c = '_';
                           }
                           return n;
                         });

}  // namespace

// SPDX-License-Identifier: Apache-2.0
// Model == reference on crops of the real scenes in the shared stereo data folder
// ($GLASSES_DATA, default ../shared/data/stereo from the repository root).
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "glasses/model/model.hpp"
#include "glasses/reference/reference.hpp"
#include "reference_support.hpp"

namespace glasses {
namespace {

using stereo::CensusWindow;
using stereo::StereoConfig;
using stereo::SubpixelFit;

struct Scene {
  std::string name;
  std::string left;  // relative to the data folder
  std::string right;
  int disparities;
  cv::Rect crop;  // clipped to the image
};

class Scenes : public ::testing::TestWithParam<Scene> {};

TEST_P(Scenes, ModelEqualsReferenceOnCrops) {
  const Scene& scene = GetParam();
  const std::filesystem::path dir = test::data_dir();
  const std::filesystem::path lp = dir / scene.left;
  const std::filesystem::path rp = dir / scene.right;
  if (!std::filesystem::exists(lp) || !std::filesystem::exists(rp)) {
    GTEST_SKIP() << "stereo data not found: " << lp << " (set GLASSES_DATA to the folder)";
  }
  const cv::Mat left = cv::imread(lp.string(), cv::IMREAD_GRAYSCALE);
  const cv::Mat right = cv::imread(rp.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(left.empty()) << "cannot read " << lp;
  ASSERT_FALSE(right.empty()) << "cannot read " << rp;
  ASSERT_EQ(left.size(), right.size());
  const cv::Rect crop = scene.crop & cv::Rect(0, 0, left.cols, left.rows);
  ASSERT_GT(crop.width, scene.disparities);
  test::ImagePair pair{left(crop).clone(), right(crop).clone()};

  model::register_model_engine();
  reference::register_reference_engine();
  std::vector<StereoConfig> configs(3);
  for (StereoConfig& c : configs) {
    c.width = crop.width;
    c.height = crop.height;
    c.disparities = scene.disparities;
  }
  // Defaults; a variant with the other fit, no median, strict checks; and the small window.
  configs[1].fit = SubpixelFit::kParabola;
  configs[1].median = false;
  configs[1].lr_tolerance = 0;
  configs[1].uniqueness = 15;
  configs[1].edge_threshold = 30;
  configs[2].census = CensusWindow::k5x5;
  configs[2].p1 = 20;
  configs[2].p2 = 200;
  configs[2].lr_tolerance = 3;
  configs[2].uniqueness = 0;
  configs[2].edge_threshold = 0;
  for (const StereoConfig& c : configs) {
    const cv::Mat m = test::run_engine("model", c, pair);
    const cv::Mat r = test::run_engine("reference", c, pair);
    EXPECT_EQ(test::first_difference(m, r, "model", "reference"), "")
        << scene.name << " crop " << crop << " " << stereo::describe(c);
    // Real scenes must give a mostly valid map, or the comparison proves little.
    EXPECT_GT(cv::countNonZero(r), static_cast<int>(r.total() / 4)) << scene.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    RealData, Scenes,
    ::testing::Values(Scene{"tsukuba", "middlebury_v2/tsukuba/imL.png",
                            "middlebury_v2/tsukuba/imR.png", 32, cv::Rect(100, 80, 160, 120)},
                      Scene{"venus", "middlebury_v2/venus/imL.png", "middlebury_v2/venus/imR.png",
                            32, cv::Rect(150, 120, 181, 133)},
                      Scene{"teddy", "middlebury_v2/teddy/imL.png", "middlebury_v2/teddy/imR.png",
                            64, cv::Rect(120, 100, 200, 150)},
                      Scene{"kitti", "kitti2015/000005_10/stereo_left.png",
                            "kitti2015/000005_10/stereo_right.png", 128,
                            cv::Rect(500, 180, 200, 121)},
                      Scene{"eth3d", "eth3d/playground/im0.png", "eth3d/playground/im1.png", 32,
                            cv::Rect(400, 250, 187, 141)}),
    [](const ::testing::TestParamInfo<Scene>& param_info) { return param_info.param.name; });

}  // namespace
}  // namespace glasses

// SPDX-License-Identifier: Apache-2.0
// The simulator's rig at the glasses' two sensor sizes (issue 13, item 4): sim::set_rig_size and
// the scenario key rig.size against the shipped nominal calibrations, and the renderer at the
// native 752x480.
#include <gtest/gtest.h>

#include <string>

#include "glasses/calib/calibration.hpp"
#include "glasses/sim/scenario.hpp"
#include "glasses/sim/scene.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::sim {
namespace {

calib::RectifiedGeometry shipped(const std::string& size) {
  return calib::load_calibration(std::string(GLASSES_CALIB_DEFAULT_DIR) + "/glasses-" + size +
                                 ".yaml")
      .geometry();
}

void expect_rig_is(const RigSpec& rig, const calib::RectifiedGeometry& g) {
  EXPECT_EQ(rig.width, g.width);
  EXPECT_EQ(rig.height, g.height);
  EXPECT_NEAR(rig.focal_px, g.f, 1e-9);
  EXPECT_NEAR(rig.cx, g.cx, 1e-9);
  EXPECT_NEAR(rig.cy, g.cy, 1e-9);
  EXPECT_NEAR(rig.baseline_m, g.baseline_m, 1e-12);
}

TEST(SimRigSize, BothSizesAreTheShippedNominalCalibrations) {
  for (const char* size : {"320x240", "752x480"}) {
    SCOPED_TRACE(size);
    RigSpec rig;
    rig.calibration = "something.yaml";
    rig.tilt_deg = 35;
    set_rig_size(rig, size);
    expect_rig_is(rig, shipped(size));
    EXPECT_TRUE(rig.calibration.empty());
    EXPECT_EQ(rig.tilt_deg, 35);  // the mounting is not a property of the size
  }
  // The default rig is the 320x240 mode.
  expect_rig_is(RigSpec{}, shipped("320x240"));
  RigSpec native;
  set_rig_size(native, "native");
  EXPECT_EQ(native.width, 752);
  EXPECT_NEAR(native.focal_px, 493.55, 0.01);
}

TEST(SimRigSize, OtherSizesAreRefusedWithOneLine) {
  RigSpec rig;
  try {
    set_rig_size(rig, "640x480", "--size");
    FAIL() << "640x480 accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--size = '640x480' must be 320x240 or 752x480"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  EXPECT_EQ(rig.width, 320);  // unchanged
}

TEST(SimRigSize, ScenarioKeySetsTheSizeAndLaterKeysOverride) {
  const Scenario s = parse_scenario("rig: {size: 752x480, tilt_deg: 40}\n", "walk.yaml");
  expect_rig_is(s.rig, shipped("752x480"));
  EXPECT_EQ(s.rig.tilt_deg, 40);
  const Scenario f = parse_scenario("rig: {size: native, focal_px: 500}\n", "walk.yaml");
  EXPECT_EQ(f.rig.width, 752);
  EXPECT_EQ(f.rig.focal_px, 500);
  for (const char* bad :
       {"rig: {size: 1024x768}\n", "rig: {size: 752x480, calibration: c.yaml}\n"}) {
    try {
      parse_scenario(bad, "walk.yaml");
      FAIL() << bad << " accepted";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("walk.yaml: 'rig.size'"), std::string::npos) << m;
    }
  }
}

TEST(SimRigSize, RendererDrawsTheNativeSizeWithItsCalibration) {
  auto s = std::make_shared<Scenario>(parse_scenario("frames: 2\n", "walk.yaml"));
  set_rig_size(s->rig, "752x480");
  Renderer r(s);
  EXPECT_EQ(r.size(), cv::Size(752, 480));
  const calib::RectifiedGeometry g = r.calibration().geometry();
  expect_rig_is(s->rig, g);
  SimFrame f;
  r.render(0, f);
  EXPECT_EQ(f.left.size(), cv::Size(752, 480));
  EXPECT_EQ(f.disparity_words.size(), cv::Size(752, 480));
  // The ground at the bottom row of the native image has twice the 320x240 disparity (f doubles).
  auto small = std::make_shared<Scenario>(parse_scenario("frames: 2\n", "walk.yaml"));
  Renderer rs(small);
  SimFrame fs;
  rs.render(0, fs);
  const float d_native = f.disparity.at<float>(479, 376);
  const float d_binned = fs.disparity.at<float>(239, 160);
  ASSERT_GT(d_binned, 0);
  EXPECT_NEAR(d_native / d_binned, 493.55 / 246.81, 0.05);
}

}  // namespace
}  // namespace glasses::sim

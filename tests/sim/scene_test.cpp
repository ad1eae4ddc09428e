// SPDX-License-Identifier: Apache-2.0
// The scene renderer against closed forms (ground line, fronto-parallel wall, box top, roll and
// pitch), determinism, labels and hazard truth, and scenario-file errors.
#include "glasses/sim/scene.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>

#include "glasses/ground/geometry.hpp"
#include "glasses/ground/roll.hpp"
#include "glasses/sim/scenario.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A still rig (no sway, bob or head motion) and the given extra YAML.
std::shared_ptr<const Scenario> still(const std::string& extra, const std::string& motion = "") {
  const std::string text = fmt::format(
      "name: t\nseed: 5\nframes: 10\n"
      "motion: {{sway_m: 0, bob_m: 0, pitch_amplitude_deg: 0, roll_amplitude_deg: 0, "
      "speed_mps: 0{}}}\n{}",
      motion, extra);
  return std::make_shared<const Scenario>(parse_scenario(text, "test.yaml"));
}

TEST(SimScene, GroundDisparityIsTheNominalLine) {
  Renderer r(still("ground: {texture: asphalt}\n"));
  SimFrame f;
  r.render(0, f);
  const ground::GroundLine line = ground::nominal_ground_line(r.geometry());
  EXPECT_NEAR(f.truth.ground_a, line.a, 1e-12);
  EXPECT_NEAR(f.truth.ground_b, line.b, 1e-9);
  int ground = 0;
  for (int v = 0; v < f.disparity.rows; ++v) {
    for (int u = 0; u < f.disparity.cols; ++u) {
      ASSERT_EQ(f.labels.at<std::uint8_t>(v, u), static_cast<int>(TruthLabel::kGround));
      const double d = line.at(v);
      ASSERT_NEAR(f.disparity.at<float>(v, u), d, 1e-4 * d) << u << "," << v;
      ASSERT_EQ(f.disparity_words.at<std::uint16_t>(v, u), std::lround(8 * d));
      ++ground;
    }
  }
  EXPECT_EQ(ground, 320 * 240);
  EXPECT_FALSE(f.truth.centre_distance_m.has_value());
  EXPECT_FALSE(f.truth.region_alarm[0] || f.truth.region_alarm[1] || f.truth.region_alarm[2]);
}

TEST(SimScene, FrontoParallelWallHasDisparityFBOverZ) {
  Renderer r(
      still("rig: {tilt_deg: 0}\nobjects:\n"
            "  - {kind: wall, from: [-20, 5], to: [20, 5], height_m: 10, thickness_m: 0.2}\n"));
  SimFrame f;
  r.render(0, f);
  const ground::CameraGeometry g = r.geometry();
  const double expected_face = g.focal_px * g.baseline_m / 4.9;  // front face at z = 5 - 0.1
  int wall = 0;
  for (int v = 0; v < f.disparity.rows; ++v) {
    for (int u = 0; u < f.disparity.cols; ++u) {
      if (f.object_ids.at<std::uint16_t>(v, u) != 1) continue;
      ASSERT_NEAR(f.disparity.at<float>(v, u), expected_face, 1e-5) << u << "," << v;
      ++wall;
    }
  }
  EXPECT_GT(wall, 320 * 100);
  // Everything above the horizon is wall (10 m high), below it the ground up to the wall.
  EXPECT_EQ(f.object_ids.at<std::uint16_t>(0, 160), 1);
  EXPECT_EQ(f.labels.at<std::uint8_t>(0, 160), static_cast<int>(TruthLabel::kObstacle));
  EXPECT_EQ(f.labels.at<std::uint8_t>(239, 160), static_cast<int>(TruthLabel::kGround));
}

TEST(SimScene, BoxTopFaceIsAPlaneAtTheBoxHeight) {
  const double top = 0.5;
  Renderer r(still(
      fmt::format("objects:\n  - {{kind: box, position: [0, 1.5], size: [1.0, 1.0, {}]}}\n", top)));
  SimFrame f;
  r.render(0, f);
  const ground::CameraGeometry g = r.geometry();
  ground::CameraGeometry raised = g;
  raised.height_m = g.height_m - top;
  const ground::GroundLine line = ground::nominal_ground_line(raised);
  // Project the top face's centre: world (0, top, 1.5), camera at (0, 1.6, 0) tilted 45 deg.
  const double dy = g.height_m - top, dz = 1.5;
  const double zc = dz * std::cos(g.tilt_rad) + dy * std::sin(g.tilt_rad);
  const double yc = dy * std::cos(g.tilt_rad) - dz * std::sin(g.tilt_rad);
  const int v = static_cast<int>(std::lround(g.cy + g.focal_px * yc / zc));
  const int u = static_cast<int>(std::lround(g.cx));
  ASSERT_EQ(f.object_ids.at<std::uint16_t>(v, u), 1);
  int checked = 0;
  for (int dv = -5; dv <= 5; ++dv) {
    for (int du = -5; du <= 5; ++du) {
      ASSERT_NEAR(f.disparity.at<float>(v + dv, u + du), line.at(v + dv), 1e-4) << du << "," << dv;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 121);
  EXPECT_EQ(f.labels.at<std::uint8_t>(v, u), static_cast<int>(TruthLabel::kObstacle));
  ASSERT_EQ(f.truth.objects.size(), 1u);
  EXPECT_DOUBLE_EQ(f.truth.objects[0].height_m, top);
  EXPECT_NEAR(f.truth.objects[0].distance_m, 1.0, 1e-12);
}

TEST(SimScene, TruthLineUnderRollAndPitchMatchesTheGroundStageFrame) {
  const double roll = 10, pitch = 6;
  Renderer r(still("ground: {texture: tiles}\n",
                   fmt::format(", roll_deg: {}, pitch_deg: {}", roll, pitch)));
  SimFrame f;
  r.render(0, f);
  EXPECT_DOUBLE_EQ(f.truth.roll_deg, roll);
  EXPECT_DOUBLE_EQ(f.truth.pitch_deg, pitch);
  ground::CameraGeometry pitched = r.geometry();
  pitched.tilt_rad += pitch * kDeg;
  const ground::GroundLine line = ground::nominal_ground_line(pitched);
  EXPECT_NEAR(f.truth.ground_a, line.a, 1e-12);
  EXPECT_NEAR(f.truth.ground_b, line.b, 1e-9);
  // The ground stage's compensation (rotate_disparity by +roll about the principal point) makes
  // every row of the frame one disparity: the truth line's.
  const ground::CameraGeometry g = r.geometry();
  cv::Mat rotated(f.disparity_words.size(), CV_16UC1);
  ground::rotate_disparity(f.disparity_words, rotated, roll * kDeg, g.cx, g.cy);
  int checked = 0;
  for (int v = 20; v < 220; v += 10) {
    for (int u = 60; u < 260; u += 10) {
      const int w = rotated.at<std::uint16_t>(v, u);
      ASSERT_NE(w, 0xFFFF);
      // Nearest-pixel resampling moves a point by up to half a pixel in v: a/2 px of disparity.
      ASSERT_NEAR(w / 8.0, line.at(v), 0.5 * line.a + 0.07) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 400);
  // The sign: with positive roll the iso-disparity lines fall to the right (v = tan(roll) u + c),
  // so along a row the disparity falls from left to right.
  const float left = f.disparity.at<float>(120, 40), right = f.disparity.at<float>(120, 280);
  EXPECT_GT(left, right);
}

TEST(SimScene, DeterministicAndOrderIndependent) {
  const std::string objects =
      "objects:\n  - {kind: box, position: [0.3, 2], size: [0.4, 0.4, 0.3]}\n"
      "  - {kind: pedestrian, position: [-2, 3], velocity: [1, 0]}\n";
  auto sc = std::make_shared<const Scenario>(
      parse_scenario(fmt::format("seed: 11\nframes: 20\n{}", objects), "a.yaml"));
  Renderer a(sc), b(sc);
  SimFrame fa, fb;
  for (int i = 0; i < 8; ++i) a.render(i, fa);  // frame 7 after 0..6
  b.render(7, fb);                              // frame 7 first
  for (const auto& [x, y] : {std::pair{&fa.left, &fb.left},
                             {&fa.right, &fb.right},
                             {&fa.disparity_words, &fb.disparity_words},
                             {&fa.labels, &fb.labels},
                             {&fa.object_ids, &fb.object_ids}}) {
    ASSERT_EQ(x->size(), y->size());
    EXPECT_EQ(cv::norm(*x, *y, cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(cv::norm(fa.disparity, fb.disparity, cv::NORM_INF), 0.0);
  EXPECT_EQ(fa.truth.region_hazard_fraction, fb.truth.region_hazard_fraction);
  // Another seed: other textures and noise, the same geometry.
  auto other = std::make_shared<const Scenario>(
      parse_scenario(fmt::format("seed: 12\nframes: 20\n{}", objects), "b.yaml"));
  Renderer c(other);
  SimFrame fc;
  c.render(7, fc);
  EXPECT_GT(cv::norm(fa.left, fc.left, cv::NORM_L1), 1000.0);
  EXPECT_EQ(cv::norm(fa.disparity_words, fc.disparity_words, cv::NORM_INF), 0.0);
  // Noise differs between frames even when nothing moves.
  Renderer d(still(""));
  SimFrame f0, f1;
  d.render(0, f0);
  d.render(1, f1);
  EXPECT_GT(cv::norm(f0.left, f1.left, cv::NORM_L1), 1000.0);
  EXPECT_EQ(cv::norm(f0.disparity, f1.disparity, cv::NORM_INF), 0.0);
}

TEST(SimScene, NoReallocationAfterTheFirstFrame) {
  Renderer r(still("objects:\n  - {kind: box, position: [0, 2], size: [0.4, 0.4, 0.3]}\n"));
  SimFrame f;
  r.render(0, f);
  const void* ptrs[] = {f.left.data,   f.right.data,     f.disparity.data, f.disparity_words.data,
                        f.labels.data, f.object_ids.data};
  r.render(3, f);
  const void* after[] = {f.left.data,   f.right.data,     f.disparity.data, f.disparity_words.data,
                         f.labels.data, f.object_ids.data};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(ptrs[k], after[k]) << k;
}

TEST(SimScene, LabelsAndHazardTruthOfASimpleScene) {
  Renderer r(still(
      "objects:\n"
      "  - {kind: box, name: standing, position: [0, 1.3], size: [0.4, 0.4, 0.5]}\n"
      "  - {kind: hole, name: pit, position: [0.9, 1.3], size: [0.6, 0.6], depth_m: 0.5}\n"
      "  - {kind: box, name: low, position: [-0.9, 1.3], size: [0.4, 0.4, 0.05]}\n"
      "  - {kind: box, name: hanging, position: [0, 1.9], size: [1.0, 0.3, 0.3], bottom_m: 0.8}\n"
      "  - {kind: box, name: high, position: [0, 5], size: [3.0, 0.3, 0.3], bottom_m: 2.2}\n"));
  SimFrame f;
  r.render(0, f);
  const ground::CameraGeometry g = r.geometry();
  auto pixel_of = [&](double x, double y, double z) {
    const double dy = g.height_m - y;
    const double zc = z * std::cos(g.tilt_rad) + dy * std::sin(g.tilt_rad);
    const double yc = dy * std::cos(g.tilt_rad) - z * std::sin(g.tilt_rad);
    return cv::Point(static_cast<int>(std::lround(g.cx + g.focal_px * x / zc)),
                     static_cast<int>(std::lround(g.cy + g.focal_px * yc / zc)));
  };
  auto label_at = [&](cv::Point p) {
    return static_cast<TruthLabel>(f.labels.at<std::uint8_t>(p));
  };
  auto id_at = [&](cv::Point p) { return f.object_ids.at<std::uint16_t>(p); };
  EXPECT_EQ(label_at(pixel_of(0, 0.5, 1.3)), TruthLabel::kObstacle);  // top of the box
  EXPECT_EQ(id_at(pixel_of(0, 0.5, 1.3)), 1);
  EXPECT_EQ(label_at(pixel_of(0, 0.3, 1.1)), TruthLabel::kObstacle);    // front face
  EXPECT_EQ(label_at(pixel_of(0, 0.05, 1.1)), TruthLabel::kGround);     // within the tolerance
  EXPECT_EQ(label_at(pixel_of(0.9, -0.5, 1.4)), TruthLabel::kDropOff);  // floor of the hole
  EXPECT_EQ(id_at(pixel_of(0.9, -0.5, 1.4)), 2);
  EXPECT_EQ(label_at(pixel_of(-0.9, 0.05, 1.3)), TruthLabel::kGround);  // 5 cm box: no obstacle
  EXPECT_EQ(id_at(pixel_of(-0.9, 0.05, 1.3)), 3);
  EXPECT_EQ(label_at(pixel_of(0, 0.9, 1.75)), TruthLabel::kHanging);
  EXPECT_EQ(id_at(pixel_of(0, 0.9, 1.75)), 4);
  EXPECT_EQ(label_at(pixel_of(0.5, 0, 0.6)), TruthLabel::kGround);
  EXPECT_EQ(id_at(pixel_of(0.5, 0, 0.6)), 0);
  // The standing box and the hole alarm (centre and right); the low box does not.
  EXPECT_TRUE(f.truth.region_alarm[1]);
  EXPECT_TRUE(f.truth.region_alarm[2]);
  EXPECT_FALSE(f.truth.region_alarm[0]);
  ASSERT_TRUE(f.truth.centre_distance_m.has_value());
  // Nearest centre hazard: the box's front face (z = 1.1) straight ahead, horizontally from the
  // feet; along the tilted axis (the old definition) its nearest point is 1.56 m away.
  EXPECT_NEAR(*f.truth.centre_distance_m, 1.1, 0.01);
  std::map<std::string, ObjectTruth> objects;
  for (const ObjectTruth& o : f.truth.objects) objects[o.name] = o;
  ASSERT_TRUE(objects.count("standing") && objects.count("pit") && objects.count("low"));
  EXPECT_TRUE(objects["standing"].in_range);
  EXPECT_TRUE(objects["pit"].in_range);
  EXPECT_TRUE(objects["pit"].dropoff);
  EXPECT_DOUBLE_EQ(objects["pit"].height_m, 0.5);
  EXPECT_FALSE(objects["low"].in_range);
  EXPECT_EQ(objects["low"].region_pixels, (std::array<int, 3>{0, 0, 0}));
  EXPECT_GT(objects["standing"].region_pixels[1], 0);
  EXPECT_EQ(objects["standing"].kind, "box");
  ASSERT_TRUE(objects.count("hanging"));
  EXPECT_TRUE(objects["hanging"].hanging);
  EXPECT_DOUBLE_EQ(objects["hanging"].height_m, 0.8);
  EXPECT_EQ(objects.count("high"), 0u);  // above the view at 45 deg tilt
  // A smaller alarm range leaves the box out.
  Renderer near(
      still("truth: {alarm_range_m: 0.5}\nobjects:\n"
            "  - {kind: box, position: [0, 1.3], size: [0.4, 0.4, 0.5]}\n"));
  SimFrame fn;
  near.render(0, fn);
  EXPECT_FALSE(fn.truth.region_alarm[1]);
  EXPECT_DOUBLE_EQ(fn.truth.region_hazard_fraction[1], 0.0);
  EXPECT_TRUE(fn.truth.centre_distance_m.has_value() == false);
}

TEST(SimScene, CentreDistanceOfAFrontoParallelFace) {
  Renderer r(
      still("rig: {tilt_deg: 0}\ntruth: {alarm_range_m: 3.5}\nobjects:\n"
            "  - {kind: box, position: [0, 3.2], size: [2.0, 0.4, 2.0]}\n"));
  SimFrame f;
  r.render(0, f);
  ASSERT_TRUE(f.truth.centre_distance_m.has_value());
  EXPECT_NEAR(*f.truth.centre_distance_m, 3.0, 1e-5);  // from the float disparity
  EXPECT_TRUE(f.truth.region_alarm[1]);
  EXPECT_NEAR(f.truth.region_hazard_fraction[1], 1.0, 1e-12);  // the face fills the region
}

TEST(SimScene, CentreDistanceIsHorizontalUnderPitchRollAndYaw) {
  // A wall across the path (its face 1.35 m ahead), seen by the 45-degree rig with the head
  // pitched, rolled and turned: the nearest point of the face is 1.35 m from the feet whatever the
  // head does, while its depth along the axis changes.
  for (const char* head : {"", ", pitch_deg: -8", ", roll_deg: 6", ", yaw_amplitude_deg: 10"}) {
    Renderer r(
        still("objects:\n"
              "  - {kind: wall, from: [-3, 1.4], to: [3, 1.4], height_m: 2, thickness_m: 0.1}\n",
              head));
    SimFrame f;
    r.render(2, f);
    ASSERT_TRUE(f.truth.centre_distance_m.has_value()) << head;
    EXPECT_NEAR(*f.truth.centre_distance_m, 1.35, 0.01) << head;
    EXPECT_NEAR(f.truth.camera_height_m, 1.6, 1e-9);
  }
}

TEST(SimScene, SkyIsFar) {
  Renderer r(still("rig: {tilt_deg: -20}\n"));
  SimFrame f;
  r.render(0, f);
  EXPECT_EQ(f.labels.at<std::uint8_t>(0, 160), static_cast<int>(TruthLabel::kFar));
  EXPECT_EQ(f.disparity_words.at<std::uint16_t>(0, 160), 0);
  EXPECT_EQ(f.disparity.at<float>(0, 160), 0.0f);
}

TEST(SimScene, StairsDescendStepByStep) {
  Renderer r(
      still("objects:\n  - {kind: stairs, position: [0, 1.0], width_m: 2, steps: 4, "
            "rise_m: 0.2, run_m: 0.3, landing_m: 2}\n"));
  SimFrame f;
  r.render(0, f);
  // Looking straight down the image centre column, the stairs' depth below the ground grows
  // with the distance; check the floors: disparity of a plane at height -k*0.2.
  const ground::CameraGeometry g = r.geometry();
  int floors_seen = 0;
  for (int k = 1; k <= 4; ++k) {
    ground::CameraGeometry lowered = g;
    lowered.height_m = g.height_m + 0.2 * k;
    const ground::GroundLine line = ground::nominal_ground_line(lowered);
    for (int v = 0; v < g.height; ++v) {
      if (std::abs(f.disparity.at<float>(v, 160) - line.at(v)) < 1e-4 &&
          f.object_ids.at<std::uint16_t>(v, 160) == 1) {
        ++floors_seen;
        break;
      }
    }
  }
  EXPECT_GE(floors_seen, 3);
}

// Scenario-file errors: one line naming the key.
void expect_error(const std::string& text, const std::string& needle) {
  try {
    parse_scenario(text, "bad.yaml");
    FAIL() << "no error for: " << text;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(needle), std::string::npos) << m;
    EXPECT_NE(m.find("bad.yaml"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(SimScenario, ErrorsNameTheKey) {
  expect_error("fps: 20\nfrobnicate: 1\n", "'frobnicate' is not a known key");
  expect_error("fps: -3\n", "'fps' = -3 is out of range");
  expect_error("fps: fast\n", "'fps' = 'fast' is not a number");
  expect_error("rig: [1, 2]\n", "'rig' must be a map");
  expect_error("rig: {tilt_deg: 100}\n", "'rig.tilt_deg'");
  expect_error("objects:\n  - {kind: box, position: [0, 1]}\n", "'objects[0].size' is required");
  expect_error("objects:\n  - {kind: box, position: [0, 1], size: [1, 1]}\n",
               "'objects[0].size' must be a list of 3 numbers");
  expect_error("objects:\n  - {kind: blob, position: [0, 1]}\n", "'objects[0].kind' = 'blob'");
  expect_error("objects:\n  - {kind: pole, position: [0, 1], colour: red}\n",
               "'objects[0].colour' is not a known key");
  expect_error("ground: {texture: marble}\n", "'ground.texture' = 'marble'");
  expect_error("frames: 2.5\n", "'frames' = '2.5' is not an integer");
  expect_error("frames: 10\nduration_s: 3\n", "'frames'");
  expect_error("motion: {path: [[0, 1], [2]]}\n", "'motion.path[1]'");
  expect_error(
      "objects:\n  - {kind: box, name: a, position: [0, 1], size: [1, 1, 1]}\n"
      "  - {kind: box, name: a, position: [0, 2], size: [1, 1, 1]}\n",
      "'objects[1].name' = 'a' is used twice");
  expect_error("rig: {calibration: /nonexistent/calib.yaml}\n", "'rig.calibration'");
  expect_error("seed: [1]\n", "'seed'");
  expect_error("a: [\n", "not valid YAML");
}

TEST(SimScenario, MissingFileAndDefaults) {
  try {
    load_scenario("/nonexistent/scenario.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml"), std::string::npos);
  }
  const Scenario s = parse_scenario("duration_s: 2\nfps: 25\n", "dir/walk.yaml");
  EXPECT_EQ(s.name, "walk");
  EXPECT_EQ(s.frames, 50);
  EXPECT_EQ(s.rig.width, 320);
  EXPECT_NEAR(s.rig.baseline_m, 0.0602, 1e-4);
}

TEST(SimScenario, RigFromTheDefaultCalibration) {
  const std::string calib = std::string(GLASSES_CALIB_DEFAULT_DIR) + "/glasses-320x240.yaml";
  const Scenario s = parse_scenario(fmt::format("rig: {{calibration: '{}'}}\n", calib), "x.yaml");
  const Scenario d = parse_scenario("name: d\n", "x.yaml");
  EXPECT_NEAR(s.rig.focal_px, d.rig.focal_px, 1e-9);
  EXPECT_NEAR(s.rig.cx, d.rig.cx, 1e-9);
  EXPECT_NEAR(s.rig.cy, d.rig.cy, 1e-9);
  EXPECT_NEAR(s.rig.baseline_m, d.rig.baseline_m, 1e-12);
  EXPECT_NEAR(s.rig.height_m, d.rig.height_m, 1e-12);
  EXPECT_NEAR(s.rig.tilt_deg, d.rig.tilt_deg, 1e-12);
}

TEST(SimScenario, StandardScenariosLoadAndRender) {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(GLASSES_SCENARIO_DIR)) {
    if (e.path().extension() != ".yaml") continue;
    Renderer r(load_scenario(e.path().string()));
    SimFrame f;
    r.render(r.frame_count() / 2, f);
    EXPECT_EQ(f.left.size(), cv::Size(320, 240)) << e.path();
    EXPECT_GT(cv::norm(f.left, cv::NORM_L1), 0) << e.path();
    if (e.path().stem().string().rfind("free_walk", 0) == 0) {
      EXPECT_GE(r.frame_count(), 1200);
      EXPECT_TRUE(r.scenario().objects.empty());
    }
    ++count;
  }
  EXPECT_EQ(count, 13);  // the eleven standard walks and the two sweep walks (sweep_*.yaml)
}

}  // namespace
}  // namespace glasses::sim

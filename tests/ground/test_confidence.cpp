// SPDX-License-Identifier: Apache-2.0
// The per-pixel confidence (DisparityConfidence) and its use in the obstacle map: untrusted
// disparities and unexplained invalid near-field areas become kUnknown, real obstacles stay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <opencv2/core.hpp>

#include "glasses/ground/confidence.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/ground/obstacle.hpp"
#include "glasses/ground/synthetic.hpp"
#include "glasses/ground/vdisparity.hpp"
#include "glasses/stereo/error.hpp"
#include "reference_rules.hpp"

namespace glasses::ground {
namespace {

constexpr auto kObs = static_cast<std::uint8_t>(Label::kObstacle);
constexpr auto kDrop = static_cast<std::uint8_t>(Label::kDropOff);
constexpr auto kUnk = static_cast<std::uint8_t>(Label::kUnknown);
constexpr auto kGnd = static_cast<std::uint8_t>(Label::kGround);

using test_reference::reference_confidence;

TEST(DisparityConfidence, MatchesTheDefinitionPixelByPixel) {
  cv::Mat d(37, 53, CV_16UC1);
  cv::RNG rng(7);
  const std::uint16_t values[] = {0, 80, 81, 82, 83, 90, 120, kOutsideWord};
  for (int v = 0; v < d.rows; ++v) {
    for (int u = 0; u < d.cols; ++u) d.at<std::uint16_t>(v, u) = values[rng.uniform(0, 8)];
  }
  DisparityConfidence conf;
  cv::Mat c;
  for (const SupportWindow w :
       {SupportWindow{1, 1, 0, 0.0}, SupportWindow{4, 2, 2, 0.0}, SupportWindow{3, 1, 1, 0.3},
        SupportWindow{6, 3, 8, 0.0}, SupportWindow{4, 2, 8, 2.6}}) {
    const int row_begin = 5;
    conf.compute(d, row_begin, w, c);
    ASSERT_EQ(c.type(), CV_8UC1);
    ASSERT_EQ(c.size(), d.size());
    int mismatches = 0;
    for (int v = 0; v < d.rows; ++v) {
      for (int u = 0; u < d.cols; ++u) {
        const std::uint8_t want = v < row_begin ? 0 : reference_confidence(d, u, v, w);
        mismatches += c.at<std::uint8_t>(v, u) != want;
      }
    }
    EXPECT_EQ(mismatches, 0) << w.radius_px << "/" << w.step_px << "/" << w.tolerance_words << "/"
                             << w.row_slope_words;
  }
}

TEST(DisparityConfidence, PairwiseCountsMatchTheDefinitionOnLargeFrames) {
  // Frames of the two sensor sizes with the engines' kind of words (a sloped surface with noise,
  // holes, outside corners of a rotation), the default window and the glasses' row slope, from
  // several first rows; and words next to kOutsideWord, which take the sample-by-sample path.
  cv::RNG rng(5);
  DisparityConfidence conf;
  cv::Mat c;
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(752, 480)}) {
    cv::Mat d(size, CV_16UC1);
    for (int v = 0; v < d.rows; ++v) {
      for (int u = 0; u < d.cols; ++u) {
        const int r = rng.uniform(0, 100);
        const int word = 8 * (10 + v / 8) + rng.uniform(-12, 13);
        d.at<std::uint16_t>(v, u) =
            r < 8 ? 0 : (r < 11 || u + v < 40 ? kOutsideWord : static_cast<std::uint16_t>(word));
      }
    }
    for (const SupportWindow w : {SupportWindow{4, 2, 8, 0.22}, SupportWindow{3, 1, 4, 0.0}}) {
      for (const int row_begin : {0, 3, d.rows / 2, d.rows - 2}) {
        conf.compute(d, row_begin, w, c);
        int mismatches = 0;
        for (int v = 0; v < d.rows; ++v) {
          for (int u = 0; u < d.cols; ++u) {
            mismatches +=
                c.at<std::uint8_t>(v, u) != (v < row_begin ? 0 : reference_confidence(d, u, v, w));
          }
        }
        EXPECT_EQ(mismatches, 0) << size << " from row " << row_begin;
      }
    }
  }
  cv::Mat high(23, 31, CV_16UC1);
  const std::uint16_t values[] = {0, 0xFFF0, 0xFFF8, 0xFFFC, 0xFFFE, kOutsideWord, 300};
  for (int v = 0; v < high.rows; ++v) {
    for (int u = 0; u < high.cols; ++u) high.at<std::uint16_t>(v, u) = values[rng.uniform(0, 7)];
  }
  const SupportWindow w{2, 1, 8, 0.0};
  conf.compute(high, 4, w, c);
  int mismatches = 0;
  for (int v = 4; v < high.rows; ++v) {
    for (int u = 0; u < high.cols; ++u)
      mismatches += c.at<std::uint8_t>(v, u) != reference_confidence(high, u, v, w);
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(DisparityConfidence, SurfaceIsTrustedScatterIsNot) {
  cv::Mat d(60, 80, CV_16UC1);
  // A slanted plane (one word per 4 rows) on the left, scattered matches among holes on the right,
  // the frame's outside (roll rotation) in the top-left corner.
  cv::RNG rng(3);
  for (int v = 0; v < d.rows; ++v) {
    for (int u = 0; u < d.cols; ++u) {
      std::uint16_t w = static_cast<std::uint16_t>(60 + v / 4);
      if (u >= 40)
        w = rng.uniform(0, 2) == 0 ? 0 : static_cast<std::uint16_t>(rng.uniform(20, 120));
      if (u < 10 && v < 10) w = kOutsideWord;
      d.at<std::uint16_t>(v, u) = w;
    }
  }
  DisparityConfidence conf;
  cv::Mat c;
  conf.compute(d, 0, SupportWindow{}, c);
  // Plane pixels are fully supported, also next to the outside corner (it does not count).
  EXPECT_EQ(c.at<std::uint8_t>(30, 20), 255);
  EXPECT_EQ(c.at<std::uint8_t>(10, 5), 255);
  EXPECT_EQ(c.at<std::uint8_t>(5, 10), 255);
  EXPECT_EQ(c.at<std::uint8_t>(5, 5), 0);  // outside
  // Scatter (+-6 px, wrong matches among holes): at least 90 % of the valid pixels below the
  // default min_support (0.5, 128).
  int scattered = 0, low = 0;
  for (int v = 0; v < d.rows; ++v) {
    for (int u = 46; u < d.cols; ++u) {
      if (d.at<std::uint16_t>(v, u) == 0) continue;
      ++scattered;
      low += c.at<std::uint8_t>(v, u) < 128;
    }
  }
  EXPECT_GT(scattered, 500);
  EXPECT_GT(low, scattered * 90 / 100);
}

/// Share of the valid pixels of rows [8, rows - 8) and columns [8, cols - 8) whose confidence is
/// at least the default min_support (0.5).
double trusted_share(const cv::Mat& d, const cv::Mat& c) {
  int valid = 0, trusted = 0;
  for (int v = 8; v < d.rows - 8; ++v) {
    for (int u = 8; u < d.cols - 8; ++u) {
      if (d.at<std::uint16_t>(v, u) == 0) continue;
      ++valid;
      trusted += c.at<std::uint8_t>(v, u) >= 128;
    }
  }
  return valid > 0 ? double(trusted) / valid : 0.0;
}

TEST(DisparityConfidence, SurfaceWithTheEnginesSubPixelNoiseIsTrusted) {
  // A surface with the error of right matches on the walks (within +-0.6 px, docs/ground.md
  // "Confidence") and 3 % holes: trusted. The former 0.25 px tolerance over the in-frame samples
  // (SupportWindow{4, 2, 2}, min_support 0.5) left most of it untrusted.
  cv::Mat d(60, 80, CV_16UC1);
  cv::RNG rng(5);
  for (int v = 0; v < d.rows; ++v) {
    for (int u = 0; u < d.cols; ++u) {
      const int w = 80 + v / 4 + rng.uniform(-5, 6);
      d.at<std::uint16_t>(v, u) = rng.uniform(0.0, 1.0) < 0.03 ? 0 : static_cast<std::uint16_t>(w);
    }
  }
  DisparityConfidence conf;
  cv::Mat c;
  conf.compute(d, 0, SupportWindow{}, c);
  EXPECT_GT(trusted_share(d, c), 0.97);
  conf.compute(d, 0, SupportWindow{4, 2, 2, 0.0}, c);
  EXPECT_LT(trusted_share(d, c), 0.5);  // what the tolerance of 0.25 px did
}

TEST(DisparityConfidence, SparseSteepSurfaceIsTrustedWithTheRowSlope) {
  // LiDAR-like ground truth of a road seen by a long lens (KITTI: 0.33 px per row): every second
  // row valid, in those rows every second pixel, staggered, so that a window's valid samples lie
  // on its own row and 4 rows above and below (1.3 px away). Holes do not lower the support, and
  // the row slope keeps the samples 4 rows away agreeing.
  cv::Mat d(60, 80, CV_16UC1, cv::Scalar(0));
  for (int v = 0; v < d.rows; v += 2) {
    for (int u = (v / 2) % 2; u < d.cols; u += 2) {
      d.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(8 * (20 + 0.33 * v)));
    }
  }
  DisparityConfidence conf;
  cv::Mat c;
  SupportWindow win;
  win.row_slope_words = 8 * 0.33;
  conf.compute(d, 0, win, c);
  EXPECT_GT(trusted_share(d, c), 0.99);
  win.row_slope_words = 0;  // without the slope the rows 4 apart disagree
  conf.compute(d, 0, win, c);
  EXPECT_LT(trusted_share(d, c), 0.1);
}

TEST(DisparityConfidence, IsolatedPixelAmongHolesIsNotTrusted) {
  // A stray match on a plain floor: p and one disagreeing neighbour among holes. Without the floor
  // of kMinSupportSamples in the denominator its support would be 1 of 2, the threshold.
  cv::Mat d(40, 40, CV_16UC1, cv::Scalar(0));
  d.at<std::uint16_t>(20, 20) = 100;
  d.at<std::uint16_t>(20, 22) = 140;
  DisparityConfidence conf;
  cv::Mat c;
  conf.compute(d, 0, SupportWindow{}, c);
  EXPECT_EQ(c.at<std::uint8_t>(20, 20),
            static_cast<std::uint8_t>(255.0f / kMinSupportSamples + 0.5f));
  EXPECT_LT(c.at<std::uint8_t>(20, 20), 128);
  d.at<std::uint16_t>(20, 22) = 100;
  d.at<std::uint16_t>(22, 20) = 100;
  d.at<std::uint16_t>(22, 22) = 100;  // four agreeing valid samples: a small surface
  conf.compute(d, 0, SupportWindow{}, c);
  EXPECT_EQ(c.at<std::uint8_t>(20, 20), 255);
}

TEST(DisparityConfidence, RejectsBadInput) {
  DisparityConfidence conf;
  cv::Mat c;
  cv::Mat wrong(10, 10, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(conf.compute(wrong, 0, SupportWindow{}, c), Error);
  cv::Mat d(10, 10, CV_16UC1, cv::Scalar(80));
  EXPECT_THROW(conf.compute(d, 0, SupportWindow{0, 1, 2}, c), Error);
  EXPECT_THROW(conf.compute(d, 0, SupportWindow{2, 3, 2}, c), Error);
  EXPECT_THROW(conf.compute(d, 0, SupportWindow{16, 1, 2}, c), Error);  // 33 x 33 samples
}

struct Counts {
  int obstacle = 0, drop = 0, unknown = 0, ground = 0;
};

Counts count(const cv::Mat& labels, const cv::Rect& r) {
  Counts c;
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) {
      const std::uint8_t l = labels.at<std::uint8_t>(v, u);
      c.obstacle += l == kObs;
      c.drop += l == kDrop;
      c.unknown += l == kUnk;
      c.ground += l == kGnd;
    }
  }
  return c;
}

/// Weak texture: in `patch`, 60 % of the pixels invalid, the others wrong matches scattered
/// +-3 px around the ground (what the engines give on low-contrast, noisy ground).
void add_wrong_matches(cv::Mat& disp, const cv::Rect& patch, std::uint64_t seed) {
  cv::RNG rng(seed);
  for (int v = patch.y; v < patch.y + patch.height; ++v) {
    for (int u = patch.x; u < patch.x + patch.width; ++u) {
      std::uint16_t& w = disp.at<std::uint16_t>(v, u);
      if (rng.uniform(0.0, 1.0) < 0.6) {
        w = 0;
      } else {
        w = static_cast<std::uint16_t>(std::max(8, int(w) + rng.uniform(-24, 25)));
      }
    }
  }
}

// The confidence is off by default (ObstacleConfig); these tests switch it on with the setting
// measured in docs/ground.md, "Confidence".
ObstacleConfig with_confidence() {
  ObstacleConfig cfg;
  cfg.support_radius_px = 4;
  cfg.invalid_ground_fraction = 0.5;
  return cfg;
}

TEST(ObstacleMapperConfidence, WrongMatchesBecomeUnknownABoxStaysAnObstacle) {
  const CameraGeometry g = synthetic::glasses_geometry();
  synthetic::Scene scene;
  scene.noise_px = 0.05;
  scene.boxes.push_back(synthetic::Box{-0.55, -0.25, 1.3, 1.5, 0.0, 0.15});  // a 0.15 m box
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  const cv::Rect patch(180, 150, 100, 80);
  add_wrong_matches(disp, patch, 11);
  const GroundLine line = nominal_ground_line(g);
  ObstacleMapper mapper(g, 513);
  ObstacleMap on, off;
  const ObstacleConfig cfg = with_confidence();
  mapper.build(disp, 120, line, g.height_m, cfg, on);
  ObstacleConfig before = cfg;
  before.support_radius_px = 0;
  before.invalid_ground_fraction = 0;
  mapper.build(disp, 120, line, g.height_m, before, off);

  // Without the confidence the wrong matches leave hazard blobs (and mostly invalid blocks become
  // obstacles): the failure this guards against.
  const Counts was = count(off.labels, patch);
  EXPECT_GT(was.obstacle + was.drop, 1000);
  const Counts now = count(on.labels, patch);
  EXPECT_EQ(now.obstacle + now.drop, 0);
  EXPECT_GT(now.unknown, patch.area() * 9 / 10);

  // The box's face is a coherent surface: still an obstacle.
  int box_obstacle = 0;
  for (int v = 120; v < g.height; ++v) {
    for (int u = 0; u < 150; ++u) box_obstacle += on.labels.at<std::uint8_t>(v, u) == kObs;
  }
  int box_before = 0;
  for (int v = 120; v < g.height; ++v) {
    for (int u = 0; u < 150; ++u) box_before += off.labels.at<std::uint8_t>(v, u) == kObs;
  }
  EXPECT_GT(box_obstacle, 200);
  EXPECT_GT(box_obstacle, box_before * 8 / 10);
  // The clean ground keeps its labels and a full confidence.
  EXPECT_EQ(count(on.labels, cv::Rect(160, 125, 140, 20)).ground, 140 * 20);
  ASSERT_EQ(on.confidence.type(), CV_8UC1);
  EXPECT_EQ(on.confidence.at<std::uint8_t>(135, 200), 255);
  EXPECT_EQ(on.confidence.at<std::uint8_t>(100, 200), 0);  // above the region
  EXPECT_TRUE(off.confidence.empty());
}

TEST(ObstacleMapperConfidence, InvalidNearFieldIsAnObstacleOnlyWhereTheGroundEndsBelowIt) {
  const CameraGeometry g = synthetic::glasses_geometry();
  synthetic::Scene flat;
  flat.noise_px = 0.05;
  cv::Mat ground;
  synthetic::render(g, flat, ground);
  const GroundLine line = nominal_ground_line(g);
  ObstacleMapper mapper(g, 513);
  const ObstacleConfig cfg = with_confidence();
  ObstacleMap map;

  // A plain floor: the near field invalid down to the bottom of the image, nothing nearer.
  cv::Mat plain = ground.clone();
  plain(cv::Rect(0, 170, g.width, g.height - 170)).setTo(0);
  mapper.build(plain, 120, line, g.height_m, cfg, map);
  const Counts floor = count(map.labels, cv::Rect(0, 170, g.width, g.height - 170));
  EXPECT_EQ(floor.obstacle, 0);
  EXPECT_EQ(floor.unknown, g.width * (g.height - 170));
  // The former rule made all of it an obstacle.
  ObstacleConfig before = cfg;
  before.invalid_ground_fraction = 0;
  mapper.build(plain, 120, line, g.height_m, before, map);
  EXPECT_GT(count(map.labels, cv::Rect(0, 176, g.width, 64)).obstacle, g.width * 60);

  // A close uniform object standing on the seen ground (or the far side of a drop-off): invalid
  // rows 150..209 in columns 100..219, trusted ground below them.
  cv::Mat object = ground.clone();
  object(cv::Rect(100, 150, 120, 60)).setTo(0);
  mapper.build(object, 120, line, g.height_m, cfg, map);
  const Counts face = count(map.labels, cv::Rect(112, 160, 96, 48));
  EXPECT_EQ(face.obstacle, 96 * 48);
  // The ground beside it stays ground.
  EXPECT_EQ(count(map.labels, cv::Rect(240, 150, 60, 60)).ground, 60 * 60);
}

TEST(ObstacleMapperConfidence, DetectorKeepsAFlatNoisyGroundClean) {
  // Whole detector with the confidence on, on a textured ground with the engines' usual sub-pixel
  // noise and dropout: the confidence must not turn good ground into unknown.
  const CameraGeometry g = synthetic::glasses_geometry();
  synthetic::Scene scene;
  scene.noise_px = 0.1;
  scene.dropout = 0.02;
  cv::Mat disp;
  synthetic::render(g, scene, disp);
  GroundConfig config;
  config.obstacle = with_confidence();
  GroundDetector det(g, config);
  ObstacleMap map;
  ASSERT_TRUE(det.process(disp, map).found);
  const Counts c = count(map.labels, cv::Rect(20, 125, 280, 110));
  EXPECT_EQ(c.obstacle + c.drop, 0);
  EXPECT_LT(c.unknown, 280 * 110 / 20);  // < 5 %
}

TEST(ObstacleMapperConfidence, ConfigKeysAreChecked) {
  GroundConfig c;
  c.obstacle = with_confidence();
  c.obstacle.support_step_px = 5;
  ASSERT_TRUE(c.validate().has_value());
  EXPECT_EQ(c.validate()->key, "obstacle.support_step_px");
  EXPECT_EQ(c.validate()->allowed, "[1, 4]");
  c = GroundConfig{};
  c.obstacle.support_radius_px = 16;
  c.obstacle.support_step_px = 2;
  EXPECT_EQ(c.validate()->key, "obstacle.support_step_px");  // 17 x 17 samples
  c.obstacle.support_step_px = 3;
  EXPECT_FALSE(c.validate().has_value());
  c = GroundConfig{};
  c.obstacle = with_confidence();
  c.obstacle.min_support = 1.5;
  EXPECT_EQ(c.validate()->key, "obstacle.min_support");
  c = GroundConfig{};
  c.obstacle.support_radius_px = 0;  // off: the step is not used
  c.obstacle.support_step_px = 9;
  EXPECT_FALSE(c.validate().has_value());
  c.obstacle.invalid_ground_fraction = -0.1;
  EXPECT_EQ(c.validate()->key, "obstacle.invalid_ground_fraction");
}

}  // namespace
}  // namespace glasses::ground

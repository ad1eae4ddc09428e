// SPDX-License-Identifier: Apache-2.0
// The ground stage's SIMD kernels (host/ground/src/ground_kernels.cpp) against their scalar
// definitions, on every Highway target this CPU supports (hwy::SetSupportedTargetsForTest), on
// random words and on synthetic frames of the glasses (rolled, noisy, with holes and boxes).
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "glasses/ground/confidence.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/ground/kernels.hpp"
#include "glasses/ground/obstacle.hpp"
#include "glasses/ground/roll.hpp"
#include "glasses/ground/synthetic.hpp"
#include "glasses/ground/vdisparity.hpp"
#include "ground_kernels.hpp"
#include "reference_rules.hpp"

namespace glasses::ground {
namespace {

/// Restores the real CPU targets when a test ends (also on failure).
struct TargetGuard {
  ~TargetGuard() { hwy::SetSupportedTargetsForTest(0); }
};

/// Runs check(target name) on every target; fails when the dispatch does not switch.
template <class Check>
void on_every_target(Check&& check) {
  TargetGuard guard;
  const std::vector<std::int64_t> targets = kernel_targets();
  ASSERT_FALSE(targets.empty());
  for (const std::int64_t target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    ASSERT_STREQ(kernel_target(), hwy::TargetName(target));
    SCOPED_TRACE(hwy::TargetName(target));
    check();
  }
}

using test_reference::reference_confidence;
using test_reference::reference_rotation;

/// Words like the engines': a sloped surface with noise, holes, a rotation's outside corner.
cv::Mat engine_like_words(cv::Size size, cv::RNG& rng) {
  cv::Mat d(size, CV_16UC1);
  for (int v = 0; v < d.rows; ++v) {
    for (int u = 0; u < d.cols; ++u) {
      const int r = rng.uniform(0, 100);
      const int word = 8 * (10 + v / 8) + rng.uniform(-12, 13);
      d.at<std::uint16_t>(v, u) =
          r < 8 ? 0 : (r < 11 || u + v < 40 ? kOutsideWord : static_cast<std::uint16_t>(word));
    }
  }
  return d;
}

TEST(GroundKernels, ConfidenceIsTheDefinitionOnEveryTarget) {
  cv::RNG rng(3);
  // Widths that are no multiple of any vector size, the two sensor sizes' widths, short frames.
  std::vector<cv::Mat> frames;
  for (const cv::Size size : {cv::Size(752, 40), cv::Size(97, 61), cv::Size(33, 19)}) {
    frames.push_back(engine_like_words(size, rng));
  }
  cv::Mat scatter(45, 71, CV_16UC1);
  const std::uint16_t values[] = {0, 1, 80, 81, 83, 88, 120, 500, kOutsideWord};
  for (int v = 0; v < scatter.rows; ++v) {
    for (int u = 0; u < scatter.cols; ++u)
      scatter.at<std::uint16_t>(v, u) = values[rng.uniform(0, 9)];
  }
  frames.push_back(scatter);
  on_every_target([&] {
    DisparityConfidence conf;
    cv::Mat c;
    for (const cv::Mat& d : frames) {
      for (const SupportWindow w : {SupportWindow{4, 2, 8, 0.22}, SupportWindow{1, 1, 0, 0.0},
                                    SupportWindow{3, 1, 2, 0.3}, SupportWindow{6, 3, 8, 2.6}}) {
        for (const int row_begin : {0, 4, d.rows - 1}) {
          conf.compute(d, row_begin, w, c);
          int mismatches = 0;
          for (int v = 0; v < d.rows; ++v) {
            for (int u = 0; u < d.cols; ++u) {
              mismatches += c.at<std::uint8_t>(v, u) !=
                            (v < row_begin ? 0 : reference_confidence(d, u, v, w));
            }
          }
          EXPECT_EQ(mismatches, 0) << d.size() << " window " << w.radius_px << "/" << w.step_px
                                   << "/" << w.tolerance_words << " from row " << row_begin;
        }
      }
    }
  });
}

TEST(GroundKernels, LabelRowIsTheScalarRuleOnEveryTarget) {
  cv::RNG rng(4);
  constexpr int kWidth = 301;
  std::vector<std::uint16_t> words(kWidth);
  std::vector<std::uint8_t> conf(kWidth), got(kWidth);
  const std::uint16_t special[] = {0, 1, kOutsideWord, 0xFFFE, 79, 80, 81, 120, 121, 122};
  on_every_target([&] {
    for (int trial = 0; trial < 200; ++trial) {
      for (int u = 0; u < kWidth; ++u) {
        words[u] = rng.uniform(0, 3) == 0 ? special[rng.uniform(0, 10)]
                                          : static_cast<std::uint16_t>(rng.uniform(0, 400));
        conf[u] = static_cast<std::uint8_t>(rng.uniform(0, 256));
      }
      const std::uint16_t thresholds[] = {0, 1, 80, 121, 0xFFFE, 0xFFFF};
      const auto ow = rng.uniform(0, 2) ? static_cast<std::uint16_t>(rng.uniform(0, 400))
                                        : thresholds[rng.uniform(0, 6)];
      const auto dw = rng.uniform(0, 2) ? static_cast<std::uint16_t>(rng.uniform(0, 400))
                                        : thresholds[rng.uniform(0, 6)];
      const auto mc = static_cast<std::uint8_t>(rng.uniform(0, 3) == 0 ? 0 : rng.uniform(0, 256));
      const int w = rng.uniform(0, kWidth + 1);
      kernels::label_row(words.data(), conf.data(), got.data(), w, ow, dw, mc);
      for (int u = 0; u < w; ++u) {
        const std::uint16_t x = words[u];
        auto want = static_cast<std::uint8_t>(x > ow ? Label::kObstacle : Label::kGround);
        want = x < dw ? static_cast<std::uint8_t>(Label::kDropOff) : want;
        want = x == 0 || conf[u] < mc ? static_cast<std::uint8_t>(Label::kUnknown) : want;
        want = x == kOutsideWord ? static_cast<std::uint8_t>(Label::kOutside) : want;
        ASSERT_EQ(got[u], want) << "column " << u << " of " << w << ", word " << x << " ow " << ow
                                << " dw " << dw << " conf " << int(conf[u]) << "/" << int(mc);
      }
    }
  });
}

TEST(GroundKernels, DepthRowIsTheTableOnEveryTarget) {
  cv::RNG rng(5);
  constexpr int kWidth = 263, kTable = 513;
  std::vector<float> lut(kTable, 0.0f), got(kWidth);
  for (int w = 1; w < kTable; ++w) lut[w] = static_cast<float>(8.0 * 260 * 0.06 / w);
  const float fb8 = static_cast<float>(8.0 * 260 * 0.06);
  std::vector<std::uint16_t> words(kWidth);
  on_every_target([&] {
    for (int trial = 0; trial < 100; ++trial) {
      const int rare = rng.uniform(0, 4);  // some rows without words beyond the table
      for (int u = 0; u < kWidth; ++u) {
        const int r = rng.uniform(0, 100);
        words[u] = static_cast<std::uint16_t>(
            r < rare ? kOutsideWord
                     : (r < 2 * rare ? rng.uniform(kTable, 0xFFFF) : rng.uniform(0, kTable)));
      }
      const int w = rng.uniform(0, kWidth + 1);
      kernels::depth_row(words.data(), got.data(), w, lut.data(), kTable, fb8);
      for (int u = 0; u < w; ++u) {
        const int x = words[u];
        const float want =
            x < kTable ? lut[x] : (x == kOutsideWord ? 0.0f : fb8 / static_cast<float>(x));
        ASSERT_EQ(std::memcmp(&got[u], &want, sizeof(float)), 0) << "column " << u << " word " << x;
      }
    }
  });
}

TEST(GroundKernels, RotationIsThePixelByPixelMappingOnEveryTarget) {
  cv::RNG rng(6);
  // A frame inside a larger buffer (stride > width) too, whose last word is read at some angles.
  cv::Mat big(500, 800, CV_16UC1);
  rng.fill(big, cv::RNG::UNIFORM, 0, 0x10000);
  std::vector<cv::Mat> sources = {big(cv::Rect(48, 20, 752, 480)), big(cv::Rect(0, 0, 320, 240)),
                                  big(cv::Rect(800 - 67, 500 - 131, 67, 131)).clone()};
  on_every_target([&] {
    for (const cv::Mat& src : sources) {
      cv::Mat want(src.size(), CV_16UC1), got(src.size(), CV_16UC1);
      for (const double deg : {0.0, 1.7, -4.0, 10.0, -19.5, 45.0, 90.0, -135.0, 180.0}) {
        const double cx = src.cols / 2.0 - 0.5 + rng.uniform(-9.0, 9.0);
        const double cy = src.rows / 2.0 - 0.5 + rng.uniform(-9.0, 9.0);
        reference_rotation(src, want, deg * std::numbers::pi / 180, cx, cy);
        rotate_disparity(src, got, deg * std::numbers::pi / 180, cx, cy, 0);
        EXPECT_EQ(cv::countNonZero(got != want), 0) << src.size() << " " << deg << " deg";
      }
    }
  });
}

TEST(GroundKernels, BandRowsAreTheScalarSumsOnEveryTarget) {
  cv::RNG rng(7);
  cv::Mat big(90, 400, CV_16UC1);
  const cv::Mat frame = big(cv::Rect(3, 0, 389, 90));
  std::vector<std::int32_t> sum(389), count(389), want_sum(389), want_count(389);
  on_every_target([&] {
    for (int trial = 0; trial < 20; ++trial) {
      for (int v = 0; v < big.rows; ++v) {
        for (int u = 0; u < big.cols; ++u) {
          big.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(
              rng.uniform(0, 10) == 0 ? (rng.uniform(0, 2) ? 0 : kOutsideWord)
                                      : rng.uniform(70, 110));
        }
      }
      const int lo = rng.uniform(-5, 100);
      const auto span = static_cast<unsigned>(rng.uniform(0, 12));
      const int v0 = rng.uniform(0, 40), v1 = rng.uniform(v0, 91);
      for (int u = 0; u < frame.cols; ++u) {
        sum[u] = want_sum[u] = rng.uniform(0, 1000);
        count[u] = want_count[u] = rng.uniform(0, 100);
        for (int v = v0; v < v1; ++v) {
          if (static_cast<unsigned>(frame.at<std::uint16_t>(v, u) - lo) <= span) {
            want_sum[u] += v;
            ++want_count[u];
          }
        }
      }
      kernels::band_rows(frame.ptr<std::uint16_t>(0), static_cast<std::ptrdiff_t>(frame.step1()),
                         v0, v1, frame.cols, lo, span, sum.data(), count.data());
      ASSERT_EQ(sum, want_sum) << "lo " << lo << " span " << span << " rows " << v0 << ".." << v1;
      ASSERT_EQ(count, want_count);
    }
  });
}

TEST(GroundKernels, WindowCountIsTheByteSumTestOnEveryTarget) {
  cv::RNG rng(8);
  constexpr int kWidth = 811;
  std::vector<std::uint8_t> data(kernels::kMaxWindowRows * kWidth + 40), got(kWidth);
  on_every_target([&] {
    for (int trial = 0; trial < 100; ++trial) {
      for (auto& b : data)
        b = static_cast<std::uint8_t>(rng.uniform(0, 3) ? rng.uniform(0, 2) : rng.uniform(0, 256));
      const int count = rng.uniform(1, kernels::kMaxWindowRows + 1);
      const bool along_a_row = rng.uniform(0, 2) == 0;  // shifted pointers into one row
      std::vector<const std::uint8_t*> rows;
      for (int k = 0; k < count; ++k) {
        rows.push_back(data.data() + (along_a_row ? k : k * kWidth));
      }
      const auto need = static_cast<std::uint8_t>(rng.uniform(0, 256));
      const int w = rng.uniform(0, kWidth + 1);
      kernels::window_count(rows.data(), count, w, need, got.data());
      for (int u = 0; u < w; ++u) {
        std::uint8_t sum = 0;
        for (int k = 0; k < count; ++k) sum = static_cast<std::uint8_t>(sum + rows[k][u]);
        ASSERT_EQ(got[u], sum >= need ? 1 : 0) << "column " << u << " of " << w;
      }
    }
  });
}

TEST(GroundKernels, ValidRangeIsTheScalarCountOnEveryTarget) {
  cv::RNG rng(12);
  constexpr int kWidth = 779;
  std::vector<std::uint16_t> words(kWidth);
  on_every_target([&] {
    for (int trial = 0; trial < 200; ++trial) {
      const unsigned limit = trial % 3 == 0 ? 0xFFFEu : static_cast<unsigned>(rng.uniform(1, 600));
      const int invalid_share = rng.uniform(0, 101);  // rows with no valid word too
      for (auto& x : words) {
        const int r = rng.uniform(0, 100);
        x = static_cast<std::uint16_t>(
            r < invalid_share
                ? (rng.uniform(0, 2) ? 0 : rng.uniform(static_cast<int>(limit) + 1, 0x10000))
                : rng.uniform(1, static_cast<int>(limit) + 1));
      }
      const int w = rng.uniform(0, kWidth + 1);
      int count = -1;
      unsigned lo = 0, hi = 0;
      kernels::valid_range(words.data(), w, limit, count, lo, hi);
      int want_count = 0;
      unsigned want_lo = limit + 1, want_hi = 0;
      for (int u = 0; u < w; ++u) {
        const unsigned x = words[u];
        if (x - 1u < limit)
          ++want_count, want_lo = std::min(want_lo, x), want_hi = std::max(want_hi, x);
      }
      ASSERT_EQ(count, want_count) << "trial " << trial << " width " << w;
      ASSERT_EQ(lo, want_lo) << "trial " << trial;
      ASSERT_EQ(hi, want_hi) << "trial " << trial;
    }
  });
}

TEST(GroundKernels, VDisparityIsOneHistogramPerRow) {
  // The four partial histograms per row add up to the plain histogram, at every bin shift and
  // for widths that are no multiple of four.
  cv::RNG rng(9);
  for (const int width : {1, 3, 7, 320, 753}) {
    for (const int shift : {0, 2}) {
      cv::Mat d(24, width, CV_16UC1);
      for (int v = 0; v < d.rows; ++v) {
        for (int u = 0; u < width; ++u) {
          const int r = rng.uniform(0, 20);
          d.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(
              r == 0 ? 0 : (r == 1 ? kOutsideWord : (r == 2 ? 600 : 80 + v + rng.uniform(-9, 10))));
        }
      }
      VDisparity vd(d.rows, 513, shift);
      for (int pass = 0; pass < 2; ++pass) {  // twice: the partial histograms start from zero
        vd.compute(d, 2, d.rows);
        for (int v = 2; v < d.rows; ++v) {
          std::vector<int> want(static_cast<std::size_t>(vd.bins()), 0);
          int valid = 0;
          for (int u = 0; u < width; ++u) {
            const unsigned w = d.at<std::uint16_t>(v, u);
            if (w - 1u < 512u) ++want[w >> shift], ++valid;
          }
          ASSERT_EQ(vd.valid_in_row(v), valid) << width << " row " << v;
          for (int b = 0; b < vd.bins(); ++b) {
            ASSERT_EQ(vd.row(v)[b], want[static_cast<std::size_t>(b)])
                << width << " shift " << shift << " row " << v << " bin " << b;
          }
        }
      }
    }
  }
}

TEST(GroundKernels, RollModeFromThePreviousGroundIsTheDefinition) {
  // The previous-ground vote (every second pixel of the mode rows mapped into the previous
  // compensated frame; its column terms tabled, floor without a library call) against the
  // mapping written out with std::floor, through the mode it gives.
  constexpr int kW = 320, kH = 240;
  cv::RNG rng(10);
  RollConfig cfg;
  const int max_word = 513;
  RollEstimator est(kW, kH, max_word, kW / 2.0 - 0.5, kH / 2.0 - 0.5);
  Rng fit_rng(1);
  int from_previous = 0;
  for (int trial = 0; trial < 40; ++trial) {
    cv::Mat d(kH, kW, CV_16UC1), labels(kH, kW, CV_8UC1);
    const int ground_word = rng.uniform(60, 200);
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        d.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(
            rng.uniform(0, 30) == 0 ? 0 : ground_word + v / 6 + rng.uniform(-20, 21));
        // Ground in a band of columns that moves with the trial, so the mapping matters.
        const bool ground = std::abs(u - v / 2 - 40 - 3 * trial) < 60 || rng.uniform(0, 9) == 0;
        labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(
            ground ? Label::kGround : (rng.uniform(0, 2) ? Label::kObstacle : Label::kUnknown));
      }
    }
    const double prev_roll = rng.uniform(-0.3, 0.3);
    RollResult out;
    est.estimate(d, labels, prev_roll, cfg, fit_rng, out);
    // The definition.
    std::vector<std::int64_t> hist(max_word, 0);
    const double c = std::cos(-prev_roll), s = std::sin(-prev_roll);
    const double ox = kW / 2.0 - 0.5, oy = kH / 2.0 - 0.5;
    const int top = static_cast<int>(std::lround(cfg.mode_top_fraction * kH));
    const int bottom = static_cast<int>(std::lround(cfg.mode_bottom_fraction * kH));
    std::int64_t votes = 0;
    for (int v = top; v < bottom; v += 2) {
      for (int u = 0; u < kW; u += 2) {
        const unsigned w = d.at<std::uint16_t>(v, u);
        if (w - 1u >= static_cast<unsigned>(max_word - 1)) continue;
        const int lu = static_cast<int>(std::floor(ox + c * (u - ox) - s * (v - oy) + 0.5));
        const int lv = static_cast<int>(std::floor(oy + s * (u - ox) + c * (v - oy) + 0.5));
        if (lu < 0 || lv < 0 || lu >= kW || lv >= kH) continue;
        if (labels.at<std::uint8_t>(lv, lu) != static_cast<std::uint8_t>(Label::kGround)) continue;
        ++hist[w];
        ++votes;
      }
    }
    const bool want_previous = votes >= cfg.min_mode_pixels / 4;
    ASSERT_EQ(out.mode_from_previous, want_previous) << "trial " << trial;
    if (!want_previous) continue;
    ++from_previous;
    const int band = static_cast<int>(std::lround(cfg.band_px * 8));
    std::int64_t best = -1;
    int mode = 0;
    for (int centre = 1; centre < max_word; ++centre) {
      std::int64_t run = 0;
      for (int k = std::max(centre - band, 1); k <= std::min(centre + band, max_word - 1); ++k)
        run += hist[k];
      if (run > best) best = run, mode = centre;
    }
    EXPECT_EQ(out.mode_px, mode / 8.0) << "trial " << trial;
  }
  EXPECT_GT(from_previous, 30);
}

TEST(GroundKernels, DetectorGivesTheSameMapsOnEveryTarget) {
  // The whole ground stage (roll, two rotations, v-disparity, confidence, labels, depth) on rolled
  // noisy frames of the glasses with boxes and holes: every target gives the portable target's
  // result, byte for byte.
  const CameraGeometry g = synthetic::glasses_geometry();
  std::vector<cv::Mat> frames;
  for (const double deg : {0.0, 8.0, -12.0}) {
    synthetic::Scene scene;
    scene.boxes = {{-0.4, -0.1, 1.6, 1.9, 0.0, 0.3}, {0.3, 0.5, 2.2, 2.4, 0.0, 0.5}};
    scene.holes = {{-0.2, 0.3, 1.2, 1.4, 0.3}};
    scene.roll_rad = deg * std::numbers::pi / 180;
    scene.noise_px = 0.15;
    scene.dropout = 0.03;
    scene.invalid = {cv::Rect(40, 180, 30, 25)};
    scene.seed = 9;
    cv::Mat d;
    synthetic::render(g, scene, d);
    frames.push_back(d);
  }
  GroundConfig config;  // the defaults: confidence on, depth on
  const auto run = [&](std::vector<ObstacleMap>& maps, std::vector<double>& rolls) {
    GroundDetector det(g, config);
    maps.assign(frames.size() * 2, ObstacleMap{});
    rolls.clear();
    for (std::size_t i = 0; i < maps.size(); ++i) {  // twice: the second pass uses previous labels
      rolls.push_back(det.process(frames[i % frames.size()], maps[i]).roll_deg);
    }
  };
  TargetGuard guard;
  const std::vector<std::int64_t> targets = kernel_targets();
  std::vector<ObstacleMap> want;
  std::vector<double> want_rolls;
  hwy::SetSupportedTargetsForTest(targets.back());  // the portable one (EMU128 or SCALAR)
  run(want, want_rolls);
  for (const std::int64_t target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    std::vector<ObstacleMap> got;
    std::vector<double> rolls;
    run(got, rolls);
    EXPECT_EQ(rolls, want_rolls) << hwy::TargetName(target);
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(cv::countNonZero(got[i].labels != want[i].labels), 0)
          << hwy::TargetName(target) << " frame " << i;
      EXPECT_EQ(cv::countNonZero(got[i].confidence != want[i].confidence), 0)
          << hwy::TargetName(target) << " frame " << i;
      EXPECT_EQ(std::memcmp(got[i].depth_m.data, want[i].depth_m.data,
                            got[i].depth_m.total() * sizeof(float)),
                0)
          << hwy::TargetName(target) << " frame " << i;
    }
  }
}

}  // namespace
}  // namespace glasses::ground

// SPDX-License-Identifier: Apache-2.0
// The model (sim/model) against the reference (sim/reference): zero differing output words on
// random images for a sweep over every parameter, with rectification tables, and at the exact
// thresholds of the uniqueness and left-right tests.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "glasses/model/model.hpp"
#include "glasses/reference/reference.hpp"
#include "reference_support.hpp"

namespace glasses {
namespace {

using stereo::CensusWindow;
using stereo::StereoConfig;
using stereo::SubpixelFit;

void register_engines() {
  model::register_model_engine();
  reference::register_reference_engine();
}

// Runs both engines; empty when they agree on every word.
std::string compare(const StereoConfig& c, const test::ImagePair& pair,
                    std::shared_ptr<const stereo::RectTable> rect = nullptr) {
  register_engines();
  const cv::Mat m = test::run_engine("model", c, pair, rect);
  const cv::Mat r = test::run_engine("reference", c, pair, rect);
  const std::string diff = test::first_difference(m, r, "model", "reference");
  return diff.empty() ? diff : stereo::describe(c) + ": " + diff;
}

// ---- 1. The sweep ----

struct Penalties {
  int p1;
  int p2;    // kWindowMaxP2: the window's largest P2 (stereo::max_p2)
  int edge;  // E
};

constexpr int kWindowMaxP2 = -1;
int penalty_p2(const Penalties& p, CensusWindow window) {
  return p.p2 == kWindowMaxP2 ? stereo::max_p2(window) : p.p2;
}

using SweepParam = std::tuple<int, CensusWindow, Penalties>;

class Sweep : public ::testing::TestWithParam<SweepParam> {};

TEST_P(Sweep, ModelEqualsReference) {
  const auto [D, window, penalties] = GetParam();
  const int wh = stereo::census_height(window);
  // Smallest legal size (W = D + 1, H = window height), odd sizes, and a wider one; smaller for
  // D = 128, where the volume is largest.
  const std::vector<std::pair<int, int>> sizes =
      D == 128
          ? std::vector<std::pair<int, int>>{{129, wh}, {129, 9}, {133, 11}, {141, 8}}
          : std::vector<std::pair<int, int>>{{D + 1, wh}, {D + 1, 13}, {D + 15, 11}, {D + 40, 16}};
  std::map<int, test::ImagePair> images;
  auto image = [&](int index) -> const test::ImagePair& {
    auto it = images.find(index);
    if (it != images.end()) return it->second;
    const auto [w, h] = sizes[index % sizes.size()];
    const std::uint32_t seed = 1000u * D + 10u * static_cast<std::uint32_t>(window) + index;
    test::ImagePair p = index / sizes.size() == 0 ? test::random_noise_pair(w, h, seed)
                                                  : test::random_shifted_pair(w, h, D, seed);
    return images.emplace(index, std::move(p)).first->second;
  };
  int configs = 0;
  int nonzero = 0;
  for (const auto fit : {SubpixelFit::kEquiangular, SubpixelFit::kParabola}) {
    for (const bool median : {false, true}) {
      for (const int uniqueness : {0, 10}) {
        for (const int tolerance : {-1, 0, 1, 3}) {
          const int index = configs % (2 * static_cast<int>(sizes.size()));
          const test::ImagePair& pair = image(index);
          StereoConfig c;
          c.width = pair.left.cols;
          c.height = pair.left.rows;
          c.disparities = D;
          c.census = window;
          c.p1 = penalties.p1;
          c.p2 = penalty_p2(penalties, window);
          c.edge_threshold = penalties.edge;
          c.uniqueness = uniqueness;
          c.lr_tolerance = tolerance;
          c.fit = fit;
          c.median = median;
          ASSERT_EQ(c.validate(), "");
          register_engines();
          const cv::Mat m = test::run_engine("model", c, pair);
          const cv::Mat r = test::run_engine("reference", c, pair);
          ASSERT_EQ(test::first_difference(m, r, "model", "reference"), "")
              << stereo::describe(c) << " on " << c.width << "x" << c.height
              << (index / sizes.size() == 0 ? " noise" : " shifted");
          nonzero += cv::countNonZero(r);
          ++configs;
        }
      }
    }
  }
  EXPECT_EQ(configs, 32);
  EXPECT_GT(nonzero, 0) << "every output was invalid: the comparison proves little";
}

std::string sweep_name(const ::testing::TestParamInfo<SweepParam>& param_info) {
  const auto [D, window, p] = param_info.param;
  const int w = stereo::census_width(window);
  const int h = stereo::census_height(window);
  return fmt::format("D{}_w{}by{}_P{}_{}_E{}", D, w, h, p.p1, penalty_p2(p, window), p.edge);
}

const auto kWindows = ::testing::Values(CensusWindow::k5x5, CensusWindow::k7x7, CensusWindow::k9x7);

// P1 = 0, P2 = P1, the maxima, and edge thresholds off, 1, default, 255; (21, 41) makes
// max(P1, P2 >> 1) take P1.
INSTANTIATE_TEST_SUITE_P(
    D32D64, Sweep,
    ::testing::Combine(::testing::Values(32, 64), kWindows,
                       ::testing::Values(Penalties{0, 0, 8}, Penalties{0, 40, 0},
                                         Penalties{0, 40, 8}, Penalties{10, 120, 0},
                                         Penalties{10, 120, 8}, Penalties{10, 120, 1},
                                         Penalties{30, 30, 8}, Penalties{21, 41, 4},
                                         Penalties{127, 127, 8}, Penalties{127, kWindowMaxP2, 8},
                                         Penalties{127, kWindowMaxP2, 255},
                                         Penalties{1, kWindowMaxP2, 20})),
    sweep_name);

// D = 128 is the slowest: half the penalty sets, still with every corner.
INSTANTIATE_TEST_SUITE_P(
    D128, Sweep,
    ::testing::Combine(::testing::Values(128), kWindows,
                       ::testing::Values(Penalties{0, 0, 8}, Penalties{0, 40, 0},
                                         Penalties{10, 120, 8}, Penalties{21, 41, 4},
                                         Penalties{127, 127, 8},
                                         Penalties{127, kWindowMaxP2, 255})),
    sweep_name);

// ---- 2. Rectification tables ----

TEST(Rectified, IdentityTableGivesTheSameAsNoTable) {
  register_engines();
  for (const int s : {3, 4, 6}) {
    const test::ImagePair pair = test::random_shifted_pair(77, 35, 32, 40u + s);
    StereoConfig c;
    c.width = 77;
    c.height = 35;
    c.disparities = 32;
    auto table = std::make_shared<const stereo::RectTable>(stereo::RectTable::identity(77, 35, s));
    for (const char* engine : {"model", "reference"}) {
      const cv::Mat plain = test::run_engine(engine, c, pair);
      const cv::Mat rectified = test::run_engine(engine, c, pair, table);
      EXPECT_EQ(test::first_difference(rectified, plain, "with identity table", "without"), "")
          << engine << " grid shift " << s;
      EXPECT_GT(cv::countNonZero(plain), 0);
    }
  }
}

TEST(Rectified, RandomTablesModelEqualsReference) {
  int runs = 0;
  for (int s = 3; s <= 6; ++s) {
    for (const auto& [w, h, D] : {std::tuple{61, 29, 32}, std::tuple{97, 40, 64}}) {
      for (std::uint32_t seed = 0; seed < 2; ++seed) {
        const auto table = std::make_shared<const stereo::RectTable>(
            test::random_rect_table(w, h, s, 31u * s + 7u * seed + w));
        ASSERT_EQ(table->validate(), "");
        ASSERT_FALSE(table->is_identity());
        const test::ImagePair pair = test::random_shifted_pair(w, h, D, 5u * s + seed);
        StereoConfig c;
        c.width = w;
        c.height = h;
        c.disparities = D;
        c.census = seed == 0 ? CensusWindow::k9x7 : CensusWindow::k5x5;
        c.median = seed == 0;
        EXPECT_EQ(compare(c, pair, table), "") << "grid shift " << s << " seed " << seed;
        ++runs;
      }
    }
  }
  EXPECT_EQ(runs, 16);
}

// ---- 3. Thresholds of the uniqueness and left-right tests ----

// The reference's S volume and winners of a pair under a config.
struct Selection {
  reference::Volume S;
  cv::Mat winner;
  cv::Mat right_winner;
};

Selection select(const StereoConfig& c, const test::ImagePair& pair) {
  const auto cl = reference::census(pair.left, c.census);
  const auto cr = reference::census(pair.right, c.census);
  Selection s;
  s.S = reference::aggregate(reference::costs(cl, cr, c.disparities, c.census), pair.left, c.p1,
                             c.p2, c.edge_threshold);
  s.winner = reference::select_winner(s.S);
  s.right_winner = reference::select_right_winner(s.S);
  return s;
}

struct Case {
  int x;
  int y;
  bool valid;
};

// Runs the model once per parameter value and checks the planted pixels' validity.
template <typename SetParameter>
void check_cases(const StereoConfig& base, const test::ImagePair& pair,
                 const std::map<int, std::vector<Case>>& cases, SetParameter set,
                 const char* what) {
  register_engines();
  for (const auto& [value, list] : cases) {
    StereoConfig c = base;
    set(c, value);
    const cv::Mat m = test::run_engine("model", c, pair);
    const cv::Mat r = test::run_engine("reference", c, pair);
    ASSERT_EQ(test::first_difference(m, r, "model", "reference"), "") << stereo::describe(c);
    for (const Case& k : list) {
      // A valid pixel with d* >= 1 has a word >= 8 * 1 - 4 > 0; invalid is 0.
      EXPECT_EQ(m.at<std::uint16_t>(k.y, k.x) != 0, k.valid)
          << what << " " << value << " at (x " << k.x << ", y " << k.y << ")";
    }
  }
}

TEST(Thresholds, UniquenessExactlyAtTheThresholdBothWays) {
  int at_threshold = 0;
  int just_above = 0;
  for (std::uint32_t seed = 0; seed < 3; ++seed) {
    StereoConfig c;
    c.width = 90;
    c.height = 24;
    c.disparities = 32;
    c.census = CensusWindow::k5x5;
    c.lr_tolerance = -1;
    c.median = false;
    const test::ImagePair pair = seed == 0 ? test::random_noise_pair(90, 24, 900u)
                                           : test::random_shifted_pair(90, 24, 32, 900u + seed);
    const Selection s = select(c, pair);
    std::map<int, std::vector<Case>> cases;
    for (int y = 0; y < c.height; ++y) {
      for (int x = 0; x < c.width; ++x) {
        const int d = s.winner.at<std::int32_t>(y, x);
        if (d < 1) continue;
        int s2 = -1;
        for (int k = 0; k < c.disparities; ++k) {
          if (std::abs(k - d) >= 2 && (s2 < 0 || s.S.at(y, x, k) < s2)) s2 = s.S.at(y, x, k);
        }
        const int s0 = s.S.at(y, x, d);
        if (s2 <= 0 || (100 * s0) % s2 != 0) continue;
        const int u = 100 - 100 * s0 / s2;  // 100 * S0 == (100 - U) * S2 exactly: still valid
        if (u < 1 || u > 98) continue;
        if (cases[u].size() < 20) {
          cases[u].push_back({x, y, true});
          cases[u + 1].push_back({x, y, false});  // 100 * S0 > (99 - U) * S2: invalid
          ++at_threshold;
          ++just_above;
        }
      }
    }
    check_cases(
        c, pair, cases, [](StereoConfig& cc, int u) { cc.uniqueness = u; }, "uniqueness");
  }
  EXPECT_GT(at_threshold, 5) << "too few pixels exactly at a uniqueness threshold";
  EXPECT_GT(just_above, 5);
}

TEST(Thresholds, LeftRightExactlyAtTheToleranceBothWays) {
  int within = 0;
  int beyond = 0;
  int no_right_pixel = 0;
  for (std::uint32_t seed = 0; seed < 3; ++seed) {
    StereoConfig c;
    c.width = 90;
    c.height = 24;
    c.disparities = 32;
    c.census = CensusWindow::k7x7;
    c.p1 = 4;
    c.p2 = 30;
    c.uniqueness = 0;
    c.median = false;
    const test::ImagePair pair = seed == 0 ? test::random_noise_pair(90, 24, 700u)
                                           : test::random_shifted_pair(90, 24, 32, 700u + seed);
    const Selection s = select(c, pair);
    std::map<int, std::vector<Case>> cases;
    for (int y = 0; y < c.height; ++y) {
      for (int x = 0; x < c.width; ++x) {
        const int d = s.winner.at<std::int32_t>(y, x);
        if (d < 1) continue;
        if (x - d < 0) {
          cases[stereo::kMaxLrTolerance].push_back({x, y, false});
          ++no_right_pixel;
          continue;
        }
        const int delta = std::abs(s.right_winner.at<std::int32_t>(y, x - d) - d);
        if (delta <= stereo::kMaxLrTolerance) {
          cases[delta].push_back({x, y, true});
          ++within;
        }
        if (delta >= 1) {
          cases[std::min(delta - 1, stereo::kMaxLrTolerance)].push_back({x, y, false});
          ++beyond;
        }
      }
    }
    check_cases(
        c, pair, cases, [](StereoConfig& cc, int t) { cc.lr_tolerance = t; },
        "left-right tolerance");
  }
  EXPECT_GT(within, 0);
  EXPECT_GT(beyond, 0) << "no pixel whose right winner disagrees";
  RecordProperty("no_right_pixel_cases", no_right_pixel);
}

}  // namespace
}  // namespace glasses

// SPDX-License-Identifier: Apache-2.0
// The reference's stages (docs/stereo-pipeline.md) on cases computed by hand or constructed so
// that the answer is known: costs, selection, uniqueness, left-right check, subpixel stage,
// median and rectification.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "glasses/reference/reference.hpp"
#include "glasses/stereo/engine.hpp"
#include "glasses/stereo/error.hpp"
#include "glasses/stereo/rect_table.hpp"
#include "reference_support.hpp"

namespace glasses::reference {
namespace {

using stereo::CensusWindow;
using stereo::SubpixelFit;

// A 1-row S volume of width W and depth D, every value `fill`.
Volume flat_volume(int width, int depth, int fill) {
  return Volume(1, width, depth, fill);
}

TEST(ReferenceCosts, HammingDistanceAndNoRightPixelCostsN) {
  CensusImage l;
  CensusImage r;
  l.height = r.height = 1;
  l.width = r.width = 4;
  l.codes = {0x0, 0xFF0000, 0xF0F0F0, 0xFFFFFF};
  r.codes = {0xFFFFFF, 0x000001, 0x0F0F0F, 0x000000};
  const Volume C = costs(l, r, 3, CensusWindow::k5x5);  // N = 24
  // x = 0: only d = 0 has a right pixel.
  EXPECT_EQ(C.at(0, 0, 0), 24);  // popcount(0 ^ 0xFFFFFF)
  EXPECT_EQ(C.at(0, 0, 1), 24);  // x - d < 0
  EXPECT_EQ(C.at(0, 0, 2), 24);
  EXPECT_EQ(C.at(0, 1, 0), 9);   // 0xFF0000 ^ 0x000001
  EXPECT_EQ(C.at(0, 1, 1), 16);  // 0xFF0000 ^ 0xFFFFFF
  EXPECT_EQ(C.at(0, 1, 2), 24);  // x - d < 0
  EXPECT_EQ(C.at(0, 2, 0), 24);  // 0xF0F0F0 ^ 0x0F0F0F
  EXPECT_EQ(C.at(0, 2, 1), 13);  // 0xF0F0F0 ^ 0x000001
  EXPECT_EQ(C.at(0, 2, 2), 12);  // 0xF0F0F0 ^ 0xFFFFFF
  EXPECT_EQ(C.at(0, 3, 0), 24);  // 0xFFFFFF ^ 0
  EXPECT_EQ(C.at(0, 3, 1), 12);
  EXPECT_EQ(C.at(0, 3, 2), 23);
  const Volume C62 = costs(l, r, 3, CensusWindow::k9x7);
  EXPECT_EQ(C62.at(0, 0, 2), 62);
}

TEST(ReferenceAggregate, PathsStartWithTheCostAndSumToS) {
  // 2 x 3 image, D = 3: every path starts at the image edge with L = C.
  Volume C(2, 3, 3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int d = 0; d < 3; ++d) C.at(y, x, d) = (7 * y + 3 * x + 5 * d) % 11;
  // A flat left image: no intensity edges, P2' = P2 whatever E.
  const cv::Mat flat(2, 3, CV_8UC1, cv::Scalar(77));
  const Volume LA = path_costs(C, flat, Path::kA, 2, 6, 8);
  const Volume LB = path_costs(C, flat, Path::kB, 2, 6, 8);
  const Volume LC = path_costs(C, flat, Path::kC, 2, 6, 8);
  const Volume LE = path_costs(C, flat, Path::kE, 2, 6, 8);
  for (int d = 0; d < 3; ++d) {
    for (int x = 0; x < 3; ++x) {
      EXPECT_EQ(LB.at(0, x, d), C.at(0, x, d));
      EXPECT_EQ(LC.at(0, x, d), C.at(0, x, d));
      EXPECT_EQ(LE.at(0, x, d), C.at(0, x, d));
    }
    for (int y = 0; y < 2; ++y) EXPECT_EQ(LA.at(y, 0, d), C.at(y, 0, d));
    EXPECT_EQ(LB.at(1, 0, d), C.at(1, 0, d));  // (x-1, y-1) outside
    EXPECT_EQ(LE.at(1, 2, d), C.at(1, 2, d));  // (x+1, y-1) outside
  }
  // Row 0: C(0, x, .) = {3x, 3x+5, 3x+10} mod 11. Path A at x = 1 from q = x 0 with
  // L(q) = {0, 5, 10}, m = 0: d0: min(0, 5+2, 6) = 0 -> C 3 + 0; d1: min(5, 2, 12, 6) = 2 -> 8 + 2;
  // d2: min(10, 7, 6) = 6 -> C (13 % 11 = 2) + 6.
  EXPECT_EQ(LA.at(0, 1, 0), 3);
  EXPECT_EQ(LA.at(0, 1, 1), 10);
  EXPECT_EQ(LA.at(0, 1, 2), 8);
  // Path E at (0, 1) comes from (1, 0): L(q) = C(0, 1, .) = {3, 8, 2}, m = 2.
  // C(1, 0, .) = {7, 12 % 11 = 1, 17 % 11 = 6}.
  // d0: min(3, 8+2, 2+6) = 3 -> 7 + 3 - 2 = 8; d1: min(8, 5, 4, 8) = 4 -> 1 + 2 = 3;
  // d2: min(2, 10, 8) = 2 -> 6 + 0 = 6.
  EXPECT_EQ(LE.at(1, 0, 0), 8);
  EXPECT_EQ(LE.at(1, 0, 1), 3);
  EXPECT_EQ(LE.at(1, 0, 2), 6);
  const Volume S = aggregate(C, flat, 2, 6, 8);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int d = 0; d < 3; ++d)
        EXPECT_EQ(S.at(y, x, d), LA.at(y, x, d) + LB.at(y, x, d) + LC.at(y, x, d) + LE.at(y, x, d));
}

TEST(ReferenceAggregate, EdgeAdaptiveP2) {
  EXPECT_EQ(edge_p2(10, 120, 8, 0, 8), 60);
  EXPECT_EQ(edge_p2(10, 120, 8, 8, 0), 60);     // |step|
  EXPECT_EQ(edge_p2(10, 120, 8, 0, 7), 120);    // below E
  EXPECT_EQ(edge_p2(10, 120, 0, 0, 255), 120);  // E = 0: off
  EXPECT_EQ(edge_p2(100, 120, 1, 0, 1), 100);   // not below P1
  EXPECT_EQ(edge_p2(21, 41, 4, 9, 3), 21);
  EXPECT_EQ(edge_p2(20, 41, 4, 9, 3), 20);
  EXPECT_EQ(edge_p2(0, 1, 1, 0, 255), 0);
  EXPECT_EQ(edge_p2(127, 255, 255, 0, 255), 127);
  EXPECT_EQ(edge_p2(127, 255, 255, 1, 255), 255);
  // 1 x 3 image with intensities {0, 10, 12}, E = 8: the step into x 1 is an edge, into x 2 not.
  Volume C(1, 3, 3, 0);
  C.at(0, 0, 1) = 20;
  C.at(0, 0, 2) = 20;
  cv::Mat left(1, 3, CV_8UC1);
  left.at<std::uint8_t>(0, 0) = 0;
  left.at<std::uint8_t>(0, 1) = 10;
  left.at<std::uint8_t>(0, 2) = 12;
  const Volume L = path_costs(C, left, Path::kA, 2, 16, 8);
  // x 1 from {0, 20, 20}, m = 0, P2' = 8: {min(0, 22, 8), min(20, 2, 22, 8), min(20, 22, 8)}.
  EXPECT_EQ(L.at(0, 1, 0), 0);
  EXPECT_EQ(L.at(0, 1, 1), 2);
  EXPECT_EQ(L.at(0, 1, 2), 8);
  // x 2 from {0, 2, 8}, P2' = 16: {0, min(2, 2, 10, 16), min(8, 4, 16)}.
  EXPECT_EQ(L.at(0, 2, 0), 0);
  EXPECT_EQ(L.at(0, 2, 1), 2);
  EXPECT_EQ(L.at(0, 2, 2), 4);
  // Without the edge rule, x 1 d 2 pays the full P2.
  EXPECT_EQ(path_costs(C, left, Path::kA, 2, 16, 0).at(0, 1, 2), 16);
  // P1 = 10: P2' = max(10, 8) = 10.
  const Volume L10 = path_costs(C, left, Path::kA, 10, 16, 8);
  EXPECT_EQ(L10.at(0, 1, 1), 10);
  EXPECT_EQ(L10.at(0, 1, 2), 10);
  // Path C sees the step between rows: a 2 x 1 image {0; 200}.
  Volume Cv(2, 1, 3, 0);
  Cv.at(0, 0, 1) = 30;
  Cv.at(0, 0, 2) = 30;
  cv::Mat column(2, 1, CV_8UC1);
  column.at<std::uint8_t>(0, 0) = 0;
  column.at<std::uint8_t>(1, 0) = 200;
  // From {0, 30, 30}: d 2 = min(30, 31, 0 + P2'), P2' = 10 across the step of 200 >= 8 ...
  EXPECT_EQ(path_costs(Cv, column, Path::kC, 1, 20, 8).at(1, 0, 2), 10);
  // ... and 20 when the step is below E = 201.
  EXPECT_EQ(path_costs(Cv, column, Path::kC, 1, 20, 201).at(1, 0, 2), 20);
}

TEST(ReferenceSelect, WinnerIsTheSmallestMinimiser) {
  Volume S = flat_volume(3, 6, 50);
  S.at(0, 0, 2) = 10;
  S.at(0, 0, 4) = 10;  // tie: 2 wins
  S.at(0, 1, 5) = 9;
  // pixel 2: all equal -> 0
  const cv::Mat w = select_winner(S);
  EXPECT_EQ(w.at<std::int32_t>(0, 0), 2);
  EXPECT_EQ(w.at<std::int32_t>(0, 1), 5);
  EXPECT_EQ(w.at<std::int32_t>(0, 2), 0);
}

TEST(ReferenceSelect, UniquenessExactlyAtTheThreshold) {
  // D = 8, d* = 2; d = 1 and 3 are not rivals, S2 = min over d in {0, 4, 5, 6, 7}.
  auto check = [](int s0, int s_neighbour, int s2, int uniqueness) {
    Volume S = flat_volume(1, 8, 1000);
    S.at(0, 0, 2) = s0;
    S.at(0, 0, 1) = s_neighbour;
    S.at(0, 0, 3) = s_neighbour;
    S.at(0, 0, 6) = s2;
    const cv::Mat w = select_winner(S);
    EXPECT_EQ(w.at<std::int32_t>(0, 0), 2);
    return uniqueness_check(S, w, uniqueness).at<std::uint8_t>(0, 0) != 0;
  };
  EXPECT_TRUE(check(95, 96, 100, 5));    // 9500 > 9500 is false: valid
  EXPECT_FALSE(check(95, 96, 99, 5));    // 9500 > 9405: invalid
  EXPECT_TRUE(check(96, 97, 100, 4));    // 9600 > 9600 false
  EXPECT_FALSE(check(96, 97, 100, 5));   // 9600 > 9500
  EXPECT_TRUE(check(95, 96, 200, 50));   // the neighbours (96) are no rivals
  EXPECT_FALSE(check(95, 1000, 95, 1));  // an equal far minimum fails any U > 0 ...
  EXPECT_TRUE(check(95, 1000, 95, 0));   // ... and U = 0 is off
  EXPECT_TRUE(check(0, 1, 0, 99));       // 0 > 0 false
  EXPECT_FALSE(check(1, 5, 1, 99));      // 100 > 1
}

TEST(ReferenceSelect, RightWinnerAndLeftRightCheck) {
  // W = 6, D = 4, S = 10 at the planted winners, 50 elsewhere.
  const int winners[6] = {0, 2, 1, 3, 2, 2};
  Volume S = flat_volume(6, 4, 50);
  for (int x = 0; x < 6; ++x) S.at(0, x, winners[x]) = 10;
  const cv::Mat w = select_winner(S);
  for (int x = 0; x < 6; ++x) ASSERT_EQ(w.at<std::int32_t>(0, x), winners[x]);
  // dR(xr): smallest d <= min(3, 5 - xr) with winners[xr + d] == d, else 0 (all 50).
  const cv::Mat dr = select_right_winner(S);
  const int expected_dr[6] = {0, 1, 2, 2, 0, 0};
  for (int x = 0; x < 6; ++x) EXPECT_EQ(dr.at<std::int32_t>(0, x), expected_dr[x]) << "xr " << x;
  // |dR(x - d*) - d*| = {0, -, 0, 3, 0, 0}; x = 1 has x - d* < 0.
  auto pass = [&](int tolerance) {
    const cv::Mat m = left_right_check(w, dr, tolerance);
    std::vector<int> v;
    for (int x = 0; x < 6; ++x) v.push_back(m.at<std::uint8_t>(0, x) != 0);
    return v;
  };
  EXPECT_EQ(pass(-1), (std::vector<int>{1, 1, 1, 1, 1, 1}));
  EXPECT_EQ(pass(0), (std::vector<int>{1, 0, 1, 0, 1, 1}));
  EXPECT_EQ(pass(2), (std::vector<int>{1, 0, 1, 0, 1, 1}));
  EXPECT_EQ(pass(3), (std::vector<int>{1, 0, 1, 1, 1, 1}));
  EXPECT_EQ(pass(7), (std::vector<int>{1, 0, 1, 1, 1, 1}));
}

TEST(ReferenceSubpixel, StageUsesTheWinnersNeighboursAndZeroesInvalidPixels) {
  Volume S = flat_volume(4, 32, 500);
  // x 0: d* = 5, Sm = 108, S0 = 100, Sp = 107 -> n = 1, q = 16 -> +1 (half-way, away from 0).
  S.at(0, 0, 4) = 108;
  S.at(0, 0, 5) = 100;
  S.at(0, 0, 6) = 107;
  // x 1: d* = 0 -> 0.
  S.at(0, 1, 0) = 1;
  // x 2: d* = 31 -> 248.
  S.at(0, 2, 31) = 1;
  // x 3: d* = 9, but invalid -> 0.
  S.at(0, 3, 9) = 1;
  const cv::Mat w = select_winner(S);
  cv::Mat valid(1, 4, CV_8UC1, cv::Scalar(255));
  valid.at<std::uint8_t>(0, 3) = 0;
  const cv::Mat words = subpixel(S, w, valid, SubpixelFit::kEquiangular);
  EXPECT_EQ(words.at<std::uint16_t>(0, 0), 41);
  EXPECT_EQ(words.at<std::uint16_t>(0, 1), 0);
  EXPECT_EQ(words.at<std::uint16_t>(0, 2), 248);
  EXPECT_EQ(words.at<std::uint16_t>(0, 3), 0);
  // Parabola at x 0: q = 2 * (108 + 107 - 200) = 30, 16 + 30 = 46 / 60 = 0.
  EXPECT_EQ(subpixel(S, w, valid, SubpixelFit::kParabola).at<std::uint16_t>(0, 0), 40);
}

TEST(ReferenceMedian, InteriorIsTheMedianBorderPasses) {
  const std::uint16_t v[4][5] = {
      {1, 2, 3, 4, 5}, {0, 0, 9, 0, 7}, {8, 0, 100, 6, 6}, {9, 9, 9, 9, 9}};
  cv::Mat words(4, 5, CV_16UC1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) words.at<std::uint16_t>(y, x) = v[y][x];
  const cv::Mat m = median(words);
  for (int x = 0; x < 5; ++x) {
    EXPECT_EQ(m.at<std::uint16_t>(0, x), v[0][x]);
    EXPECT_EQ(m.at<std::uint16_t>(3, x), v[3][x]);
  }
  for (int y = 0; y < 4; ++y) {
    EXPECT_EQ(m.at<std::uint16_t>(y, 0), v[y][0]);
    EXPECT_EQ(m.at<std::uint16_t>(y, 4), v[y][4]);
  }
  EXPECT_EQ(m.at<std::uint16_t>(1, 1), 2);  // {1,2,3,0,0,9,8,0,100}: 0 0 0 1 [2] 3 8 9 100
  EXPECT_EQ(m.at<std::uint16_t>(1, 2), 3);  // {2,3,4,0,9,0,0,100,6}: 0 0 0 2 [3] 4 6 9 100
  EXPECT_EQ(m.at<std::uint16_t>(1, 3), 6);  // {3,4,5,9,0,7,100,6,6}: 0 3 4 5 [6] 6 7 9 100
  EXPECT_EQ(m.at<std::uint16_t>(2, 1), 9);  // {0,0,9,8,0,100,9,9,9}: 0 0 0 8 [9] 9 9 9 100
  EXPECT_EQ(m.at<std::uint16_t>(2, 2), 9);  // {0,9,0,0,100,6,9,9,9}: 0 0 0 6 [9] 9 9 9 100
  EXPECT_EQ(m.at<std::uint16_t>(2, 3), 9);  // {9,0,7,100,6,6,9,9,9}: 0 6 6 7 [9] 9 9 9 100
}

TEST(ReferenceRectify, IdentityTableCopiesTheImage) {
  for (int s = 3; s <= 6; ++s) {
    const stereo::RectTable t = stereo::RectTable::identity(37, 21, s);
    const test::ImagePair p = test::random_noise_pair(37, 21, 11u + s);
    const cv::Mat out = rectify(t, t.left, p.left);
    EXPECT_EQ(cv::countNonZero(out != p.left), 0) << "grid shift " << s;
  }
}

TEST(ReferenceRectify, HalfPixelShiftAveragesNeighboursAndReplicatesTheBorder) {
  stereo::RectTable t = stereo::RectTable::identity(20, 9, 4);
  for (auto& x : t.left.x) x += 32;  // +0.5 pixel in x
  for (auto& y : t.left.y) y -= 64;  // -1 pixel in y
  const test::ImagePair p = test::random_noise_pair(20, 9, 5u);
  const cv::Mat out = rectify(t, t.left, p.left);
  for (int y = 0; y < 9; ++y) {
    const int sy = std::max(0, y - 1);
    for (int x = 0; x < 20; ++x) {
      const int a = p.left.at<std::uint8_t>(sy, x);
      const int b = p.left.at<std::uint8_t>(sy, std::min(19, x + 1));
      // (16*32*a + 16*32*b + 512) >> 10 = (a + b + 1) >> 1
      EXPECT_EQ(out.at<std::uint8_t>(y, x), (a + b + 1) >> 1) << "x " << x << " y " << y;
    }
  }
}

TEST(ReferenceRectify, AgreesWithTheStereoLibraryOnRandomTables) {
  // Three independent implementations of section 2 exist; two of them must agree here.
  int tables = 0;
  for (int s = 3; s <= 6; ++s) {
    for (const auto& [w, h] : {std::pair{45, 23}, std::pair{64, 32}, std::pair{97, 65}}) {
      const stereo::RectTable t = test::random_rect_table(w, h, s, 100u * s + w);
      ASSERT_EQ(t.validate(), "");
      const test::ImagePair p = test::random_shifted_pair(w, h, 8, 3u * s + h);
      for (const stereo::RectGrid* g : {&t.left, &t.right}) {
        const cv::Mat src = g == &t.left ? p.left : p.right;
        cv::Mat expected;
        stereo::rectify(t, *g, src, expected);
        const cv::Mat out = rectify(t, *g, src);
        cv::Mat a16;
        cv::Mat b16;
        out.convertTo(a16, CV_16UC1);
        expected.convertTo(b16, CV_16UC1);
        EXPECT_EQ(test::first_difference(a16, b16, "reference", "glasses::stereo::rectify"), "")
            << w << "x" << h << " grid shift " << s;
        ++tables;
      }
    }
  }
  EXPECT_EQ(tables, 24);
}

TEST(ReferencePipeline, RejectsBadInput) {
  stereo::StereoConfig c;
  c.width = 40;
  c.height = 10;
  c.disparities = 32;
  const test::ImagePair p = test::random_noise_pair(40, 10, 1u);
  EXPECT_NO_THROW(compute_disparity(c, nullptr, p.left, p.right));
  c.width = 32;  // W must exceed D
  EXPECT_THROW(compute_disparity(c, nullptr, p.left, p.right), Error);
  c.width = 41;
  EXPECT_THROW(compute_disparity(c, nullptr, p.left, p.right), Error);
  c.width = 40;
  cv::Mat colour(10, 40, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(compute_disparity(c, nullptr, colour, p.right), Error);
}

}  // namespace
}  // namespace glasses::reference

namespace glasses::reference {
namespace {

TEST(ReferenceEngine, RegisteredAndChecksItsInputs) {
  register_reference_engine();
  register_reference_engine();  // idempotent
  const auto names = stereo::engine_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "reference"), names.end());
  stereo::EngineOptions options;
  options.config.width = 50;
  options.config.height = 12;
  options.config.disparities = 32;
  auto engine = stereo::make_engine("reference", options);
  EXPECT_EQ(engine->name(), "reference");
  const test::ImagePair p = test::random_shifted_pair(50, 12, 32, 9u);
  cv::Mat out;
  engine->compute(p.left, p.right, out);
  ASSERT_EQ(out.type(), CV_16UC1);
  ASSERT_EQ(out.size(), p.left.size());
  const cv::Mat direct = compute_disparity(options.config, nullptr, p.left, p.right);
  EXPECT_EQ(test::first_difference(out, direct, "engine", "compute_disparity"), "");
  EXPECT_GT(cv::countNonZero(out), 0);
  const test::ImagePair small = test::random_noise_pair(49, 12, 1u);
  EXPECT_THROW(engine->compute(small.left, small.right, out), Error);
}

}  // namespace
}  // namespace glasses::reference

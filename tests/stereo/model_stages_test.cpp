// SPDX-License-Identifier: Apache-2.0
// Stage functions of the model (census_code, sgm_step, subpixel_value) and the reference's
// equivalents on cases computed by hand from docs/stereo-pipeline.md, then against each other on
// random inputs. Every hand case runs through both implementations (parameter "model" or
// "reference").
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "glasses/model/model.hpp"
#include "glasses/reference/reference.hpp"
#include "glasses/stereo/error.hpp"
#include "reference_support.hpp"

namespace glasses {
namespace {

using stereo::CensusWindow;
using stereo::SubpixelFit;

// The three stage functions behind one interface.
struct Stages {
  std::string name;
  std::uint64_t (*census)(const cv::Mat& image, int x, int y, CensusWindow window);
  std::vector<int> (*step)(const std::vector<int>& prev, const std::vector<int>& cost, int p1,
                           int p2);
  int (*subpixel)(int winner, int disparities, int sm, int s0, int sp, SubpixelFit fit);
  int (*p2)(int p1, int p2, int edge_threshold, int intensity_step);
};

std::uint64_t model_census(const cv::Mat& image, int x, int y, CensusWindow window) {
  return model::census_code(image, x, y, window);
}
std::vector<int> model_step(const std::vector<int>& prev, const std::vector<int>& cost, int p1,
                            int p2) {
  const int D = static_cast<int>(prev.size());
  std::vector<std::uint8_t> p(prev.begin(), prev.end());
  std::vector<std::uint8_t> c(cost.begin(), cost.end());
  std::vector<std::uint8_t> out(D);
  model::sgm_step(p.data(), c.data(), D, p1, p2, out.data());
  return {out.begin(), out.end()};
}
int model_subpixel(int winner, int disparities, int sm, int s0, int sp, SubpixelFit fit) {
  return model::subpixel_value(winner, disparities, sm, s0, sp, fit);
}

int model_p2(int p1, int p2, int edge_threshold, int intensity_step) {
  stereo::StereoConfig c;
  c.p1 = p1;
  c.p2 = p2;
  c.edge_threshold = edge_threshold;
  return model::effective_p2(c, intensity_step);
}

std::uint64_t reference_census(const cv::Mat& image, int x, int y, CensusWindow window) {
  return reference::census(image, window).at(y, x);
}
// Path A over a 1 x 2 cost volume: L_A at x 0 is its cost (no predecessor), so putting prev
// there makes L_A at x 1 one SGM step from prev.
std::vector<int> reference_step(const std::vector<int>& prev, const std::vector<int>& cost, int p1,
                                int p2) {
  const int D = static_cast<int>(prev.size());
  reference::Volume C(1, 2, D);
  for (int d = 0; d < D; ++d) {
    C.at(0, 0, d) = prev[d];
    C.at(0, 1, d) = cost[d];
  }
  const cv::Mat flat(1, 2, CV_8UC1, cv::Scalar(0));  // no edge: P2' = P2
  const reference::Volume L = reference::path_costs(C, flat, reference::Path::kA, p1, p2, 0);
  std::vector<int> out(D);
  for (int d = 0; d < D; ++d) out[d] = L.at(0, 1, d);
  return out;
}
int reference_subpixel(int winner, int disparities, int sm, int s0, int sp, SubpixelFit fit) {
  return reference::subpixel_word(winner, disparities, sm, s0, sp, fit);
}

int reference_p2(int p1, int p2, int edge_threshold, int intensity_step) {
  return reference::edge_p2(p1, p2, edge_threshold, intensity_step, 0);
}

const Stages kModel{"model", model_census, model_step, model_subpixel, model_p2};
const Stages kReference{"reference", reference_census, reference_step, reference_subpixel,
                        reference_p2};

class HandCases : public ::testing::TestWithParam<Stages> {};

// 5 x 5 patch, centre 50 at (2, 2).
cv::Mat patch() {
  const std::uint8_t v[5][5] = {{10, 20, 30, 40, 50},
                                {60, 70, 80, 90, 100},
                                {110, 120, 50, 130, 140},
                                {5, 15, 25, 35, 45},
                                {55, 65, 75, 85, 95}};
  cv::Mat m(5, 5, CV_8UC1);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 5; ++x) m.at<std::uint8_t>(y, x) = v[y][x];
  return m;
}

TEST_P(HandCases, CensusBitOrder5x5) {
  // Raster order, top-left neighbour = bit 23. Row 0: 10 20 30 40 < 50, 50 not: bits 23..20 set,
  // 19 clear; rows 1, 2: none; row 3: all five (bits 9..5); row 4: none.
  EXPECT_EQ(GetParam().census(patch(), 2, 2, CensusWindow::k5x5), 0xF003E0u);
}

TEST_P(HandCases, CensusBorderNeighboursAreZero) {
  // Pixel (1, 1) = 70: row -1 and column -1 are outside. Row 0: 10 20 30 40 (bits 17..14);
  // row 1: 60 (bit 12); row 2: 50 (bit 6); row 3: 5 15 25 35 (bits 3..0).
  EXPECT_EQ(GetParam().census(patch(), 1, 1, CensusWindow::k5x5), 0x3D04Fu);
  // Pixel (0, 0) = 10: nothing inside is darker.
  EXPECT_EQ(GetParam().census(patch(), 0, 0, CensusWindow::k5x5), 0u);
  // Pixel (4, 4) = 95: only rows 2..4, columns 2..4 are inside. Row 2 (k 0..2): 50 130 140 ->
  // k 0 (bit 23); row 3 (k 5..7): 25 35 45 -> bits 18..16; row 4 (k 10, 11): 75 85 -> bits 13, 12.
  EXPECT_EQ(GetParam().census(patch(), 4, 4, CensusWindow::k5x5),
            (1u << 23) | (1u << 18) | (1u << 17) | (1u << 16) | (1u << 13) | (1u << 12));
}

TEST_P(HandCases, CensusBitOrder7x7And9x7) {
  // 7 x 7 at the centre: the patch is the middle 5 x 5; k 8..11 (row 0: 10 20 30 40) -> bits
  // 39..36, k 28..32 (row 3) -> bits 19..15.
  EXPECT_EQ(GetParam().census(patch(), 2, 2, CensusWindow::k7x7), 0xF000000000ull | 0xF8000ull);
  // 9 x 7: k 11..14 -> bits 50..47, k 37..41 -> bits 24..20.
  EXPECT_EQ(GetParam().census(patch(), 2, 2, CensusWindow::k9x7), (0xFull << 47) | (0x1Full << 20));
}

TEST_P(HandCases, SgmStepKnownNumbers) {
  std::vector<int> prev(32, 200);
  const int head[6] = {20, 5, 30, 9, 8, 50};
  for (int d = 0; d < 6; ++d) prev[d] = head[d];
  std::vector<int> cost(32, 0);
  for (int d = 0; d < 6; ++d) cost[d] = d + 1;
  // m = 5, P1 = 3, m + P2 = 25.
  std::vector<int> expected(32, 20);  // 0 + min(200, 203, 203, 25) - 5
  const int head_out[6] = {4, 2, 6, 8, 8, 12};
  for (int d = 0; d < 6; ++d) expected[d] = head_out[d];
  EXPECT_EQ(GetParam().step(prev, cost, 3, 20), expected);
}

TEST_P(HandCases, SgmStepLastDisparityAndLimits) {
  {
    std::vector<int> prev(32, 100);
    prev[31] = 50;
    prev[30] = 60;
    const std::vector<int> cost(32, 1);
    std::vector<int> expected(32, 51);
    expected[31] = 1;   // min(50, 60+7, 150) - 50
    expected[30] = 8;   // min(60, 107, 57, 150) - 50 = 7
    expected[29] = 18;  // min(100, 107, 67, 150) - 50 = 17
    EXPECT_EQ(GetParam().step(prev, cost, 7, 100), expected);
  }
  {
    // P1 = P2 = 0: everything reaches m, L = C.
    std::vector<int> prev(64);
    std::vector<int> cost(64);
    for (int d = 0; d < 64; ++d) {
      prev[d] = (d * 37) % 256;
      cost[d] = (d * 11) % 63;
    }
    EXPECT_EQ(GetParam().step(prev, cost, 0, 0), cost);
  }
  {
    // The maxima: L reaches N + P2 = 62 + 193 = 255, the largest 8-bit path value.
    std::vector<int> prev(128, 255);
    prev[0] = 0;
    const std::vector<int> cost(128, 62);
    std::vector<int> expected(128, 255);
    expected[0] = 62;
    expected[1] = 62 + 127;
    EXPECT_EQ(GetParam().step(prev, cost, 127, 193), expected);
    EXPECT_EQ(GetParam().step(std::vector<int>(128, 255), cost, 127, 193), cost);
  }
  {
    // One above the bound (P2 = 194 with N = 62): a path value of 256 does not fit 8 bits, and
    // both implementations refuse it instead of wrapping.
    std::vector<int> prev(64, 255);
    prev[0] = 0;
    const std::vector<int> cost(64, 62);
    EXPECT_THROW(GetParam().step(prev, cost, 127, 194), glasses::Error);
  }
}

TEST_P(HandCases, EdgeAdaptiveP2) {
  const auto& s = GetParam();
  EXPECT_EQ(s.p2(10, 120, 8, 8), 60);  // step >= E: P2 >> 1
  EXPECT_EQ(s.p2(10, 120, 8, 255), 60);
  EXPECT_EQ(s.p2(10, 120, 8, 7), 120);  // below E
  EXPECT_EQ(s.p2(10, 120, 8, 0), 120);
  EXPECT_EQ(s.p2(10, 120, 0, 255), 120);  // E = 0: off
  EXPECT_EQ(s.p2(100, 120, 1, 1), 100);   // never below P1
  EXPECT_EQ(s.p2(21, 41, 4, 6), 21);
  EXPECT_EQ(s.p2(20, 41, 4, 6), 20);  // 41 >> 1 = 20
  EXPECT_EQ(s.p2(0, 1, 1, 1), 0);
  EXPECT_EQ(s.p2(127, 255, 255, 255), 127);
  EXPECT_EQ(s.p2(127, 255, 255, 254), 255);
}

TEST_P(HandCases, SubpixelNoInterpolationAtTheEnds) {
  const auto& s = GetParam();
  for (const auto fit : {SubpixelFit::kEquiangular, SubpixelFit::kParabola}) {
    EXPECT_EQ(s.subpixel(0, 64, 0, 10, 50, fit), 0);  // d* = 0 -> value 0
    EXPECT_EQ(s.subpixel(63, 64, 50, 10, 0, fit), 504);
    EXPECT_EQ(s.subpixel(31, 32, 11, 10, 0, fit), 248);
    EXPECT_EQ(s.subpixel(127, 128, 300, 10, 0, fit), 1016);
  }
}

TEST_P(HandCases, SubpixelRounding) {
  const auto& s = GetParam();
  for (const auto fit : {SubpixelFit::kEquiangular, SubpixelFit::kParabola}) {
    EXPECT_EQ(s.subpixel(10, 64, 130, 100, 130, fit), 80);  // equal neighbours: offset 0
    EXPECT_EQ(s.subpixel(10, 64, 130, 100, 100, fit), 84);  // Sp == S0: +1/2 -> +4
    EXPECT_EQ(s.subpixel(1, 32, 101, 100, 100, fit), 12);
    EXPECT_EQ(s.subpixel(30, 32, 900, 0, 0, fit), 244);
  }
  const auto eq = SubpixelFit::kEquiangular;
  // Equiangular q = 2 (max(Sm, Sp) - S0); a = Sm - S0, b = Sp - S0.
  EXPECT_EQ(s.subpixel(10, 64, 108, 100, 107, eq), 81);  // 8 * 1/16 = 0.5 -> 1
  EXPECT_EQ(s.subpixel(10, 64, 107, 100, 108, eq), 79);  // -0.5 -> -1
  EXPECT_EQ(s.subpixel(10, 64, 108, 100, 105, eq), 82);  // 8 * 3/16 = 1.5 -> 2
  EXPECT_EQ(s.subpixel(10, 64, 105, 100, 108, eq), 78);
  EXPECT_EQ(s.subpixel(10, 64, 108, 100, 103, eq), 83);  // 2.5 -> 3
  EXPECT_EQ(s.subpixel(10, 64, 108, 100, 101, eq), 84);  // 3.5 -> 4
  EXPECT_EQ(s.subpixel(10, 64, 101, 100, 108, eq), 76);  // -3.5 -> -4
  EXPECT_EQ(s.subpixel(10, 64, 109, 100, 108, eq), 80);  // 8/18 = 0.44 -> 0
  EXPECT_EQ(s.subpixel(10, 64, 107, 100, 106, eq), 81);  // 8/14 = 0.57 -> 1
  EXPECT_EQ(s.subpixel(1, 32, 1, 0, 100, eq), 4);        // 8 * -99/200 = -3.96 -> -4
  const auto pa = SubpixelFit::kParabola;
  // Parabola q = 2 (a + b).
  EXPECT_EQ(s.subpixel(10, 64, 109, 100, 107, pa), 81);  // 8 * 2/32 = 0.5 -> 1
  EXPECT_EQ(s.subpixel(10, 64, 107, 100, 109, pa), 79);
  EXPECT_EQ(s.subpixel(10, 64, 111, 100, 105, pa), 82);  // 8 * 6/32 = 1.5 -> 2
  EXPECT_EQ(s.subpixel(10, 64, 113, 100, 103, pa), 83);  // 2.5 -> 3
  EXPECT_EQ(s.subpixel(10, 64, 115, 100, 101, pa), 84);  // 3.5 -> 4
  EXPECT_EQ(s.subpixel(10, 64, 101, 100, 115, pa), 76);  // -3.5 -> -4
  EXPECT_EQ(s.subpixel(10, 64, 108, 100, 107, pa), 80);  // 8/30 = 0.27 -> 0
  EXPECT_EQ(s.subpixel(10, 64, 1268, 0, 1, pa), 84);     // 8 * 1267/2538 = 3.99 -> 4
}

INSTANTIATE_TEST_SUITE_P(Both, HandCases, ::testing::Values(kModel, kReference),
                         [](const ::testing::TestParamInfo<Stages>& param_info) {
                           return param_info.param.name;
                         });

TEST(StagesModelVsReference, CensusEveryPixelEveryWindow) {
  for (const auto window : {CensusWindow::k5x5, CensusWindow::k7x7, CensusWindow::k9x7}) {
    for (const auto& [w, h] : {std::pair{13, 9}, std::pair{6, 4}, std::pair{31, 17}}) {
      const test::ImagePair p = test::random_shifted_pair(w, h, 4, 77u + w);
      // Few grey levels, so that equal neighbours (bit 0) are common.
      const cv::Mat image = p.left / 64;
      const reference::CensusImage codes = reference::census(image, window);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          ASSERT_EQ(model::census_code(image, x, y, window), codes.at(y, x))
              << stereo::to_string(window) << " at (x " << x << ", y " << y << ") of " << w << "x"
              << h;
        }
      }
    }
  }
}

TEST(StagesModelVsReference, SgmStepRandom) {
  std::mt19937 gen(12345);
  for (int trial = 0; trial < 300; ++trial) {
    const int D = 32 << (trial % 3);
    const int p1 = std::uniform_int_distribution<int>(0, 127)(gen);
    const int p2 = std::uniform_int_distribution<int>(p1, stereo::max_p2(CensusWindow::k9x7))(gen);
    const int n = std::uniform_int_distribution<int>(0, 62)(gen);
    std::uniform_int_distribution<int> cost_value(0, n);
    std::uniform_int_distribution<int> base(0, 62);
    std::uniform_int_distribution<int> extra(0, p2);
    std::vector<int> prev(D);
    std::vector<int> cost(D);
    for (int d = 0; d < D; ++d) {
      prev[d] = base(gen) + extra(gen);  // a valid path value: C + 0 .. P2
      cost[d] = cost_value(gen);
    }
    ASSERT_EQ(model_step(prev, cost, p1, p2), reference_step(prev, cost, p1, p2))
        << "trial " << trial << " D " << D << " P1 " << p1 << " P2 " << p2;
  }
}

TEST(StagesModelVsReference, SubpixelExhaustiveSmallCosts) {
  int cases = 0;
  for (const auto fit : {SubpixelFit::kEquiangular, SubpixelFit::kParabola}) {
    for (const int winner : {1, 2, 17, 30}) {
      for (int s0 = 0; s0 <= 20; s0 += 4) {
        for (int a = 1; a <= 40; ++a) {
          for (int b = 0; b <= 40; ++b) {
            const int m = model::subpixel_value(winner, 32, s0 + a, s0, s0 + b, fit);
            const int r = reference::subpixel_word(winner, 32, s0 + a, s0, s0 + b, fit);
            ASSERT_EQ(m, r) << "d* " << winner << " Sm " << s0 + a << " S0 " << s0 << " Sp "
                            << s0 + b << " " << stereo::to_string(fit);
            ++cases;
          }
        }
      }
    }
  }
  EXPECT_EQ(cases, 2 * 4 * 6 * 40 * 41);
}

}  // namespace
}  // namespace glasses

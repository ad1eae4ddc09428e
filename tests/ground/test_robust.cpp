// SPDX-License-Identifier: Apache-2.0
// The robust estimator on constructed data with known answers: every variant, the degeneracy check,
// T(d,d), MSAC, adaptive termination, refinement, statistics, reproducibility, a 3-point model, and
// the confidence actually reached over 1000 seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ablation.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/ground/robust.hpp"
#include "glasses/ground/synthetic.hpp"
#include "plane_model.hpp"

namespace glasses::ground {
namespace {

using testing::variant;

TEST(RequiredHypotheses, KnownValues) {
  EXPECT_NEAR(required_hypotheses(0.5, 2, 0.99), std::log(0.01) / std::log(0.75), 1e-12);
  EXPECT_NEAR(required_hypotheses(0.5, 3, 0.99), std::log(0.01) / std::log(0.875), 1e-12);
  EXPECT_NEAR(required_hypotheses(0.3, 2, 0.99), 48.8, 0.1);
  EXPECT_NEAR(required_hypotheses(0.3, 3, 0.99), 168.3, 0.1);
  EXPECT_EQ(required_hypotheses(1.0, 2, 0.99), 1.0);
  EXPECT_TRUE(std::isinf(required_hypotheses(0.0, 2, 0.99)));
}

TEST(Rng, ReproducibleAndBounded) {
  Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const auto x = a.below(17);
    EXPECT_EQ(x, b.below(17));
    EXPECT_LT(x, 17u);
    differs |= x != c.below(17);
  }
  EXPECT_TRUE(differs);
}

// Exact line with exact outliers: every variant must return the line exactly.
class EveryVariant : public ::testing::TestWithParam<int> {};

TEST_P(EveryVariant, ExactLineWithOutliers) {
  Rng rng(7);
  std::vector<WeightedPoint> pts;
  for (int x = 0; x < 100; ++x) pts.push_back({double(x), 0.3 * x + 5.0, 1.0});
  for (int i = 0; i < 60; ++i) pts.push_back({double(rng.below(100)), 50.0 * rng.uniform(), 1.0});
  LineModel model;
  model.slope_min = 0.0;
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> r;
  RansacConfig cfg = variant(GetParam(), 0.1);
  ASSERT_TRUE(est.estimate(model, pts, cfg, rng, r));
  EXPECT_NEAR(r.params[0], 0.3, 1e-9);
  EXPECT_NEAR(r.params[1], 5.0, 1e-9);
  EXPECT_GE(r.inliers, 100);
  EXPECT_NEAR(r.inlier_ratio, r.inliers / 160.0, 1e-12);
  const RansacStats& s = r.stats;
  EXPECT_EQ(s.samples, s.hypotheses + s.degenerate);
  EXPECT_EQ(s.hypotheses >= s.verified + s.pretest_rejected, true);
  if (!cfg.pretest) {
    EXPECT_EQ(s.pretest_rejected, 0);
  }
  if (!cfg.degeneracy_check) {
    EXPECT_EQ(s.degenerate, 0);
  }
  if (!cfg.adaptive) {
    EXPECT_EQ(s.hypotheses, cfg.max_hypotheses);
  }
}

INSTANTIATE_TEST_SUITE_P(Variants, EveryVariant, ::testing::Range(0, testing::kVariants));

TEST(Degeneracy, SameAndNeighbouringRowsAreNeverVerified) {
  // Two points per row: every sample within one row pair is degenerate.
  std::vector<WeightedPoint> pts;
  for (int x = 0; x < 4; ++x) {
    pts.push_back({double(x), 1.0 * x, 1.0});
    pts.push_back({double(x), 1.0 * x + 10, 1.0});
  }
  LineModel model;  // min_dx = 2: rows 0-1, 1-2, 2-3 and equal rows are degenerate
  RansacConfig cfg = variant(1, 0.1);
  cfg.max_hypotheses = 50;
  Rng rng(3);
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> r;
  est.estimate(model, pts, cfg, rng, r);
  EXPECT_GT(r.stats.degenerate, 0);
  // Every verified hypothesis came from rows >= 2 apart: a slope of 1 or (1x+10 vs 1x) +-5 per row.
  EXPECT_EQ(r.stats.point_evaluations,
            static_cast<std::int64_t>(r.stats.verified) * 8 + (r.found ? 8 : 0));
}

TEST(Degeneracy, WrongSlopeSignIsDiscarded) {
  // The strongest structure has a negative slope; the ground line (positive) is weaker.
  std::vector<WeightedPoint> pts;
  for (int x = 0; x < 100; ++x) pts.push_back({double(x), 60.0 - 0.4 * x, 1.0});
  for (int x = 0; x < 100; x += 2) pts.push_back({double(x), 0.3 * x + 5.0, 1.0});
  LineModel model;
  model.slope_min = 0.0;
  for (int step : {0, 1}) {
    RansacConfig cfg = variant(step, 0.1);
    cfg.max_hypotheses = 200;
    Rng rng(11);
    RobustEstimator<LineModel> est;
    RansacResult<LineModel::Params> r;
    ASSERT_TRUE(est.estimate(model, pts, cfg, rng, r));
    if (step == 0) {
      EXPECT_NEAR(r.params[0], -0.4, 1e-9);  // plain RANSAC takes the implausible structure
    } else {
      EXPECT_NEAR(r.params[0], 0.3, 1e-9);
      EXPECT_NEAR(r.params[1], 5.0, 1e-9);
      EXPECT_GT(r.stats.degenerate, 0);
    }
  }
}

TEST(Pretest, RejectsBadHypothesesCheaply) {
  Rng data_rng(5);
  auto data = synthetic::make_line_data(300, 0.5, 0.3, 2.0, 0.2, 120, 60.0, data_rng);
  LineModel model;
  model.slope_min = 0.0;
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> without, with;
  RansacConfig a = variant(1, 0.5), b = variant(2, 0.5);
  a.max_hypotheses = b.max_hypotheses = 200;
  Rng r1(9), r2(9);
  est.estimate(model, data.points, a, r1, without);
  est.estimate(model, data.points, b, r2, with);
  EXPECT_EQ(with.stats.hypotheses, 200);
  EXPECT_GT(with.stats.pretest_rejected, 80);
  EXPECT_EQ(with.stats.verified + with.stats.pretest_rejected, with.stats.hypotheses);
  EXPECT_LT(with.stats.point_evaluations, without.stats.point_evaluations / 2);
  // d = 3: still more rejections.
  RansacConfig c = b;
  c.pretest_points = 3;
  RansacResult<LineModel::Params> with3;
  Rng r3(9);
  est.estimate(model, data.points, c, r3, with3);
  EXPECT_GT(with3.stats.pretest_rejected, with.stats.pretest_rejected);
}

TEST(Adaptive, StopsAtTheBoundOfTheBestInlierRatio) {
  Rng data_rng(6);
  auto data = synthetic::make_line_data(200, 0.7, 0.3, 2.0, 0.1, 120, 60.0, data_rng);
  LineModel model;
  model.slope_min = 0.0;
  for (bool pretest : {false, true}) {
    RansacConfig cfg = variant(4, 0.4);
    cfg.pretest = pretest;
    cfg.max_hypotheses = 1000;
    Rng rng(4);
    RobustEstimator<LineModel> est;
    RansacResult<LineModel::Params> r;
    ASSERT_TRUE(est.estimate(model, data.points, cfg, rng, r));
    // The final bound comes from the best hypothesis' inlier ratio, with eps^(m+d) under T(d,d).
    EXPECT_LT(r.stats.hypotheses, 100);
    EXPECT_EQ(r.stats.hypotheses, r.stats.hypothesis_limit);
    const double bound = required_hypotheses(0.6, pretest ? 3 : 2, 0.99);
    EXPECT_LE(r.stats.hypotheses, std::ceil(bound)) << pretest;
  }
}

TEST(WeightedSampling, HeavyInliersCutTheHypothesesAndKeepTheLine) {
  // 30 % of the points are inliers but they carry 90 % of the weight (v-disparity: ground cells
  // have large counts, clutter small ones).
  Rng data_rng(21);
  auto data = synthetic::make_line_data(200, 0.3, 0.3, 2.0, 0.1, 120, 60.0, data_rng);
  for (auto& p : data.points) {
    p.w = std::abs(p.y - (0.3 * p.x + 2.0)) < 0.5 ? 21.0 : 1.0;
  }
  LineModel model;
  model.slope_min = 0.15;
  model.slope_max = 0.6;
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> uniform, weighted;
  RansacConfig cfg = variant(6, 0.5);
  Rng r1(3), r2(3);
  ASSERT_TRUE(est.estimate(model, data.points, cfg, r1, uniform));
  cfg.weighted_sampling = true;
  ASSERT_TRUE(est.estimate(model, data.points, cfg, r2, weighted));
  EXPECT_NEAR(weighted.params[0], 0.3, 0.01);
  EXPECT_NEAR(weighted.params[1], 2.0, 0.5);
  // eps_w ~ 0.9 instead of 0.3: the T(1,1) bound drops from ~170 to a handful.
  EXPECT_LT(weighted.stats.hypotheses * 5, uniform.stats.hypotheses);
  EXPECT_LT(weighted.stats.point_evaluations * 3, uniform.stats.point_evaluations);
  // Non-positive weights fall back to uniform draws (and stay valid).
  auto zero = data.points;
  zero[0].w = 0;
  Rng r3(3);
  ASSERT_TRUE(est.estimate(model, zero, cfg, r3, weighted));
  EXPECT_NEAR(weighted.params[0], 0.3, 0.01);
}

TEST(Msac, MoreAccurateThanCountingOnNoisyData) {
  // Same hypotheses (same seed), inlier counting vs truncated quadratic cost, no refinement.
  double err_count = 0, err_msac = 0;
  for (int seed = 0; seed < 200; ++seed) {
    Rng data_rng(1000 + seed);
    auto data = synthetic::make_line_data(200, 0.5, 0.3, 2.0, 0.3, 120, 60.0, data_rng);
    LineModel model;
    model.slope_min = 0.0;
    RobustEstimator<LineModel> est;
    for (int step : {2, 3}) {
      RansacConfig cfg = variant(step, 0.9);
      Rng rng(seed);
      RansacResult<LineModel::Params> r;
      est.estimate(model, data.points, cfg, rng, r);
      const double e = synthetic::line_error(r.params[0], r.params[1], 0.3, 2.0, 120);
      (step == 2 ? err_count : err_msac) += e;
    }
  }
  EXPECT_LT(err_msac, err_count);
}

TEST(Refine, WeightedLeastSquaresOnInliers) {
  // Noisy line: refinement gets closer than the best minimal sample.
  Rng data_rng(8);
  auto data = synthetic::make_line_data(400, 0.6, 0.3, 2.0, 0.2, 120, 60.0, data_rng);
  LineModel model;
  model.slope_min = 0.0;
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> raw, refined;
  Rng r1(2), r2(2);
  est.estimate(model, data.points, variant(4, 0.5), r1, raw);
  est.estimate(model, data.points, variant(5, 0.5), r2, refined);
  const double e_raw = synthetic::line_error(raw.params[0], raw.params[1], 0.3, 2.0, 120);
  const double e_ref = synthetic::line_error(refined.params[0], refined.params[1], 0.3, 2.0, 120);
  EXPECT_LT(e_ref, e_raw);
  EXPECT_LT(e_ref, 0.1);
  // Weights: a heavy point pulls the LS fit.
  std::vector<WeightedPoint> pts{{0, 0, 1}, {10, 10, 1}, {20, 20, 1}, {20, 21, 3}};
  std::vector<int> idx{0, 1, 2, 3};
  LineModel::Params p;
  ASSERT_TRUE(model.fit_least_squares(pts, idx, p));
  pts[3].w = 1;
  LineModel::Params q;
  ASSERT_TRUE(model.fit_least_squares(pts, idx, q));
  EXPECT_GT(p[0], q[0]);
}

TEST(Estimator, ReproducibleWithSeedAndSafeOnTinyInput) {
  Rng data_rng(12);
  auto data = synthetic::make_line_data(150, 0.4, 0.3, 2.0, 0.2, 120, 60.0, data_rng);
  LineModel model;
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> a, b;
  Rng r1(77), r2(77);
  est.estimate(model, data.points, variant(5, 0.5), r1, a);
  est.estimate(model, data.points, variant(5, 0.5), r2, b);
  EXPECT_EQ(a.params, b.params);
  EXPECT_EQ(a.stats.point_evaluations, b.stats.point_evaluations);
  EXPECT_EQ(a.stats.hypotheses, b.stats.hypotheses);
  std::vector<WeightedPoint> one{{1, 1, 1}};
  RansacResult<LineModel::Params> c;
  EXPECT_FALSE(est.estimate(model, one, variant(5, 0.5), r1, c));
  std::vector<WeightedPoint> same_row{{1, 1, 1}, {1, 2, 1}, {1, 3, 1}};
  EXPECT_FALSE(est.estimate(model, same_row, variant(5, 0.5), r1, c));  // all degenerate, bounded
  EXPECT_FALSE(c.found);
}

TEST(Estimator, GenericOverAThreePointPlaneModel) {
  Rng rng(21);
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -1.0, 0.2).normalized();
  const double c = -1.5;
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d p(4 * rng.uniform() - 2, 0, 1 + 10 * rng.uniform());
    p.y() = (c - n.x() * p.x() - n.z() * p.z()) / n.y();
    pts.push_back(p);
  }
  for (int i = 0; i < 200; ++i) {
    pts.emplace_back(4 * rng.uniform() - 2, 3 * rng.uniform() - 1.5, 1 + 10 * rng.uniform());
  }
  testing::PlaneModel model;
  model.max_normal_angle_cos = 0.9;
  RobustEstimator<testing::PlaneModel> est;
  RansacResult<testing::PlaneModel::Params> r;
  RansacConfig cfg;
  cfg.threshold = 0.01;
  ASSERT_TRUE(est.estimate(model, pts, cfg, rng, r));
  const double sgn = r.params.head<3>().dot(n) > 0 ? 1 : -1;
  EXPECT_NEAR((sgn * r.params.head<3>() - n).norm(), 0, 1e-9);
  EXPECT_NEAR(sgn * r.params[3], c, 1e-9);
  EXPECT_GE(r.inliers, 300);
}

// The ablation's baseline (tests/ground/ablation.hpp) must be standard adaptive RANSAC with a
// least-squares refit: it stops much earlier on easy data than on hard data, below the cap, and the
// refit lowers the line error; the full configuration is the detector's.
TEST(AblationBaseline, AdaptiveTerminationStopsEarlierOnEasyData) {
  constexpr int kCap = 1000, kSeeds = 100;
  const RansacConfig cfg = testing::baseline(0.5, kCap);
  EXPECT_FALSE(cfg.degeneracy_check || cfg.pretest || cfg.msac || cfg.early_exit ||
               cfg.weighted_sampling);
  LineModel model;
  model.slope_min = 0.15;
  model.slope_max = 0.6;
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> r;
  double hypotheses[2] = {0, 0};
  for (int hard = 0; hard < 2; ++hard) {
    for (int seed = 0; seed < kSeeds; ++seed) {
      Rng data_rng(7000 + seed);
      auto data =
          synthetic::make_line_data(200, hard ? 0.3 : 0.8, 0.3, 2.0, 0.2, 120, 60.0, data_rng);
      Rng rng(seed + 1);
      ASSERT_TRUE(est.estimate(model, data.points, cfg, rng, r));
      // Stopped by the adaptive bound (the count reached it; it may have fallen below the count
      // when a later hypothesis was better), not by the cap.
      EXPECT_GE(r.stats.hypotheses, r.stats.hypothesis_limit);
      EXPECT_LT(r.stats.hypothesis_limit, kCap);
      hypotheses[hard] += r.stats.hypotheses;
    }
  }
  // eps = 0.8: about 5 hypotheses (eta = 0.99, m = 2); eps = 0.3: about 49.
  EXPECT_LT(hypotheses[0] / kSeeds, 10.0);
  EXPECT_GT(hypotheses[1] / kSeeds, 30.0);
  EXPECT_LT(hypotheses[0] * 4, hypotheses[1]);
}

TEST(AblationBaseline, LeastSquaresRefitLowersTheError) {
  constexpr int kSeeds = 200;
  LineModel model;
  model.slope_min = 0.15;
  model.slope_max = 0.6;
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> r;
  const RansacConfig with_refit = testing::baseline(0.5, 200);
  RansacConfig without_refit = with_refit;
  without_refit.refine = false;
  double error[2] = {0, 0};
  for (int seed = 0; seed < kSeeds; ++seed) {
    Rng data_rng(9000 + seed);
    auto data = synthetic::make_line_data(200, 0.5, 0.3, 2.0, 0.2, 120, 60.0, data_rng);
    for (int refit = 0; refit < 2; ++refit) {
      Rng rng(seed + 1);  // the same hypotheses: only the refit differs
      ASSERT_TRUE(est.estimate(model, data.points, refit ? with_refit : without_refit, rng, r));
      error[refit] += synthetic::line_error(r.params[0], r.params[1], 0.3, 2.0, 120);
    }
  }
  EXPECT_LT(error[1], 0.6 * error[0]) << "mean line error with refit " << error[1] / kSeeds
                                      << " px, without " << error[0] / kSeeds << " px";
}

TEST(AblationBaseline, FullConfigurationIsTheDetectors) {
  const RansacConfig full = testing::full(0.5, 300);
  const RansacConfig detector = GroundConfig{}.ransac;
  EXPECT_EQ(full.degeneracy_check, detector.degeneracy_check);
  EXPECT_EQ(full.pretest, detector.pretest);
  EXPECT_EQ(full.pretest_points, detector.pretest_points);
  EXPECT_EQ(full.msac, detector.msac);
  EXPECT_EQ(full.adaptive, detector.adaptive);
  EXPECT_EQ(full.early_exit, detector.early_exit);
  EXPECT_EQ(full.weighted_sampling, detector.weighted_sampling);
  EXPECT_EQ(full.refine, detector.refine);
  EXPECT_EQ(full.refine_iterations, detector.refine_iterations);
  EXPECT_EQ(full.confidence, detector.confidence);
}

// Confidence actually reached: over 1000 seeds, with eta = 0.95 and the inlier ratio of the data,
// every variant finds the line (error <= 2 t) at least about eta of the time.
class Confidence : public ::testing::TestWithParam<int> {};

TEST_P(Confidence, SuccessRateReachesEta) {
  constexpr double kEta = 0.95, kEps = 0.4, kT = 0.5;
  int ok = 0;
  LineModel model;
  model.slope_min = 0.0;
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> r;
  std::int64_t evaluations = 0;
  for (int seed = 0; seed < 1000; ++seed) {
    Rng data_rng(50000 + seed);
    auto data = synthetic::make_line_data(150, kEps, 0.3, 2.0, 0.15, 120, 60.0, data_rng);
    Rng rng(seed);
    est.estimate(model, data.points, variant(GetParam(), kT, kEps, kEta), rng, r);
    ok += r.found && synthetic::line_error(r.params[0], r.params[1], 0.3, 2.0, 120) <= 2 * kT;
    evaluations += r.stats.point_evaluations;
  }
  RecordProperty("point_evaluations", std::to_string(evaluations));
  // Plain RANSAC falls short: all-inlier samples on neighbouring rows give wrong lines, which the
  // formula (every all-inlier sample is good) does not know about; the degeneracy check fixes that.
  const double slack = GetParam() == 0 ? 0.06 : 0.02;
  EXPECT_GE(ok, static_cast<int>(1000 * (kEta - slack))) << testing::kVariantNames[GetParam()];
  std::printf("%-20s success %.3f, point evaluations %lld\n", testing::kVariantNames[GetParam()],
              ok / 1000.0, static_cast<long long>(evaluations));
}

INSTANTIATE_TEST_SUITE_P(Variants, Confidence, ::testing::Range(0, testing::kVariants));

}  // namespace
}  // namespace glasses::ground

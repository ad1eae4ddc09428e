// SPDX-License-Identifier: Apache-2.0
// The cumulative estimator variants of the RANSAC ablation (tests and bench_ground_ablation).
#pragma once

#include <cmath>

#include "glasses/ground/robust.hpp"

namespace glasses::ground::testing {

inline constexpr int kVariants = 8;
inline constexpr const char* kVariantNames[kVariants] = {
    "plain RANSAC", "+ degeneracy", "+ T(1,1)",     "+ MSAC",
    "+ adaptive",   "+ LS refine",  "+ early exit", "+ weighted sampling (full)"};

/// Variant `step` (0..7): each adds one feature to the previous. Without adaptive termination the
/// hypothesis count is fixed to reach confidence eta at the worst expected inlier ratio eps_min
/// (with T(d,d) counted in the exponent: eps^(m+d)).
inline RansacConfig variant(int step, double threshold, double eps_min = 0.3, double eta = 0.99) {
  RansacConfig c;
  c.threshold = threshold;
  c.confidence = eta;
  c.degeneracy_check = step >= 1;
  c.pretest = step >= 2;
  c.pretest_points = 1;
  c.msac = step >= 3;
  c.adaptive = step >= 4;
  c.refine = step >= 5;
  c.early_exit = step >= 6;
  c.weighted_sampling = step >= 7;
  const int m = 2 + (c.pretest ? c.pretest_points : 0);
  c.max_hypotheses = static_cast<int>(std::ceil(required_hypotheses(eps_min, m, eta)));
  return c;
}

/// The features the full estimator adds to standard RANSAC, each a switch of RansacConfig.
enum class Feature { kDegeneracy, kPretest, kMsac, kEarlyExit, kWeightedSampling, kCount };
inline constexpr int kFeatures = static_cast<int>(Feature::kCount);
inline constexpr const char* kFeatureNames[kFeatures] = {"degeneracy check", "T(1,1) pre-test",
                                                         "MSAC", "early exit", "weighted sampling"};

inline void set_feature(RansacConfig& c, Feature f, bool on) {
  switch (f) {
    case Feature::kDegeneracy:
      c.degeneracy_check = on;
      break;
    case Feature::kPretest:
      c.pretest = on;
      c.pretest_points = 1;
      break;
    case Feature::kMsac:
      c.msac = on;
      break;
    case Feature::kEarlyExit:
      c.early_exit = on;
      break;
    case Feature::kWeightedSampling:
      c.weighted_sampling = on;
      break;
    case Feature::kCount:
      break;
  }
}

/// The fair baseline: standard adaptive RANSAC (inlier counting, termination from the best inlier
/// ratio at confidence eta) with a least-squares refit of the inliers; none of the features above.
/// `cap` bounds the hypotheses of every configuration alike.
inline RansacConfig baseline(double threshold, int cap, double eta = 0.99) {
  RansacConfig c;
  c.threshold = threshold;
  c.confidence = eta;
  c.max_hypotheses = cap;
  c.adaptive = true;
  c.refine = true;
  for (int f = 0; f < kFeatures; ++f) set_feature(c, static_cast<Feature>(f), false);
  return c;
}

/// The full estimator as the detector runs it (every feature on), with the same cap.
inline RansacConfig full(double threshold, int cap, double eta = 0.99) {
  RansacConfig c = baseline(threshold, cap, eta);
  for (int f = 0; f < kFeatures; ++f) set_feature(c, static_cast<Feature>(f), true);
  return c;
}

}  // namespace glasses::ground::testing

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

}  // namespace glasses::ground::testing

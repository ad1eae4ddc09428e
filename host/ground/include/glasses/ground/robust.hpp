// SPDX-License-Identifier: Apache-2.0
// Robust estimation framework generic over the model: RANSAC with a degeneracy check at sampling,
// the randomized R-RANSAC T(d,d) pre-test (Matas & Chum), MSAC cost, adaptive termination and
// least-squares refinement, each switchable (docs/ground.md, "Robust estimation").
// Allocation-free after reserve(): the workspace grows only when a call has more points than
// before.
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace glasses::ground {

/// Small, fast, seedable generator (splitmix64) with the same sequence on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) : state_(seed) {}
  void seed(std::uint64_t s) { state_ = s; }
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  /// Uniform integer in [0, n), n > 0 (Lemire's multiply-shift, bias < 2^-32 for n < 2^32).
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }
  /// Uniform double in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

/// Switches and thresholds of one estimator call.
struct RansacConfig {
  double threshold = 1.0;  ///< inlier threshold t on |residual| (model units)
  bool degeneracy_check =
      true;                  ///< discard degenerate samples / implausible models before verifying
  bool pretest = true;       ///< R-RANSAC T(d,d) pre-verification
  int pretest_points = 1;    ///< d of T(d,d)
  bool msac = true;          ///< truncated quadratic cost instead of inlier counting
  bool adaptive = true;      ///< adaptive termination from the best inlier ratio
  double confidence = 0.99;  ///< eta of the adaptive termination
  int max_hypotheses = 500;  ///< hypotheses budget (also the fixed count when !adaptive)
  bool early_exit = true;    ///< stop verifying a hypothesis once it cannot beat the best
                             ///< (exact: same result, fewer point evaluations)
  /// Draw sample and pre-test points with probability proportional to their weight (e.g. the
  /// count of a v-disparity cell) instead of uniformly; the adaptive bound then uses the inliers'
  /// share of the total weight as the inlier ratio (the probability that a draw is an inlier).
  bool weighted_sampling = false;
  bool refine = true;         ///< weighted least squares on the inliers of the best hypothesis
  int refine_iterations = 2;  ///< LS refit / inlier re-selection rounds
};

/// Counters of one call (no timing: results are reproducible).
struct RansacStats {
  int samples = 0;           ///< minimal samples drawn
  int degenerate = 0;        ///< discarded by the degeneracy check (no verification)
  int hypotheses = 0;        ///< model hypotheses counted towards termination
  int pretest_rejected = 0;  ///< dropped by T(d,d)
  int verified = 0;          ///< fully verified hypotheses
  std::int64_t point_evaluations =
      0;                     ///< residual evaluations (pre-test, verification, refinement)
  int hypothesis_limit = 0;  ///< termination bound at the end of the call
};

/// Hypotheses needed to draw an all-inlier sample with confidence eta when eps is the inlier ratio
/// and each sample draws m points (plus d pre-test points with T(d,d): eps^(m+d)).
inline double required_hypotheses(double eps, int points_per_hypothesis, double eta) {
  if (eps <= 0) return std::numeric_limits<double>::infinity();
  const double p = std::pow(std::min(eps, 1.0), points_per_hypothesis);
  if (p >= 1.0) return 1.0;
  return std::log(1.0 - eta) / std::log1p(-p);
}

/// What a model must provide to the estimator.
template <class M>
concept RobustModel = requires(const M& model, std::span<const typename M::Point> points,
                               const std::array<int, M::kSampleSize>& sample,
                               std::span<const int> indices, typename M::Params& params,
                               const typename M::Point& point) {
  { M::kSampleSize } -> std::convertible_to<int>;
  { model.degenerate(points, sample) } -> std::same_as<bool>;
  { model.fit_minimal(points, sample, params) } -> std::same_as<bool>;
  { model.plausible(std::as_const(params)) } -> std::same_as<bool>;
  { model.residual(std::as_const(params), point) } -> std::convertible_to<double>;
  { model.weight(point) } -> std::convertible_to<double>;
  { model.fit_least_squares(points, indices, params) } -> std::same_as<bool>;
};

/// 2-D point with a weight (e.g. the count of a v-disparity cell).
struct WeightedPoint {
  double x = 0;
  double y = 0;
  double w = 1;
};

/// Line y = a x + b with residual y - (a x + b). Degenerate samples: |x1 - x2| < min_dx (the same
/// or neighbouring rows for the ground line). Plausible lines: slope in [slope_min, slope_max].
struct LineModel {
  static constexpr int kSampleSize = 2;
  using Point = WeightedPoint;
  using Params = Eigen::Vector2d;  // (a, b)

  double min_dx = 2;
  double slope_min = -std::numeric_limits<double>::infinity();
  double slope_max = std::numeric_limits<double>::infinity();

  bool degenerate(std::span<const Point> p, const std::array<int, 2>& s) const {
    return std::abs(p[s[0]].x - p[s[1]].x) < min_dx;
  }
  bool fit_minimal(std::span<const Point> p, const std::array<int, 2>& s, Params& out) const {
    const Point& p0 = p[s[0]];
    const Point& p1 = p[s[1]];
    const double dx = p1.x - p0.x;
    if (dx == 0) return false;
    out[0] = (p1.y - p0.y) / dx;
    out[1] = p0.y - out[0] * p0.x;
    return true;
  }
  bool plausible(const Params& m) const { return m[0] >= slope_min && m[0] <= slope_max; }
  double residual(const Params& m, const Point& q) const { return q.y - (m[0] * q.x + m[1]); }
  double weight(const Point& q) const { return q.w; }
  bool fit_least_squares(std::span<const Point> p, std::span<const int> idx, Params& out) const {
    // Weighted normal equations, centred for conditioning.
    double sw = 0, sx = 0, sy = 0;
    for (int i : idx) {
      sw += p[i].w;
      sx += p[i].w * p[i].x;
      sy += p[i].w * p[i].y;
    }
    if (!(sw > 0)) return false;
    const double mx = sx / sw, my = sy / sw;
    double sxx = 0, sxy = 0;
    for (int i : idx) {
      const double dx = p[i].x - mx;
      sxx += p[i].w * dx * dx;
      sxy += p[i].w * dx * (p[i].y - my);
    }
    if (!(sxx > 1e-12 * sw)) return false;
    out[0] = sxy / sxx;
    out[1] = my - out[0] * mx;
    return true;
  }
};

/// Zero-initialised parameters (Eigen types do not initialise themselves).
template <class P>
P zero_params() {
  if constexpr (requires { P::Zero(); }) {
    return P::Zero();
  } else {
    return P{};
  }
}

template <class Params>
struct RansacResult {
  bool found = false;
  Params params = zero_params<Params>();
  int inliers = 0;          ///< points with |residual| <= threshold for the final parameters
  double inlier_ratio = 0;  ///< inliers / points
  double cost = 0;          ///< MSAC cost or minus the weighted inlier count of the best hypothesis
  RansacStats stats;
};

/// The estimator; keeps its workspace between calls.
template <RobustModel M>
class RobustEstimator {
 public:
  using Point = typename M::Point;
  using Params = typename M::Params;

  void reserve(std::size_t n) {
    inliers_.reserve(n);
    cumulative_.reserve(n);
  }

  /// Robust fit of `model` to `points`. Returns result.found (false when fewer points than a sample
  /// or no hypothesis survived).
  bool estimate(const M& model, std::span<const Point> points, const RansacConfig& cfg, Rng& rng,
                RansacResult<Params>& result) {
    result = RansacResult<Params>{};
    RansacStats& st = result.stats;
    constexpr int m = M::kSampleSize;
    const int n = static_cast<int>(points.size());
    if (n < m) return false;
    const double t = cfg.threshold;
    const double t2 = t * t;
    const int d = cfg.pretest ? std::max(cfg.pretest_points, 0) : 0;
    const int budget = std::max(cfg.max_hypotheses, 1);
    const int max_samples = budget * 20 + 100;  // bound when almost every sample is degenerate
    double limit = budget;
    double best_cost = std::numeric_limits<double>::infinity();
    int best_inliers = 0;
    Params best = zero_params<Params>();
    Params h = zero_params<Params>();
    std::array<int, m> sample{};
    bool have = false;
    double total_weight = 0;
    if (cfg.early_exit && !cfg.msac) {
      for (const Point& q : points) total_weight += model.weight(q);
    }
    // Weighted sampling: cumulative weights, drawn by bisection (falls back to uniform when the
    // weights are not all positive and finite).
    bool weighted = false;
    double weight_sum = 0;
    if (cfg.weighted_sampling) {
      cumulative_.clear();
      weighted = true;
      for (const Point& q : points) {
        const double w = model.weight(q);
        weighted &= w > 0 && std::isfinite(w);
        weight_sum += w;
        cumulative_.push_back(weight_sum);
      }
      weighted &= weight_sum > 0 && std::isfinite(weight_sum);
    }
    auto pick = [&]() -> int {
      if (!weighted) return static_cast<int>(rng.below(static_cast<std::uint32_t>(n)));
      const double u = rng.uniform() * weight_sum;
      const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
      return std::min(static_cast<int>(it - cumulative_.begin()), n - 1);
    };

    while (st.hypotheses < limit && st.samples < max_samples) {
      ++st.samples;
      draw(pick, sample);
      if (cfg.degeneracy_check && model.degenerate(points, sample)) {
        ++st.degenerate;
        continue;
      }
      if (!model.fit_minimal(points, sample, h)) {
        ++st.hypotheses;  // without the check a degenerate sample still costs a hypothesis
        continue;
      }
      if (cfg.degeneracy_check && !model.plausible(h)) {
        ++st.degenerate;
        continue;
      }
      ++st.hypotheses;
      if (d > 0) {
        bool pass = true;
        for (int k = 0; k < d; ++k) {
          const Point& q = points[pick()];
          ++st.point_evaluations;
          if (!(std::abs(model.residual(h, q)) <= t)) {
            pass = false;
            break;
          }
        }
        if (!pass) {
          ++st.pretest_rejected;
          continue;
        }
      }
      ++st.verified;
      double cost = 0;
      int inl = 0;
      double inl_weight = 0;
      int evaluated = 0;
      if (cfg.msac) {
        // Partial costs only grow: once cost >= best_cost the hypothesis cannot win.
        const double bail = cfg.early_exit ? best_cost : std::numeric_limits<double>::infinity();
        for (; evaluated < n && cost < bail; ++evaluated) {
          const Point& q = points[evaluated];
          const double r = model.residual(h, q);
          const double r2 = r * r;
          const double w = model.weight(q);
          inl += r2 <= t2;
          inl_weight += r2 <= t2 ? w : 0.0;
          cost += w * std::min(r2, t2);
        }
      } else {
        // Score = -(weighted inliers); bail once even all remaining points cannot beat the best.
        double remaining = cfg.early_exit ? total_weight : std::numeric_limits<double>::infinity();
        for (; evaluated < n && cost - remaining < best_cost; ++evaluated) {
          const Point& q = points[evaluated];
          const double r = model.residual(h, q);
          const double w = model.weight(q);
          remaining -= w;
          if (r * r <= t2) {
            ++inl;
            inl_weight += w;
            cost -= w;
          }
        }
      }
      st.point_evaluations += evaluated;
      if (evaluated == n && cost < best_cost) {
        best_cost = cost;
        best = h;
        best_inliers = inl;
        have = true;
        if (cfg.adaptive) {
          const double eps = weighted ? inl_weight / weight_sum : static_cast<double>(inl) / n;
          const double k = required_hypotheses(eps, m + d, cfg.confidence);
          limit = std::min(static_cast<double>(budget), std::ceil(k));
        }
      }
    }
    st.hypothesis_limit = static_cast<int>(limit);
    if (!have) return false;

    if (cfg.refine) {
      for (int it = 0; it < cfg.refine_iterations; ++it) {
        collect_inliers(model, points, best, t, st);
        if (static_cast<int>(inliers_.size()) < m) break;
        Params refined = zero_params<Params>();
        if (!model.fit_least_squares(points, inliers_, refined)) break;
        if (cfg.degeneracy_check && !model.plausible(refined)) break;
        best = refined;
      }
    }
    collect_inliers(model, points, best, t, st);
    result.found = true;
    result.params = best;
    result.inliers = static_cast<int>(inliers_.size());
    result.inlier_ratio = static_cast<double>(result.inliers) / n;
    result.cost = best_cost;
    (void)best_inliers;
    return true;
  }

  /// Indices of the inliers of the last call's final parameters.
  std::span<const int> inliers() const { return inliers_; }

 private:
  template <class Pick, std::size_t K>
  static void draw(Pick& pick, std::array<int, K>& s) {
    for (std::size_t i = 0; i < K; ++i) {
      int v;
      bool again;
      do {
        v = pick();
        again = false;
        for (std::size_t j = 0; j < i; ++j) again |= (s[j] == v);
      } while (again);
      s[i] = v;
    }
  }

  void collect_inliers(const M& model, std::span<const Point> points, const Params& p, double t,
                       RansacStats& st) {
    inliers_.clear();
    for (int i = 0; i < static_cast<int>(points.size()); ++i) {
      if (std::abs(model.residual(p, points[i])) <= t) inliers_.push_back(i);
    }
    st.point_evaluations += static_cast<std::int64_t>(points.size());
  }

  std::vector<int> inliers_;
  std::vector<double> cumulative_;
};

}  // namespace glasses::ground

// SPDX-License-Identifier: Apache-2.0
// A 3-point model for the generic estimator: the plane n . p = c with |n| = 1 (tests and the
// real-scene reference). Residual: signed distance.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <span>

namespace glasses::ground::testing {

struct PlaneModel {
  static constexpr int kSampleSize = 3;
  using Point = Eigen::Vector3d;
  using Params = Eigen::Vector4d;    // (n, c)
  double max_normal_angle_cos = -1;  // plausible: |n . up| >= this
  Eigen::Vector3d up{0, -1, 0};

  bool degenerate(std::span<const Point> p, const std::array<int, 3>& s) const {
    return (p[s[1]] - p[s[0]]).cross(p[s[2]] - p[s[0]]).norm() < 1e-9;
  }
  bool fit_minimal(std::span<const Point> p, const std::array<int, 3>& s, Params& out) const {
    Eigen::Vector3d n = (p[s[1]] - p[s[0]]).cross(p[s[2]] - p[s[0]]);
    const double len = n.norm();
    if (len == 0) return false;
    n /= len;
    out << n, n.dot(p[s[0]]);
    return true;
  }
  bool plausible(const Params& m) const {
    return std::abs(m.head<3>().dot(up)) >= max_normal_angle_cos;
  }
  double residual(const Params& m, const Point& q) const { return m.head<3>().dot(q) - m[3]; }
  double weight(const Point&) const { return 1.0; }
  bool fit_least_squares(std::span<const Point> p, std::span<const int> idx, Params& out) const {
    if (idx.size() < 3) return false;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i : idx) mean += p[i];
    mean /= static_cast<double>(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i : idx) cov += (p[i] - mean) * (p[i] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Eigen::Vector3d n = es.eigenvectors().col(0);
    if (out.head<3>().dot(n) < 0) n = -n;
    out << n, n.dot(mean);
    return true;
  }
};

}  // namespace glasses::ground::testing

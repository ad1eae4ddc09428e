// SPDX-License-Identifier: Apache-2.0
// Every function below is one stage of docs/stereo-pipeline.md, written from the text of its
// section with the same names (W, H, D, N, rx, ry, P1, P2, U, T, ...).
#include "glasses/reference/reference.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <limits>
#include <string>

#include "glasses/stereo/error.hpp"

namespace glasses::reference {

using stereo::CensusWindow;
using stereo::RectGrid;
using stereo::RectTable;
using stereo::StereoConfig;
using stereo::SubpixelFit;

namespace {

void require(bool condition, const std::string& message) {
  if (!condition) throw Error("reference: " + message);
}

// Number of set bits (the portable x86-64 and ARM baselines have no popcount instruction, and
// the library call behind std::popcount is slow).
int popcount(std::uint64_t v) {
  v = v - ((v >> 1) & 0x5555555555555555ull);
  v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
  v = (v + (v >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return static_cast<int>((v * 0x0101010101010101ull) >> 56);
}

}  // namespace

// ---- 2. Rectify ----

cv::Mat rectify(const RectTable& table, const RectGrid& grid, const cv::Mat& raw) {
  require(raw.type() == CV_8UC1, "rectify needs an 8-bit grey image");
  require(raw.cols == table.width && raw.rows == table.height,
          "rectify: the image size differs from the table's");
  const int W = table.width;
  const int H = table.height;
  const int s = table.grid_shift;
  const int G = 1 << s;
  const int NX = ((W - 1) >> s) + 2;
  const int NY = ((H - 1) >> s) + 2;
  require(table.nodes_x == NX && table.nodes_y == NY, "rectify: wrong node count");
  const std::size_t nodes = static_cast<std::size_t>(NX) * NY;
  require(grid.x.size() == nodes && grid.y.size() == nodes, "rectify: wrong grid size");
  const int k = 6 + 2 * s - 5;

  // Node (i, j) of the grid, i = column, j = row.
  auto X = [&](int j, int i) -> std::int64_t {
    return grid.x[static_cast<std::size_t>(j) * NX + i];
  };
  auto Y = [&](int j, int i) -> std::int64_t {
    return grid.y[static_cast<std::size_t>(j) * NX + i];
  };
  auto I = [&](std::int64_t px, std::int64_t py) -> std::int64_t {
    const int cx = static_cast<int>(std::clamp<std::int64_t>(px, 0, W - 1));
    const int cy = static_cast<int>(std::clamp<std::int64_t>(py, 0, H - 1));
    return raw.at<std::uint8_t>(cy, cx);
  };

  cv::Mat out(H, W, CV_8UC1);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const int i = x >> s;
      const int fx = x & (G - 1);
      const int j = y >> s;
      const int fy = y & (G - 1);
      const std::int64_t w00 = (G - fx) * (G - fy);
      const std::int64_t w10 = fx * (G - fy);
      const std::int64_t w01 = (G - fx) * fy;
      const std::int64_t w11 = fx * fy;
      const std::int64_t half = std::int64_t{1} << (k - 1);
      const std::int64_t X5 =
          (w00 * X(j, i) + w10 * X(j, i + 1) + w01 * X(j + 1, i) + w11 * X(j + 1, i + 1) + half) >>
          k;
      const std::int64_t Y5 =
          (w00 * Y(j, i) + w10 * Y(j, i + 1) + w01 * Y(j + 1, i) + w11 * Y(j + 1, i + 1) + half) >>
          k;
      const std::int64_t ix = X5 >> 5;
      const std::int64_t ax = X5 & 31;
      const std::int64_t iy = Y5 >> 5;
      const std::int64_t ay = Y5 & 31;
      const std::int64_t p00 = I(ix, iy);
      const std::int64_t p10 = I(ix + 1, iy);
      const std::int64_t p01 = I(ix, iy + 1);
      const std::int64_t p11 = I(ix + 1, iy + 1);
      const std::int64_t v = ((32 - ax) * (32 - ay) * p00 + ax * (32 - ay) * p10 +
                              (32 - ax) * ay * p01 + ax * ay * p11 + 512) >>
                             10;
      out.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v);
    }
  }
  return out;
}

// ---- 3. Census ----

CensusImage census(const cv::Mat& image, CensusWindow window) {
  require(image.type() == CV_8UC1, "census needs an 8-bit grey image");
  const int W = image.cols;
  const int H = image.rows;
  const int w = stereo::census_width(window);
  const int h = stereo::census_height(window);
  const int rx = w / 2;
  const int ry = h / 2;
  const int N = w * h - 1;

  CensusImage codes;
  codes.height = H;
  codes.width = W;
  codes.codes.assign(static_cast<std::size_t>(W) * H, 0);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const int centre = image.at<std::uint8_t>(y, x);
      std::uint64_t code = 0;
      int k = 0;
      for (int j = -ry; j <= ry; ++j) {
        for (int i = -rx; i <= rx; ++i) {
          if (i == 0 && j == 0) continue;
          const int nx = x + i;
          const int ny = y + j;
          const bool inside = nx >= 0 && nx < W && ny >= 0 && ny < H;
          const bool bit = inside && image.at<std::uint8_t>(ny, nx) < centre;
          if (bit) code |= std::uint64_t{1} << (N - 1 - k);
          ++k;
        }
      }
      codes.at(y, x) = code;
    }
  }
  return codes;
}

// ---- 4. Costs ----

Volume costs(const CensusImage& left, const CensusImage& right, int disparities,
             CensusWindow window) {
  require(left.width == right.width && left.height == right.height,
          "costs: census images of different sizes");
  const int W = left.width;
  const int H = left.height;
  const int D = disparities;
  const int N = stereo::census_bits(window);
  Volume C(H, W, D);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const std::uint64_t CL = left.at(y, x);
      Volume::Value* Cx = &C.at(y, x, 0);  // C(x, y, .)
      for (int d = 0; d < D; ++d) {
        if (x - d < 0) {
          Cx[d] = static_cast<Volume::Value>(N);  // no right pixel: worst cost
          continue;
        }
        Cx[d] = static_cast<Volume::Value>(popcount(CL ^ right.at(y, x - d)));
      }
    }
  }
  return C;
}

// ---- 5. Aggregate ----

int edge_p2(int p1, int p2, int edge_threshold, int intensity_p, int intensity_q) {
  const int E = edge_threshold;
  if (E > 0 && std::abs(intensity_p - intensity_q) >= E) return std::max(p1, p2 >> 1);
  return p2;
}

Volume path_costs(const Volume& cost, const cv::Mat& left, Path path, int p1, int p2,
                  int edge_threshold) {
  const int W = cost.width;
  const int H = cost.height;
  const int D = cost.depth;
  require(left.type() == CV_8UC1 && left.cols == W && left.rows == H,
          "path_costs: the left image must be 8-bit grey of the volume's size");
  // Offset of the predecessor q from p.
  int dx = 0;
  int dy = 0;
  switch (path) {
    case Path::kA:
      dx = -1;
      dy = 0;
      break;
    case Path::kB:
      dx = -1;
      dy = -1;
      break;
    case Path::kC:
      dx = 0;
      dy = -1;
      break;
    case Path::kE:
      dx = 1;
      dy = -1;
      break;
  }
  Volume L(H, W, D);
  constexpr int kNever = 1 << 20;  // above every L_r + P1
  std::vector<int> padded(static_cast<std::size_t>(D) + 2, kNever);
  // Raster order: every predecessor (same row to the left, or the previous row) comes earlier.
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const int qx = x + dx;
      const int qy = y + dy;
      const bool q_outside = qx < 0 || qx >= W || qy < 0 || qy >= H;
      if (q_outside) {
        for (int d = 0; d < D; ++d) L.at(y, x, d) = cost.at(y, x, d);
        continue;
      }
      const int P2e = edge_p2(p1, p2, edge_threshold, left.at<std::uint8_t>(y, x),
                              left.at<std::uint8_t>(qy, qx));
      const Volume::Value* Lq = &L.at(qy, qx, 0);   // L_r(q, .)
      const Volume::Value* Cp = &cost.at(y, x, 0);  // C(p, .)
      Volume::Value* Lp = &L.at(y, x, 0);           // L_r(p, .)
      int m = std::numeric_limits<int>::max();
      for (int k = 0; k < D; ++k) m = std::min<int>(m, Lq[k]);
      // padded[d + 1] = L_r(q, d); the ends (d = -1 and d = D) hold kNever, and kNever + P1 is
      // never below m + P2': this leaves out the terms "only if d >= 1" and "only if d <= D - 2".
      for (int d = 0; d < D; ++d) padded[d + 1] = Lq[d];
      for (int d = 0; d < D; ++d) {
        const int best = std::min(std::min(padded[d + 1], m + P2e),
                                  std::min(padded[d] + p1, padded[d + 2] + p1));
        const int value = Cp[d] + best - m;
        // <= N + P2' <= 255 when P2 respects its bound (docs/stereo-pipeline.md, section 5).
        require(value <= stereo::kMaxPathValue,
                "path_costs: a path value exceeds 8 bits (P2 above 255 - N?)");
        Lp[d] = static_cast<Volume::Value>(value);
      }
    }
  }
  return L;
}

Volume aggregate(const Volume& cost, const cv::Mat& left, int p1, int p2, int edge_threshold) {
  // S = L_A + L_B + L_C + L_E, adding one path volume at a time (less memory in flight).
  Volume S = path_costs(cost, left, Path::kA, p1, p2, edge_threshold);
  for (const Path path : {Path::kB, Path::kC, Path::kE}) {
    const Volume L = path_costs(cost, left, path, p1, p2, edge_threshold);
    for (std::size_t i = 0; i < S.data.size(); ++i) {
      S.data[i] = static_cast<Volume::Value>(S.data[i] + L.data[i]);
    }
  }
  return S;
}

// ---- 6. Select ----

cv::Mat select_winner(const Volume& sum) {
  cv::Mat winner(sum.height, sum.width, CV_32SC1);
  for (int y = 0; y < sum.height; ++y) {
    for (int x = 0; x < sum.width; ++x) {
      int best = 0;
      for (int d = 1; d < sum.depth; ++d) {
        if (sum.at(y, x, d) < sum.at(y, x, best)) best = d;  // strict: the smallest d wins ties
      }
      winner.at<std::int32_t>(y, x) = best;
    }
  }
  return winner;
}

cv::Mat uniqueness_check(const Volume& sum, const cv::Mat& winner, int uniqueness) {
  const int U = uniqueness;
  cv::Mat pass(sum.height, sum.width, CV_8UC1, cv::Scalar(255));
  if (U == 0) return pass;
  for (int y = 0; y < sum.height; ++y) {
    for (int x = 0; x < sum.width; ++x) {
      const int dstar = winner.at<std::int32_t>(y, x);
      bool have_rival = false;
      int S2 = 0;
      for (int d = 0; d < sum.depth; ++d) {
        if (std::abs(d - dstar) < 2) continue;
        if (!have_rival || sum.at(y, x, d) < S2) S2 = sum.at(y, x, d);
        have_rival = true;
      }
      if (have_rival && 100 * sum.at(y, x, dstar) > (100 - U) * S2) pass.at<std::uint8_t>(y, x) = 0;
    }
  }
  return pass;
}

cv::Mat select_right_winner(const Volume& sum) {
  const int W = sum.width;
  const int D = sum.depth;
  cv::Mat right_winner(sum.height, W, CV_32SC1);
  for (int y = 0; y < sum.height; ++y) {
    for (int xr = 0; xr < W; ++xr) {
      const int last = std::min(D - 1, W - 1 - xr);
      int best = 0;
      for (int d = 1; d <= last; ++d) {
        if (sum.at(y, xr + d, d) < sum.at(y, xr + best, best)) best = d;
      }
      right_winner.at<std::int32_t>(y, xr) = best;
    }
  }
  return right_winner;
}

cv::Mat left_right_check(const cv::Mat& winner, const cv::Mat& right_winner, int tolerance) {
  const int T = tolerance;
  cv::Mat pass(winner.rows, winner.cols, CV_8UC1, cv::Scalar(255));
  if (T < 0) return pass;
  for (int y = 0; y < winner.rows; ++y) {
    for (int x = 0; x < winner.cols; ++x) {
      const int dstar = winner.at<std::int32_t>(y, x);
      const int xr = x - dstar;
      if (xr < 0 || std::abs(right_winner.at<std::int32_t>(y, xr) - dstar) > T) {
        pass.at<std::uint8_t>(y, x) = 0;
      }
    }
  }
  return pass;
}

// ---- 7, 8. Subpixel and output word ----

std::uint16_t subpixel_word(int winner, int disparities, int sm, int s0, int sp, SubpixelFit fit) {
  const int dstar = winner;
  const int D = disparities;
  if (dstar <= 0 || dstar >= D - 1) return static_cast<std::uint16_t>(8 * dstar);
  const int n = sm - sp;
  const int q =
      fit == SubpixelFit::kEquiangular ? 2 * (std::max(sm, sp) - s0) : 2 * (sm + sp - 2 * s0);
  require(q > 0, "subpixel: the winner is not a strict minimum of its neighbours");
  const int sign = n > 0 ? 1 : (n < 0 ? -1 : 0);
  const int f = sign * ((16 * std::abs(n) + q) / (2 * q));
  return static_cast<std::uint16_t>(8 * dstar + f);
}

cv::Mat subpixel(const Volume& sum, const cv::Mat& winner, const cv::Mat& valid, SubpixelFit fit) {
  const int D = sum.depth;
  cv::Mat words(sum.height, sum.width, CV_16UC1, cv::Scalar(0));
  for (int y = 0; y < sum.height; ++y) {
    for (int x = 0; x < sum.width; ++x) {
      if (valid.at<std::uint8_t>(y, x) == 0) continue;  // invalid: word 0
      const int dstar = winner.at<std::int32_t>(y, x);
      const int sm = dstar >= 1 ? sum.at(y, x, dstar - 1) : 0;
      const int s0 = sum.at(y, x, dstar);
      const int sp = dstar <= D - 2 ? sum.at(y, x, dstar + 1) : 0;
      words.at<std::uint16_t>(y, x) = subpixel_word(dstar, D, sm, s0, sp, fit);
    }
  }
  return words;
}

// ---- 9. Median ----

cv::Mat median(const cv::Mat& words) {
  require(words.type() == CV_16UC1, "median needs 16-bit words");
  cv::Mat out = words.clone();
  for (int y = 1; y + 1 < words.rows; ++y) {
    for (int x = 1; x + 1 < words.cols; ++x) {
      std::array<std::uint16_t, 9> v{};
      int n = 0;
      for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) v[n++] = words.at<std::uint16_t>(y + j, x + i);
      }
      std::sort(v.begin(), v.end());
      out.at<std::uint16_t>(y, x) = v[4];
    }
  }
  return out;
}

// ---- The whole pipeline ----

cv::Mat compute_disparity(const StereoConfig& config, const RectTable* rect, const cv::Mat& left,
                          const cv::Mat& right) {
  const std::string problem = config.validate();
  require(problem.empty(), problem);
  require(left.type() == CV_8UC1 && right.type() == CV_8UC1, "images must be 8-bit grey");
  require(left.cols == config.width && left.rows == config.height && right.size() == left.size(),
          "image size differs from the configuration");

  cv::Mat rect_left = left;
  cv::Mat rect_right = right;
  if (rect != nullptr) {
    rect_left = rectify(*rect, rect->left, left);
    rect_right = rectify(*rect, rect->right, right);
  }
  const CensusImage census_left = census(rect_left, config.census);
  const CensusImage census_right = census(rect_right, config.census);
  const Volume C = costs(census_left, census_right, config.disparities, config.census);
  const Volume S = aggregate(C, rect_left, config.p1, config.p2, config.edge_threshold);
  const cv::Mat winner = select_winner(S);
  const cv::Mat unique = uniqueness_check(S, winner, config.uniqueness);
  const cv::Mat right_winner = select_right_winner(S);
  const cv::Mat consistent = left_right_check(winner, right_winner, config.lr_tolerance);
  cv::Mat valid;
  cv::bitwise_and(unique, consistent, valid);
  cv::Mat words = subpixel(S, winner, valid, config.fit);
  if (config.median) words = median(words);
  return words;
}

}  // namespace glasses::reference

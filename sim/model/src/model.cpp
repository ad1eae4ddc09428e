// SPDX-License-Identifier: Apache-2.0
// Streaming model of docs/stereo-pipeline.md. Rows enter one at a time; every stage keeps the line
// buffers the specification lists (a ring of census-window rows, the previous row of the B, C, E
// path values, one pixel of path A, a row of aggregated costs for select, three output rows for the
// median), and output rows leave in raster order.
#include "glasses/model/model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <limits>

#include "glasses/stereo/disparity.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::model {

using stereo::CensusWindow;
using stereo::StereoConfig;
using stereo::SubpixelFit;

namespace {

// Census of pixel x of row y, the rows of the window given by a getter (null when outside).
template <typename RowGetter>
std::uint64_t census_from_rows(RowGetter row_at, int width, int x, int y, int rx, int ry) {
  const std::uint8_t centre = row_at(y)[x];
  std::uint64_t code = 0;
  for (int j = -ry; j <= ry; ++j) {
    const std::uint8_t* row = row_at(y + j);
    for (int i = -rx; i <= rx; ++i) {
      if (i == 0 && j == 0) continue;
      const int xn = x + i;
      const bool inside = row != nullptr && xn >= 0 && xn < width;
      code = (code << 1) | ((inside && row[xn] < centre) ? 1u : 0u);
    }
  }
  return code;
}

}  // namespace

std::uint64_t census_code(const cv::Mat& image, int x, int y, CensusWindow window) {
  if (image.type() != CV_8UC1) throw Error("census_code: image must be CV_8UC1");
  const int rx = stereo::census_width(window) / 2;
  const int ry = stereo::census_height(window) / 2;
  auto row_at = [&](int r) -> const std::uint8_t* {
    return (r < 0 || r >= image.rows) ? nullptr : image.ptr<std::uint8_t>(r);
  };
  return census_from_rows(row_at, image.cols, x, y, rx, ry);
}

void sgm_step(const std::uint8_t* prev, const std::uint8_t* cost, int disparities, int p1, int p2,
              std::uint8_t* out) {
  if (prev == nullptr) {
    for (int d = 0; d < disparities; ++d) out[d] = cost[d];
    return;
  }
  int m = prev[0];
  for (int d = 1; d < disparities; ++d) m = std::min<int>(m, prev[d]);
  for (int d = 0; d < disparities; ++d) {
    int best = std::min<int>(prev[d], m + p2);
    if (d >= 1) best = std::min<int>(best, prev[d - 1] + p1);
    if (d <= disparities - 2) best = std::min<int>(best, prev[d + 1] + p1);
    // <= N + P2 <= 255 for every valid configuration (docs/stereo-pipeline.md, section 5).
    const int value = cost[d] + best - m;
    if (value > stereo::kMaxPathValue) {
      throw Error(fmt::format("model: SGM path value {} exceeds 8 bits (P2 {} above its bound?)",
                              value, p2));
    }
    out[d] = static_cast<std::uint8_t>(value);
  }
}

int effective_p2(const StereoConfig& c, int intensity_step) {
  if (c.edge_threshold > 0 && intensity_step >= c.edge_threshold) return std::max(c.p1, c.p2 >> 1);
  return c.p2;
}

std::uint16_t subpixel_value(int winner, int disparities, int sm, int s0, int sp, SubpixelFit fit) {
  if (winner <= 0 || winner >= disparities - 1) {
    return static_cast<std::uint16_t>(stereo::kSubpixelScale * std::max(winner, 0));
  }
  const int n = sm - sp;
  const int q =
      fit == SubpixelFit::kEquiangular ? 2 * (std::max(sm, sp) - s0) : 2 * (sm + sp - 2 * s0);
  if (q <= 0) throw Error("subpixel_value: winner is not the smallest minimiser");
  const int magnitude = (16 * std::abs(n) + q) / (2 * q);
  const int f = n < 0 ? -magnitude : magnitude;
  return static_cast<std::uint16_t>(stereo::kSubpixelScale * winner + f);
}

struct StereoModel::State {
  StereoConfig c;
  std::shared_ptr<const stereo::RectTable> rect;
  int bits = 0, rx = 0, ry = 0, window_rows = 0;

  // rectify -> census: a ring of window_rows rectified rows per image.
  std::array<std::vector<std::uint8_t>, 2> rect_ring;
  std::array<std::vector<std::uint64_t>, 2> census_row;
  // costs: one row of C(x, d).
  std::vector<std::uint8_t> cost;
  // aggregate: previous and current rows of paths B, C, E; one pixel of path A; S of the row.
  std::array<std::vector<std::uint8_t>, 3> prev_path, cur_path;  // 8-bit path values
  std::vector<std::uint8_t> path_a_prev, path_a_cur;
  std::vector<std::uint16_t> sum;
  // select: the row's words before the median.
  std::vector<std::uint16_t> words;
  std::vector<int> right_winner;
  // median: three output rows.
  std::array<std::vector<std::uint16_t>, 3> out_ring;
  int out_rows = 0;  // rows that left select so far

  const std::uint8_t* rect_row(int img, int y) const {
    return rect_ring[img].data() + static_cast<std::size_t>(y % window_rows) * c.width;
  }
  std::uint8_t* rect_row(int img, int y) {
    return rect_ring[img].data() + static_cast<std::size_t>(y % window_rows) * c.width;
  }
};

StereoModel::StereoModel(const StereoConfig& config, std::shared_ptr<const stereo::RectTable> rect)
    : state_(std::make_unique<State>()) {
  const std::string problem = config.validate();
  if (!problem.empty()) throw Error(problem);
  State& s = *state_;
  s.c = config;
  s.rect = std::move(rect);
  s.bits = stereo::census_bits(config.census);
  s.rx = stereo::census_width(config.census) / 2;
  s.ry = stereo::census_height(config.census) / 2;
  s.window_rows = stereo::census_height(config.census);
  const std::size_t w = static_cast<std::size_t>(config.width);
  const std::size_t wd = w * static_cast<std::size_t>(config.disparities);
  for (auto& r : s.rect_ring) r.assign(w * s.window_rows, 0);
  for (auto& r : s.census_row) r.assign(w, 0);
  s.cost.assign(wd, 0);
  for (auto& p : s.prev_path) p.assign(wd, 0);
  for (auto& p : s.cur_path) p.assign(wd, 0);
  s.path_a_prev.assign(config.disparities, 0);
  s.path_a_cur.assign(config.disparities, 0);
  s.sum.assign(wd, 0);
  s.words.assign(w, 0);
  s.right_winner.assign(w, 0);
  for (auto& r : s.out_ring) r.assign(w, 0);
}

StereoModel::~StereoModel() = default;

namespace {

// Stage "rectify": one output row of one camera (identity when there is no table).
void rectify_row(const stereo::RectTable* table, const stereo::RectGrid* grid, const cv::Mat& raw,
                 int y, std::uint8_t* out) {
  const int w = raw.cols;
  if (table == nullptr) {
    std::copy_n(raw.ptr<std::uint8_t>(y), w, out);
    return;
  }
  constexpr int kFrac = stereo::RectTable::kSampleFracBits;
  constexpr int kOne = 1 << kFrac;
  for (int x = 0; x < w; ++x) {
    const stereo::SourcePoint p = stereo::rect_source_point(*table, *grid, x, y);
    const int ix = p.x >> kFrac, iy = p.y >> kFrac;
    const int ax = p.x & (kOne - 1), ay = p.y & (kOne - 1);
    const int x0 = std::clamp(ix, 0, w - 1), x1 = std::clamp(ix + 1, 0, w - 1);
    const std::uint8_t* r0 = raw.ptr<std::uint8_t>(std::clamp(iy, 0, raw.rows - 1));
    const std::uint8_t* r1 = raw.ptr<std::uint8_t>(std::clamp(iy + 1, 0, raw.rows - 1));
    const int v = (kOne - ax) * (kOne - ay) * r0[x0] + ax * (kOne - ay) * r0[x1] +
                  (kOne - ax) * ay * r1[x0] + ax * ay * r1[x1];
    out[x] = static_cast<std::uint8_t>((v + (1 << (2 * kFrac - 1))) >> (2 * kFrac));
  }
}

}  // namespace

void StereoModel::compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) {
  State& s = *state_;
  const StereoConfig& c = s.c;
  stereo::check_engine_inputs(c, left, right);
  const int w = c.width, h = c.height, nd = c.disparities;
  disparity.create(h, w, CV_16UC1);
  s.out_rows = 0;

  // Stage "median" (or pass-through): emits output row y once rows y-1..y+1 have left select.
  auto emit_row = [&](int y) {
    std::uint16_t* out = disparity.ptr<std::uint16_t>(y);
    const std::uint16_t* mid = s.out_ring[y % 3].data();
    if (!c.median || y == 0 || y == h - 1) {
      std::copy_n(mid, w, out);
      return;
    }
    const std::uint16_t* up = s.out_ring[(y - 1) % 3].data();
    const std::uint16_t* down = s.out_ring[(y + 1) % 3].data();
    out[0] = mid[0];
    out[w - 1] = mid[w - 1];
    for (int x = 1; x < w - 1; ++x) {
      std::array<std::uint16_t, 9> v = {up[x - 1],  up[x],       up[x + 1], mid[x - 1], mid[x],
                                        mid[x + 1], down[x - 1], down[x],   down[x + 1]};
      std::nth_element(v.begin(), v.begin() + 4, v.end());
      out[x] = v[4];
    }
  };

  // Stages census .. select for census row y (all its window rows are in the ring).
  auto process_row = [&](int y) {
    // census
    for (int img = 0; img < 2; ++img) {
      auto row_at = [&](int r) -> const std::uint8_t* {
        return (r < 0 || r >= h) ? nullptr : s.rect_row(img, r);
      };
      for (int x = 0; x < w; ++x) {
        s.census_row[img][x] = census_from_rows(row_at, w, x, y, s.rx, s.ry);
      }
    }
    // costs
    for (int x = 0; x < w; ++x) {
      std::uint8_t* cx = s.cost.data() + static_cast<std::size_t>(x) * nd;
      for (int d = 0; d < nd; ++d) {
        cx[d] = x - d >= 0 ? static_cast<std::uint8_t>(
                                 std::popcount(s.census_row[0][x] ^ s.census_row[1][x - d]))
                           : static_cast<std::uint8_t>(s.bits);
      }
    }
    // aggregate: paths B (from x-1), C (from x), E (from x+1) of the previous row; A in the row.
    const int pred_dx[3] = {-1, 0, +1};
    for (int x = 0; x < w; ++x) {
      const std::size_t off = static_cast<std::size_t>(x) * nd;
      const std::uint8_t* cx = s.cost.data() + off;
      // P2 of each path: halved (not below P1) across an intensity edge of the left image.
      const int here = s.rect_row(0, y)[x];
      auto p2_from = [&](int predecessor_intensity) {
        return effective_p2(c, std::abs(here - predecessor_intensity));
      };
      for (int p = 0; p < 3; ++p) {
        const int xq = x + pred_dx[p];
        const bool inside = y > 0 && xq >= 0 && xq < w;
        const int p2 = inside ? p2_from(s.rect_row(0, y - 1)[xq]) : c.p2;
        sgm_step(inside ? s.prev_path[p].data() + static_cast<std::size_t>(xq) * nd : nullptr, cx,
                 nd, c.p1, p2, s.cur_path[p].data() + off);
      }
      const int p2_a = x > 0 ? p2_from(s.rect_row(0, y)[x - 1]) : c.p2;
      sgm_step(x > 0 ? s.path_a_prev.data() : nullptr, cx, nd, c.p1, p2_a, s.path_a_cur.data());
      std::swap(s.path_a_prev, s.path_a_cur);  // path_a_prev now holds L_A(x, .)
      std::uint16_t* sx = s.sum.data() + off;
      for (int d = 0; d < nd; ++d) {
        sx[d] = static_cast<std::uint16_t>(s.path_a_prev[d] + s.cur_path[0][off + d] +
                                           s.cur_path[1][off + d] + s.cur_path[2][off + d]);
      }
    }
    std::swap(s.prev_path, s.cur_path);
    // select: right winners along the diagonal, then each left pixel.
    for (int xr = 0; xr < w; ++xr) {
      const int dmax = std::min(nd - 1, w - 1 - xr);
      int best_d = 0;
      int best = s.sum[static_cast<std::size_t>(xr) * nd];
      for (int d = 1; d <= dmax; ++d) {
        const int v = s.sum[static_cast<std::size_t>(xr + d) * nd + d];
        if (v < best) {
          best = v;
          best_d = d;
        }
      }
      s.right_winner[xr] = best_d;
    }
    for (int x = 0; x < w; ++x) {
      const std::uint16_t* sx = s.sum.data() + static_cast<std::size_t>(x) * nd;
      int dstar = 0;
      for (int d = 1; d < nd; ++d) {
        if (sx[d] < sx[dstar]) dstar = d;
      }
      bool valid = true;
      if (c.uniqueness > 0) {
        int s2 = std::numeric_limits<int>::max();
        for (int d = 0; d < nd; ++d) {
          if (std::abs(d - dstar) >= 2) s2 = std::min<int>(s2, sx[d]);
        }
        if (s2 != std::numeric_limits<int>::max() &&
            100 * static_cast<int>(sx[dstar]) > (100 - c.uniqueness) * s2) {
          valid = false;
        }
      }
      if (c.lr_tolerance >= 0) {
        const int xr = x - dstar;
        if (xr < 0 || std::abs(s.right_winner[xr] - dstar) > c.lr_tolerance) valid = false;
      }
      // subpixel
      // subpixel_value() does not interpolate the winners 0 and D-1; their missing neighbours are
      // passed as 0 and not read.
      s.words[x] = valid ? subpixel_value(dstar, nd, dstar >= 1 ? sx[dstar - 1] : 0, sx[dstar],
                                          dstar <= nd - 2 ? sx[dstar + 1] : 0, c.fit)
                         : stereo::kInvalidDisparity;
    }
    std::copy(s.words.begin(), s.words.end(), s.out_ring[y % 3].begin());
    // median: row y-1 is complete once row y is in; the last row is flushed by the caller.
    if (y >= 1) emit_row(y - 1);
  };

  const stereo::RectTable* table = s.rect.get();
  for (int y_in = 0; y_in < h; ++y_in) {
    rectify_row(table, table ? &table->left : nullptr, left, y_in, s.rect_row(0, y_in));
    rectify_row(table, table ? &table->right : nullptr, right, y_in, s.rect_row(1, y_in));
    if (y_in >= s.ry) process_row(y_in - s.ry);
  }
  for (int y = std::max(0, h - s.ry); y < h; ++y) process_row(y);
  emit_row(h - 1);
}

namespace {

class ModelEngine final : public stereo::Engine {
 public:
  explicit ModelEngine(const stereo::EngineOptions& o)
      : config_(o.config), model_(o.config, o.rect) {}
  std::string_view name() const override { return "model"; }
  const StereoConfig& config() const override { return config_; }
  void compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) override {
    model_.compute(left, right, disparity);
  }

 private:
  StereoConfig config_;
  StereoModel model_;
};

}  // namespace

void register_model_engine() {
  stereo::register_engine(
      "model", [](const stereo::EngineOptions& o) { return std::make_unique<ModelEngine>(o); });
}

}  // namespace glasses::model

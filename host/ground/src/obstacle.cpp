// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/obstacle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>

#include "glasses/ground/vdisparity.hpp"
#include "glasses/stereo/error.hpp"
#include "ground_kernels.hpp"

namespace glasses::ground {

ObstacleMapper::ObstacleMapper(const CameraGeometry& g, int max_word) : geometry_(g) {
  g.validate();
  depth_lut_.assign(static_cast<std::size_t>(std::max(max_word, 2)), 0.0f);
  const double fb8 = 8.0 * g.focal_px * g.baseline_m;
  for (std::size_t w = 1; w < depth_lut_.size(); ++w) {
    depth_lut_[w] = static_cast<float>(fb8 / static_cast<double>(w));
  }
  obstacle_word_.assign(g.height, 0);
  dropoff_word_.assign(g.height, 0);
  zero_row_.assign(g.width, 0);
}

namespace {

/// Binary erosion (all) or dilation (any) of rows [0, rows) of a w-wide 0/1 mask with a
/// (2r+1) x (2r+1) square, separably: window sums over 2r+1 pixels along the rows, then along the
/// columns (a SIMD kernel, all terms in registers; r <= 16). Pixels outside the mask
/// count as set for the erosion (the image border does not erode) and unset for the dilation.
/// pad: w + 2r bytes of scratch.
void morph(const std::uint8_t* in, std::uint8_t* tmp, std::uint8_t* out, std::uint8_t* pad, int w,
           int rows, int r, bool erode) {
  const std::uint8_t border = erode ? 1 : 0;
  const std::uint8_t need = static_cast<std::uint8_t>(erode ? 2 * r + 1 : 1);
  const int span = 2 * r + 1;
  if (span > kernels::kMaxWindowRows) {  // the configuration allows radius <= 16
    throw Error("obstacle map: speckle radius " + std::to_string(r) + " above 16");
  }
  // Window sums with all 2r + 1 terms in registers (SIMD: kernels::window_count).
  std::array<const std::uint8_t*, kernels::kMaxWindowRows> terms{};
  std::memset(pad, border, static_cast<std::size_t>(w + 2 * r));  // border columns stay
  for (int k = 0; k < span; ++k) terms[static_cast<std::size_t>(k)] = pad + k;
  for (int v = 0; v < rows; ++v) {
    std::memcpy(pad + r, in + static_cast<std::ptrdiff_t>(v) * w, static_cast<std::size_t>(w));
    kernels::window_count(terms.data(), span, w, need, tmp + static_cast<std::ptrdiff_t>(v) * w);
  }
  std::memset(pad, border, static_cast<std::size_t>(w));  // the border row above and below
  for (int v = 0; v < rows; ++v) {
    for (int k = 0; k < span; ++k) {
      const int row = v - r + k;
      terms[static_cast<std::size_t>(k)] =
          (row < 0 || row >= rows) ? pad : tmp + static_cast<std::ptrdiff_t>(row) * w;
    }
    kernels::window_count(terms.data(), span, w, need, out + static_cast<std::ptrdiff_t>(v) * w);
  }
}

}  // namespace

void ObstacleMapper::remove_speckles(ObstacleMap& map, int region_top, int r) {
  const int w = geometry_.width, h = geometry_.height, rows = h - region_top;
  if (rows <= 0) return;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(rows);
  // Room for the whole frame, so that a first row that moves (the far region follows the fitted
  // plane) never grows the buffers: no allocation after the first frame.
  const std::size_t most = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  for (auto* buffer : {&hazard_, &row_run_, &eroded_}) {
    buffer->reserve(most);
    buffer->resize(n);
  }
  pad_.resize(static_cast<std::size_t>(w + 2 * r));
  constexpr auto kObs = static_cast<std::uint8_t>(Label::kObstacle);
  constexpr auto kDrop = static_cast<std::uint8_t>(Label::kDropOff);
  constexpr auto kUnk = static_cast<std::uint8_t>(Label::kUnknown);
  // kObstacle and kDropOff are consecutive: hazard <=> (label - kObstacle) < 2 (unsigned).
  static_assert(kDrop == kObs + 1);
  const auto is_hazard = [](std::uint8_t label) -> std::uint8_t {
    return static_cast<std::uint8_t>(static_cast<std::uint8_t>(label - kObs) < 2);
  };
  for (int v = 0; v < rows; ++v) {
    const std::uint8_t* __restrict l = map.labels.ptr<std::uint8_t>(region_top + v);
    std::uint8_t* __restrict m = hazard_.data() + static_cast<std::ptrdiff_t>(v) * w;
    for (int u = 0; u < w; ++u) m[u] = is_hazard(l[u]);
  }
  morph(hazard_.data(), row_run_.data(), eroded_.data(), pad_.data(), w, rows, r, true);
  // The opening: the dilation of the erosion (hazard_ is free again: the labels still hold it).
  morph(eroded_.data(), hazard_.data(), row_run_.data(), pad_.data(), w, rows, r, false);
  for (int v = 0; v < rows; ++v) {
    std::uint8_t* __restrict l = map.labels.ptr<std::uint8_t>(region_top + v);
    const std::uint8_t* __restrict o = row_run_.data() + static_cast<std::ptrdiff_t>(v) * w;
    for (int u = 0; u < w; ++u) l[u] = (is_hazard(l[u]) & (o[u] ^ 1)) ? kUnk : l[u];
  }
}

void ObstacleMapper::remove_small_hazards(const cv::Mat& disp, ObstacleMap& map, int region_top,
                                          double min_obstacle_m, double min_dropoff_m) {
  const int w = geometry_.width, h = geometry_.height, rows = h - region_top;
  if (rows <= 0) return;
  // Fixed capacity, reserved on the first frame of a size: a row of a map holds a few hazard runs
  // (an obstacle, some error patches); beyond the capacity the remaining rows are left unfiltered
  // (their hazards stay: the filter only ever removes).
  const std::size_t capacity =
      static_cast<std::size_t>(rows) * static_cast<std::size_t>(std::max(16, w / 16));
  if (runs_.size() < capacity) {
    // Sized for every row (the far region's first row moves from frame to frame): once.
    const std::size_t most =
        static_cast<std::size_t>(h) * static_cast<std::size_t>(std::max(16, w / 16));
    runs_.reserve(most);
    extents_.reserve(most);
    runs_.resize(capacity);
    extents_.resize(capacity);
  }
  row_first_run_.reserve(static_cast<std::size_t>(h) + 1);
  row_first_run_.resize(static_cast<std::size_t>(rows) + 1);  // no-op after the first frame
  constexpr auto kObs = static_cast<std::uint8_t>(Label::kObstacle);
  constexpr auto kDrop = static_cast<std::uint8_t>(Label::kDropOff);
  constexpr auto kGnd = static_cast<std::uint8_t>(Label::kGround);
  const auto find = [this](int i) {
    int root = i;
    while (runs_[static_cast<std::size_t>(root)].parent != root)
      root = runs_[static_cast<std::size_t>(root)].parent;
    while (runs_[static_cast<std::size_t>(i)].parent != root) {  // path compression
      const int next = runs_[static_cast<std::size_t>(i)].parent;
      runs_[static_cast<std::size_t>(i)].parent = root;
      i = next;
    }
    return root;
  };
  // Runs of one hazard class per row, each joined with the 8-connected runs of the row above.
  int n = 0, rows_done = 0;
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* l = map.labels.ptr<std::uint8_t>(region_top + r);
    const int first = n;
    row_first_run_[static_cast<std::size_t>(r)] = first;
    bool full = false;
    for (int u = 0; u < w;) {
      const std::uint8_t label = l[u];
      if (label != kObs && label != kDrop) {
        ++u;
        continue;
      }
      const int u0 = u;
      while (u < w && l[u] == label) ++u;
      if (static_cast<std::size_t>(n) == capacity) {
        full = true;
        break;
      }
      runs_[static_cast<std::size_t>(n)] = {r, u0, u, n, label};
      ++n;
    }
    if (full) {
      n = first;  // this row is left unfiltered, like the ones below it
      break;
    }
    rows_done = r + 1;
    if (r == 0) continue;
    int above = row_first_run_[static_cast<std::size_t>(r) - 1];
    for (int i = first; i < n; ++i) {
      const HazardRun& cur = runs_[static_cast<std::size_t>(i)];
      while (above < first && runs_[static_cast<std::size_t>(above)].u1 < cur.u0) ++above;
      for (int j = above; j < first && runs_[static_cast<std::size_t>(j)].u0 <= cur.u1; ++j) {
        if (runs_[static_cast<std::size_t>(j)].label != cur.label) continue;
        const int a = find(i), b = find(j);
        if (a != b) runs_[static_cast<std::size_t>(std::max(a, b))].parent = std::min(a, b);
      }
    }
  }
  row_first_run_[static_cast<std::size_t>(rows_done)] = n;
  // Each component's bounding box and mean disparity, at its root.
  for (int i = 0; i < n; ++i) {
    HazardRun& run = runs_[static_cast<std::size_t>(i)];
    run.parent = find(i);
    HazardExtent& e = extents_[static_cast<std::size_t>(run.parent)];
    if (run.parent == i) e = {run.u0, run.u1, run.row, run.row, 0, 0, 0};
    e.u0 = std::min(e.u0, run.u0), e.u1 = std::max(e.u1, run.u1);
    e.v0 = std::min(e.v0, run.row), e.v1 = std::max(e.v1, run.row);
    const std::uint16_t* p = disp.ptr<std::uint16_t>(region_top + run.row);
    for (int u = run.u0; u < run.u1; ++u) {
      const std::uint16_t x = p[u];
      const bool valid = x != 0 && x != kOutsideWord;
      e.word_sum += valid ? x : 0;
      e.valid += valid ? 1 : 0;
      e.invalid += x == 0 ? 1 : 0;
    }
  }
  // A component's size in metres at its depth: span x Z / f = span x 8 B / (mean word).
  const double b8 = 8.0 * geometry_.baseline_m;
  for (int i = 0; i < n; ++i) {
    const HazardRun& run = runs_[static_cast<std::size_t>(i)];
    const HazardExtent& e = extents_[static_cast<std::size_t>(run.parent)];
    if (e.invalid > 0 || e.valid == 0) continue;  // the near-field invalid-block rule decided it
    const double span = std::max(e.u1 - e.u0, e.v1 - e.v0 + 1);
    const double size_m = span * b8 * e.valid / static_cast<double>(e.word_sum);
    if (size_m >= (run.label == kObs ? min_obstacle_m : min_dropoff_m)) continue;
    std::uint8_t* l = map.labels.ptr<std::uint8_t>(region_top + run.row);
    std::memset(l + run.u0, kGnd, static_cast<std::size_t>(run.u1 - run.u0));
  }
}

void ObstacleMapper::build(const cv::Mat& disp, int region_top, const GroundLine& line,
                           double height_m, const ObstacleConfig& cfg, ObstacleMap& map,
                           double roll_rad, int fit_top, int far_limit_row) {
  const int w = geometry_.width, h = geometry_.height;
  if (disp.type() != CV_16UC1 || disp.cols != w || disp.rows != h) {
    throw Error("obstacle map: disparity must be CV_16UC1 of the geometry's size");
  }
  map.labels.create(h, w, CV_8UC1);
  region_top = std::clamp(region_top, 0, h);
  map.region_top = region_top;
  map.camera = geometry_;
  map.camera.height_m = height_m;
  double line_height_m = 0, line_tilt_rad = 0;
  if (plane_from_line(line, geometry_, line_height_m, line_tilt_rad))
    map.camera.tilt_rad = line_tilt_rad;

  // Per-row thresholds. A pixel with disparity d on row v, where the ground has disparity g, lies
  // on the viewing ray at g / d of the distance to the ground point, i.e. H = h (1 - g / d) above
  // the plane: H > tol  <=>  d > g / (1 - tol / h); H < -drop  <=>  d < g / (1 + drop / h).
  // Tolerance per distance: the disparity noise sigma_d is about constant in pixels, i.e. grows
  // in depth as Z^2 sigma_d / (f B) and in height as h sigma_d / g (the ray descends h / Z_g per
  // metre of depth), so the height tolerance is max(tol, h m / g) with the margin m = k sigma_d
  // (min_margin_px): the thresholds below, exactly. Rows above the region the line was fitted on
  // (the far region) see the line extrapolated; its slope error grows the margin linearly with the
  // rows above the fitted region.
  const double up = 1.0 - cfg.obstacle_tolerance_m / height_m;
  const double down = 1.0 + cfg.dropoff_tolerance_m / height_m;
  const int fitted_top = fit_top < 0 ? region_top : std::clamp(fit_top, 0, h);
  const double margin_per_row = cfg.line_slope_error * std::abs(line.a);
  // Rows beyond the far limit: the ground is held at the limit row's (a point nearer than the
  // limit along such a ray lies above the ground there), no drop-offs.
  const int far_limit = far_limit_row < 0 ? region_top : std::clamp(far_limit_row, region_top, h);
  for (int v = region_top; v < h; ++v) {
    const double g = line.at(std::max(v, std::min(far_limit, h - 1)));
    const double margin =
        v >= fitted_top ? cfg.min_margin_px : cfg.far_margin_px + margin_per_row * (fitted_top - v);
    const double obs = std::max(up > 0 ? g / up : 1e9, g + margin);
    const double drop = std::min(g / down, g - margin);
    obstacle_word_[v] = static_cast<int>(std::clamp(std::floor(8.0 * obs), -1.0, 70000.0));
    dropoff_word_[v] =
        v < far_limit ? 0 : static_cast<int>(std::clamp(std::ceil(8.0 * drop), 0.0, 70000.0));
  }

  // Near field: rows whose ground point is nearer than near_field_m.
  const double g_near = geometry_.focal_px * geometry_.baseline_m / cfg.near_field_m;
  near_top_ = h;
  if (line.a > 0) {
    near_top_ = static_cast<int>(std::ceil((g_near - line.b) / line.a));
  } else if (line.b >= g_near) {
    near_top_ = region_top;
  }
  // Not above the fitted region: the far region (extrapolated line, low texture far away) keeps
  // its invalid pixels kUnknown, as before it was mapped.
  near_top_ = std::clamp(near_top_, std::max(region_top, fitted_top), h);
  const int bs = std::max(cfg.invalid_block_px, 4);
  const int blocks = (w + bs - 1) / bs;

  for (int v = 0; v < region_top; ++v) {
    std::memset(map.labels.ptr<std::uint8_t>(v), static_cast<int>(Label::kOutside), w);
  }
  constexpr auto kOut = static_cast<std::uint8_t>(Label::kOutside);
  constexpr auto kObs = static_cast<std::uint8_t>(Label::kObstacle);
  constexpr auto kUnk = static_cast<std::uint8_t>(Label::kUnknown);

  // Confidence (docs/ground.md, "Confidence"): the local support of each valid pixel; a pixel
  // below min_support is untrusted and becomes kUnknown. Invalid pixels have confidence 0.
  const bool use_confidence = cfg.support_radius_px > 0;
  std::uint8_t min_confidence = 0;
  if (use_confidence) {
    SupportWindow window;
    window.radius_px = cfg.support_radius_px;
    window.step_px = std::clamp(cfg.support_step_px, 1, cfg.support_radius_px);
    window.tolerance_words = static_cast<int>(std::lround(8.0 * cfg.support_tolerance_px));
    window.row_slope_words = std::min(8.0 * std::abs(line.a), 64.0);
    confidence_.compute(disp, region_top, window, map.confidence);
    min_confidence =
        static_cast<std::uint8_t>(std::clamp(std::lround(255.0 * cfg.min_support), 0L, 255L));
  } else {
    map.confidence.release();
  }
  zero_row_.resize(static_cast<std::size_t>(w));  // no-op after the first frame

  for (int v = region_top; v < h; ++v) {
    const std::uint16_t* p = disp.ptr<std::uint16_t>(v);
    const std::uint8_t* conf =
        use_confidence ? map.confidence.ptr<std::uint8_t>(v) : zero_row_.data();
    std::uint8_t* out = map.labels.ptr<std::uint8_t>(v);
    // Thresholds clamped to the word range. An obstacle word below 0 (the ground above the
    // horizon here) is 0: every valid word is an obstacle. kOutside for kOutsideWord, else
    // kUnknown for invalid or untrusted (min_confidence 0: never), else kDropOff below dw,
    // kObstacle above ow, kGround: a SIMD kernel (Highway, dispatched at run time).
    const std::uint16_t ow = static_cast<std::uint16_t>(std::clamp(obstacle_word_[v], 0, 0xFFFF));
    const std::uint16_t dw = static_cast<std::uint16_t>(std::clamp(dropoff_word_[v], 0, 0xFFFF));
    kernels::label_row(p, conf, out, w, ow, dw, min_confidence);
  }
  // Beyond the far limit only the obstacles nearer than it are mapped; the rest is not analysed.
  for (int v = region_top; v < far_limit; ++v) {
    std::uint8_t* out = map.labels.ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u) out[u] = out[u] == kObs ? kObs : kOut;
  }

  // Near-field invalid blocks (seed 001, section 7: uniform or transparent surfaces give large
  // holes): a block of bs x bs pixels from near_top_ down that is mostly invalid is an obstacle
  // only where the evidence says so: the block below it (nearer, same columns) is mostly trusted
  // (its ground, or whatever it shows, ends there: how a drop-off's far side or a close uniform
  // object looks), or is such an obstacle block itself. Elsewhere (a plain floor, the holes of
  // weak texture) its invalid pixels stay kUnknown. Decided from the bottom up.
  if (near_top_ < h) {
    const int block_rows = (h - near_top_ + bs - 1) / bs;
    const std::size_t cells =
        static_cast<std::size_t>(block_rows) * static_cast<std::size_t>(blocks);
    const std::size_t most =
        static_cast<std::size_t>((h + bs - 1) / bs) * static_cast<std::size_t>(blocks);
    if (block_pixels_.size() < most) {  // the first frame only
      block_pixels_.resize(most);
      block_invalid_.resize(most);
      block_trusted_.resize(most);
      block_obstacle_.resize(most);
    }
    for (int br = 0; br < block_rows; ++br) {
      const int v0 = near_top_ + br * bs, v1 = std::min(v0 + bs, h);
      for (int b = 0; b < blocks; ++b) {
        const int u0 = b * bs, u1 = std::min(u0 + bs, w);
        int pixels = 0, invalid = 0, trusted = 0;
        for (int r = v0; r < v1; ++r) {
          const std::uint16_t* p = disp.ptr<std::uint16_t>(r);
          const std::uint8_t* l = map.labels.ptr<std::uint8_t>(r);
          for (int u = u0; u < u1; ++u) {
            pixels += p[u] != kOutsideWord;
            invalid += p[u] == 0;
            trusted += l[u] != kUnk && l[u] != kOut;
          }
        }
        const std::size_t i = static_cast<std::size_t>(br) * blocks + b;
        block_pixels_[i] = pixels;
        block_invalid_[i] = invalid;
        block_trusted_[i] = trusted;
      }
    }
    for (int br = block_rows - 1; br >= 0; --br) {
      for (int b = 0; b < blocks; ++b) {
        const std::size_t i = static_cast<std::size_t>(br) * blocks + b;
        const int pixels = block_pixels_[i];
        const bool mostly_invalid =
            pixels >= bs * bs / 4 && block_invalid_[i] >= cfg.invalid_block_fraction * pixels;
        bool evidence = cfg.invalid_ground_fraction <= 0;
        if (br + 1 < block_rows) {
          const std::size_t below = i + static_cast<std::size_t>(blocks);
          evidence = evidence || block_obstacle_[below] != 0 ||
                     (block_pixels_[below] > 0 &&
                      block_trusted_[below] >= cfg.invalid_ground_fraction * block_pixels_[below]);
        }
        block_obstacle_[i] = static_cast<std::uint8_t>(mostly_invalid && evidence);
      }
    }
    for (std::size_t i = 0; i < cells; ++i) {
      if (block_obstacle_[i] == 0) continue;
      const int br = static_cast<int>(i / static_cast<std::size_t>(blocks));
      const int b = static_cast<int>(i % static_cast<std::size_t>(blocks));
      const int v0 = near_top_ + br * bs, v1 = std::min(v0 + bs, h);
      const int u0 = b * bs, u1 = std::min(u0 + bs, w);
      for (int r = v0; r < v1; ++r) {
        const std::uint16_t* p = disp.ptr<std::uint16_t>(r);
        std::uint8_t* l = map.labels.ptr<std::uint8_t>(r);
        for (int u = u0; u < u1; ++u) l[u] = p[u] == 0 ? kObs : l[u];
      }
    }
  }

  if (cfg.left_border_margin_px >= 0) {
    // Pixel (u, v) of this frame comes from input column sx = cx + c (u - cx) - s (v - cy)
    // (rotate_disparity); it lies in the band when sx < band(v), i.e. u < u_end(v).
    const double c = std::cos(roll_rad), s = std::sin(roll_rad);
    const double cx = geometry_.cx, cy = geometry_.cy;
    const int nearest_word = h > 0 ? obstacle_word_[h - 1] : 0;
    for (int v = region_top; v < h; ++v) {
      // The engine's errors at the border reach as far in the far rows (small disparities) as
      // near: their band is as wide as the nearest row's (docs/ground.md, "Far region").
      const int band_word =
          v < fitted_top ? std::max(obstacle_word_[v], nearest_word) : obstacle_word_[v];
      const double band = (std::max(band_word, 0) + 7) / 8 + cfg.left_border_margin_px;
      const double u_end = cx + (band - cx + s * (v - cy)) / c;
      const int end = static_cast<int>(std::clamp(std::ceil(u_end), 0.0, static_cast<double>(w)));
      std::uint8_t* out = map.labels.ptr<std::uint8_t>(v);
      for (int u = 0; u < end; ++u) {
        if (out[u] != kOut) out[u] = kUnk;
      }
    }
  }
  if (cfg.speckle_radius_px > 0) remove_speckles(map, region_top, cfg.speckle_radius_px);
  if (cfg.min_obstacle_size_m > 0 || cfg.min_dropoff_size_m > 0) {
    remove_small_hazards(disp, map, region_top, cfg.min_obstacle_size_m, cfg.min_dropoff_size_m);
  }

  if (cfg.depth) {
    map.depth_m.create(h, w, CV_32FC1);
    const int lut = static_cast<int>(depth_lut_.size());
    const float fb8 = static_cast<float>(8.0 * geometry_.focal_px * geometry_.baseline_m);
    for (int v = 0; v < region_top; ++v) {
      std::memset(map.depth_m.ptr<float>(v), 0, sizeof(float) * w);
    }
    for (int v = region_top; v < h; ++v) {
      // z = depth_lut_[x] for x < lut, 0 for kOutsideWord, else fb8 / x (SIMD gathers).
      kernels::depth_row(disp.ptr<std::uint16_t>(v), map.depth_m.ptr<float>(v), w,
                         depth_lut_.data(), lut, fb8);
    }
  }
}

}  // namespace glasses::ground

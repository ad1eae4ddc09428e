// SPDX-License-Identifier: Apache-2.0
#include "glasses/ground/detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "glasses/stereo/error.hpp"

namespace glasses::ground {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Checker {
  std::optional<ConfigIssue> issue;
  void range(const char* key, double x, double lo, double hi, bool lo_open, bool hi_open) {
    if (issue) return;
    const bool ok =
        std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
    if (!ok) {
      auto num = [](double y) {
        std::string s = std::to_string(y);
        s.erase(s.find_last_not_of('0') + 1);
        if (!s.empty() && s.back() == '.') s.pop_back();
        return s;
      };
      issue = ConfigIssue{
          key, std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]")};
    }
  }
  void closed(const char* key, double x, double lo, double hi) {
    range(key, x, lo, hi, false, false);
  }
  void ransac(const std::string& prefix, const RansacConfig& r, double max_threshold) {
    auto k = [&](const char* n) {
      scratch = prefix + n;
      return scratch.c_str();
    };
    range(k("threshold"), r.threshold, 0, max_threshold, true, false);
    closed(k("pretest_points"), r.pretest_points, 1, 10);
    range(k("confidence"), r.confidence, 0.5, 1, false, true);
    closed(k("max_hypotheses"), r.max_hypotheses, 1, 100000);
    closed(k("refine_iterations"), r.refine_iterations, 0, 20);
  }
  std::string scratch;
};

}  // namespace

std::optional<ConfigIssue> GroundConfig::validate() const {
  Checker c;
  c.range("region_top_fraction", region_top_fraction, 0, 0.95, false, false);
  c.closed("map_top_fraction", map_top_fraction, 0, region_top_fraction);
  c.range("map_max_distance_m", map_max_distance_m, 0, 1000, true, false);
  c.closed("map_min_disparity_px", map_min_disparity_px, 0, 1000);
  c.closed("bin_shift", bin_shift, 0, 3);
  c.closed("max_disparity_px", max_disparity_px, 2, 4000);
  c.closed("min_cell_count", min_cell_count, 1, 10000);
  c.closed("cell_fraction", cell_fraction, 0, 1);
  c.closed("cell_radius_px", cell_radius_px, 0, 4);
  c.ransac("ransac.", ransac, 8);
  c.closed("threshold_rows", threshold_rows, 0, 100);
  c.closed("min_row_gap", min_row_gap, 0, 100);
  c.range("slope_min_ratio", slope_min_ratio, 0, 1, true, false);
  c.closed("slope_max_ratio", slope_max_ratio, 1, 100);
  c.closed("min_inlier_row_fraction", min_inlier_row_fraction, 0, 1);
  c.closed("min_inliers", min_inliers, 2, 100000);
  c.range("min_height_m", min_height_m, 0, 10, true, false);
  c.range("max_height_m", max_height_m, min_height_m, 100, true, false);
  c.closed("max_previous_frames", max_previous_frames, 0, 100000);
  c.closed("roll.threshold_px", roll.threshold_px, 0, 1000);
  c.range("roll.max_deg", roll.max_deg, 0, 45, true, false);
  c.range("roll.scan_top_fraction", roll.scan_top_fraction, 0, 0.95, false, false);
  c.range("roll.mode_top_fraction", roll.mode_top_fraction, 0, 1, false, true);
  c.range("roll.mode_bottom_fraction", roll.mode_bottom_fraction, roll.mode_top_fraction, 1, true,
          false);
  c.closed("roll.mode_areas", roll.mode_areas, 1, 16);
  c.closed("roll.min_mode_pixels", roll.min_mode_pixels, 0, 1e7);
  c.closed("roll.band_px", roll.band_px, 0.125, 4);
  c.closed("roll.band_rows", roll.band_rows, 0, 100);
  c.closed("roll.min_column_count", roll.min_column_count, 1, 10000);
  c.closed("roll.max_column_count", roll.max_column_count, 0, 100000);
  c.closed("roll.min_columns", roll.min_columns, 2, 10000);
  c.closed("roll.min_dx", roll.min_dx, 0, 1000);
  c.ransac("roll.ransac.", roll.ransac, 50);
  c.range("obstacle.obstacle_tolerance_m", obstacle.obstacle_tolerance_m, 0, 0.5 * min_height_m,
          true, false);
  c.range("obstacle.dropoff_tolerance_m", obstacle.dropoff_tolerance_m, 0, 10, true, false);
  c.closed("obstacle.min_margin_px", obstacle.min_margin_px, 0, 16);
  c.closed("obstacle.far_margin_px", obstacle.far_margin_px, 0, 16);
  c.closed("obstacle.line_slope_error", obstacle.line_slope_error, 0, 1);
  c.range("obstacle.near_field_m", obstacle.near_field_m, 0, 1000, true, false);
  c.closed("obstacle.invalid_block_px", obstacle.invalid_block_px, 4, 256);
  c.range("obstacle.invalid_block_fraction", obstacle.invalid_block_fraction, 0, 1, true, false);
  c.closed("obstacle.left_border_margin_px", obstacle.left_border_margin_px, -1, 256);
  c.closed("obstacle.speckle_radius_px", obstacle.speckle_radius_px, 0, 16);
  c.closed("obstacle.min_obstacle_size_m", obstacle.min_obstacle_size_m, 0, 10);
  c.closed("obstacle.min_dropoff_size_m", obstacle.min_dropoff_size_m, 0, 10);
  c.closed("obstacle.support_radius_px", obstacle.support_radius_px, 0, 16);
  // At most 15 x 15 samples (DisparityConfidence counts in 8 bits of 255); not used when off.
  if (obstacle.support_radius_px > 0) {
    c.closed("obstacle.support_step_px", obstacle.support_step_px,
             std::max((obstacle.support_radius_px + 6) / 7, 1), obstacle.support_radius_px);
  }
  c.closed("obstacle.support_tolerance_px", obstacle.support_tolerance_px, 0, 16);
  c.closed("obstacle.min_support", obstacle.min_support, 0, 1);
  c.closed("obstacle.invalid_ground_fraction", obstacle.invalid_ground_fraction, 0, 1);
  return c.issue;
}

void GroundConfig::check() const {
  if (auto issue = validate()) {
    throw Error("ground config: " + issue->key + " must be in " + issue->allowed);
  }
}

const char* to_string(LineSource source) {
  switch (source) {
    case LineSource::kFit:
      return "fit";
    case LineSource::kPrevious:
      return "previous";
    case LineSource::kNominal:
      return "nominal";
  }
  return "?";
}

static int max_word_of(const GroundConfig& c) {
  return std::clamp(static_cast<int>(std::lround(c.max_disparity_px * 8)) + 1, 2, 0xFFFF);
}

/// First row of the obstacle map for the ground plane of camera `g` (height and tilt) and its line:
/// from the search region's top upwards while the ground point of the row is below the horizon, at
/// most map_max_distance_m ahead and its disparity at least map_min_disparity_px (all three only
/// get worse upwards), and not above `limit`.
static int map_top_of(const CameraGeometry& g, const GroundLine& line, const GroundConfig& c,
                      int region_top, int limit) {
  int top = region_top;
  while (top > limit) {
    const int v = top - 1;
    const double depression = ray_depression_rad(g, v);
    if (!(depression > 0)) break;
    if (g.height_m / std::tan(depression) > c.map_max_distance_m) break;
    if (line.at(v) < c.map_min_disparity_px) break;
    top = v;
  }
  return top;
}

/// The map's fixed first row: map_top_of the nominal geometry, not above map_top_fraction.
static int map_top_of(const CameraGeometry& g, const GroundConfig& c, int region_top) {
  const int limit =
      std::clamp(static_cast<int>(std::lround(c.map_top_fraction * g.height)), 0, region_top);
  return map_top_of(g, nominal_ground_line(g), c, region_top, limit);
}

static const GroundConfig& checked(const CameraGeometry& g, const GroundConfig& c) {
  g.validate();
  c.check();
  return c;
}

GroundDetector::GroundDetector(const CameraGeometry& geometry, const GroundConfig& config)
    : geometry_(geometry),
      config_(checked(geometry, config)),
      max_word_(max_word_of(config)),
      region_top_(
          std::clamp(static_cast<int>(std::lround(config.region_top_fraction * geometry.height)), 0,
                     geometry.height - 1)),
      map_top_(map_top_of(geometry, config, region_top_)),
      scan_top_(std::clamp(static_cast<int>(std::lround(config.map_top_fraction * geometry.height)),
                           0, map_top_)),
      cell_radius_bins_(static_cast<int>(std::lround(config.cell_radius_px * 8)) >>
                        config.bin_shift),
      nominal_(nominal_ground_line(geometry)),
      rng_(config.seed),
      vdisp_(geometry.height, max_word_, config.bin_shift),
      roll_(geometry.width, geometry.height, max_word_, geometry.cx, geometry.cy),
      mapper_(geometry, max_word_) {
  const std::size_t cap =
      VDisparity::max_points(geometry.height - region_top_, geometry.width, vdisp_.bins(),
                             config.min_cell_count, cell_radius_bins_);
  points_.reserve(cap);
  estimator_.reserve(cap);
  row_seen_.assign(geometry.height, 0);
  roll_config_ = config_.roll;
  ground_ransac_ = config_.ransac;
  ground_ransac_.threshold =
      std::max(ground_ransac_.threshold, config_.threshold_rows * nominal_.a);
  roll_config_.band_px = std::max(roll_config_.band_px, roll_config_.band_rows * nominal_.a);
  if (roll_config_.max_column_count == 0 && nominal_.a > 0) {
    roll_config_.max_column_count =
        static_cast<int>(std::ceil(1.5 * (2 * roll_config_.band_px / nominal_.a + 1)));
  }
  rotated_.create(geometry.height, geometry.width, CV_16UC1);
  rotated_.setTo(cv::Scalar(kOutsideWord));
  // Rows of a rotation that are read: the obstacle map's (from scan_top_; the confidence's window
  // reaches support_radius_px above it), the search region's and, before a second roll pass,
  // the roll estimate's (its scan and mode rows).
  const auto rows_of = [&](double fraction) {
    return std::clamp(static_cast<int>(std::lround(fraction * geometry.height)), 0,
                      geometry.height);
  };
  rotate_top_ =
      std::clamp(std::min(region_top_, scan_top_ - std::max(config_.obstacle.support_radius_px, 0)),
                 0, geometry.height);
  first_rotate_top_ = !roll_config_.second_pass
                          ? rotate_top_
                          : std::min({rotate_top_, rows_of(roll_config_.scan_top_fraction),
                                      rows_of(roll_config_.mode_top_fraction)});
  prev_labels_.create(geometry.height, geometry.width, CV_8UC1);
  work_ = &rotated_;
}

void GroundDetector::reset() {
  rng_.seed(config_.seed);
  have_prev_labels_ = false;
  prev_roll_ = 0;
  have_last_ = false;
  misses_ = 0;
}

const GroundResult& GroundDetector::process(const cv::Mat& disparity, ObstacleMap& map) {
  if (disparity.type() != CV_16UC1 || disparity.cols != geometry_.width ||
      disparity.rows != geometry_.height) {
    throw Error("ground: disparity frame must be CV_16UC1 of " + std::to_string(geometry_.width) +
                "x" + std::to_string(geometry_.height));
  }
  GroundResult& r = result_;
  r = GroundResult{};

  // 1. Roll.
  work_ = &disparity;
  double applied = 0;
  if (config_.roll.enabled) {
    roll_.estimate(disparity, have_prev_labels_ ? prev_labels_ : empty_, prev_roll_, roll_config_,
                   rng_, roll_result_);
    r.roll_stats = roll_result_.fit.stats;
    r.roll_from_previous = roll_result_.mode_from_previous;
    if (roll_result_.found) {
      r.roll_found = true;
      r.roll_deg = roll_result_.roll_rad / kDeg;
      const double spread =
          std::abs(std::tan(roll_result_.roll_rad)) * nominal_.a * geometry_.width;
      if (spread > config_.roll.threshold_px) {
        rotate_disparity(disparity, rotated_, roll_result_.roll_rad, geometry_.cx, geometry_.cy,
                         first_rotate_top_);
        work_ = &rotated_;
        applied = roll_result_.roll_rad;
        r.rotated = true;
        if (config_.roll.second_pass) {
          // Residual roll of the rotated frame (its band is nearly level), then one rotation of
          // the input by the sum. Previous labels are mapped relative to this frame.
          roll_.estimate(rotated_, have_prev_labels_ ? prev_labels_ : empty_, prev_roll_ - applied,
                         roll_config_, rng_, roll_result2_);
          r.roll_stats.hypotheses += roll_result2_.fit.stats.hypotheses;
          r.roll_stats.point_evaluations += roll_result2_.fit.stats.point_evaluations;
          if (roll_result2_.found &&
              std::abs(roll_result2_.roll_rad) < config_.roll.max_deg * kDeg) {
            applied += roll_result2_.roll_rad;
            r.roll_deg = applied / kDeg;
            rotate_disparity(disparity, rotated_, applied, geometry_.cx, geometry_.cy, rotate_top_);
          }
        }
      }
    }
  }

  // 2. v-disparity and ground line.
  const int h = geometry_.height;
  vdisp_.compute(*work_, region_top_, h);
  vdisp_.extract(config_.min_cell_count, config_.cell_fraction, cell_radius_bins_,
                 config_.cell_peaks, points_);
  r.points = static_cast<int>(points_.size());
  LineModel model;
  model.min_dx = config_.min_row_gap;
  model.slope_min = config_.slope_min_ratio * nominal_.a;
  model.slope_max = config_.slope_max_ratio * nominal_.a;
  GroundLine line;
  if (estimator_.estimate(model, points_, ground_ransac_, rng_, fit_)) {
    r.ground_stats = fit_.stats;
    std::fill(row_seen_.begin(), row_seen_.end(), 0);
    for (int i : estimator_.inliers()) row_seen_[static_cast<int>(points_[i].x)] = 1;
    for (int v = region_top_; v < h; ++v) r.inlier_rows += row_seen_[v];
    r.inliers = fit_.inliers;
    r.inlier_ratio = fit_.inlier_ratio;
    line = {fit_.params[0], fit_.params[1]};
    double hh = 0, tilt = 0;
    r.found = model.plausible(fit_.params) && fit_.inliers >= config_.min_inliers &&
              r.inlier_rows >= config_.min_inlier_row_fraction * (h - region_top_) &&
              plane_from_line(line, geometry_, hh, tilt) && hh >= config_.min_height_m &&
              hh <= config_.max_height_m;
    if (r.found) r.height_m = hh;
  }

  // 3. Fallbacks.
  if (r.found) {
    r.source = LineSource::kFit;
    last_ = line;
    have_last_ = true;
    misses_ = 0;
  } else {
    ++misses_;
    if (have_last_ && misses_ <= config_.max_previous_frames) {
      r.source = LineSource::kPrevious;
      line = last_;
    } else {
      r.source = LineSource::kNominal;
      line = nominal_;
    }
    double hh = 0, tilt = 0;
    r.height_m = plane_from_line(line, geometry_, hh, tilt) ? hh : geometry_.height_m;
  }
  r.height_m = std::clamp(r.height_m, config_.min_height_m, config_.max_height_m);
  r.frames_since_fit = misses_;
  r.a = line.a;
  r.b = line.b;

  // 4. Obstacle map. The far limits follow the plane of the line in use (a head pitched up by 8
  // degrees would otherwise map the nominal 3.5 m row at 5.4 m, where the stereo's error is two to
  // three times the margin), never above the fixed map_top_: rows in between are kOutside.
  int frame_top = map_top_;
  if (map_top_ < region_top_) {
    CameraGeometry plane = geometry_;
    double tilt = 0;
    if (plane_from_line(line, geometry_, plane.height_m, tilt)) {
      plane.tilt_rad = tilt;
      frame_top = map_top_of(plane, line, config_, region_top_, map_top_);
    }
  }
  r.map_top_frame = frame_top;
  // Rows from scan_top_ to the far limit see the ground beyond it: only what stands nearer than
  // the limit is mapped there (a hanging object seen only in the top rows, docs/ground.md).
  mapper_.build(*work_, scan_top_, line, r.height_m, config_.obstacle, map, applied, region_top_,
                frame_top);
  map.region_top = scan_top_;
  map.rotated = r.rotated;
  map.roll_rad = applied;
  map.labels.copyTo(prev_labels_);
  have_prev_labels_ = r.found;
  prev_roll_ = applied;
  return r;
}

}  // namespace glasses::ground

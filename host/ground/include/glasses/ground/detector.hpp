// SPDX-License-Identifier: Apache-2.0
// GroundDetector: roll compensation, v-disparity ground line, fallbacks and obstacle map per frame
// (seed 001 section 5, docs/ground.md). Allocation-free per frame after the first.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "glasses/ground/geometry.hpp"
#include "glasses/ground/obstacle.hpp"
#include "glasses/ground/obstacle_map.hpp"
#include "glasses/ground/robust.hpp"
#include "glasses/ground/roll.hpp"
#include "glasses/ground/vdisparity.hpp"

namespace glasses::ground {

struct ConfigIssue {
  std::string key;      ///< e.g. "ground.ransac.threshold"
  std::string allowed;  ///< e.g. "(0, 4]"
};

struct GroundConfig {
  // Region and v-disparity.
  double region_top_fraction = 0.5;  ///< ground search region: rows >= this * height
  /// The obstacle map covers a taller region than the ground search (docs/ground.md, "Far
  /// region"): rows >= map_top_fraction * height (at most region_top_fraction) whose nominal
  /// ground point lies at most map_max_distance_m ahead (horizontal distance) and has a
  /// disparity of at least map_min_disparity_px. Rows above that (from map_top_fraction * height)
  /// map only the obstacles nearer than that limit, all else kOutside. The line fitted on
  /// the search region is extrapolated to the rows above it, with a margin growing with the
  /// distance from the search region (ObstacleConfig::line_slope_error).
  /// In each frame the far limits apply to the plane of the line in use (GroundResult::
  /// map_top_frame). Default 0.5: off (the map is the search region). 0 turns the far region on
  /// (with feedback regions of y0 = 0); not the default yet: floor noise in the far rows (plain
  /// floors, the left side) and the spoken distance (docs/ground.md, "Far region").
  double map_top_fraction = 0.5;
  /// The far limit: 3.5 m (the camera senses 1-5 m; beyond 3.5 m the far margin's height
  /// tolerance exceeds 0.27 m at 320x240, and far rows add false alarms: docs/ground.md).
  double map_max_distance_m = 3.5;
  double map_min_disparity_px = 2.0;  ///< a 0.20 m obstacle still stands out by > 0.25 px
  int bin_shift = 0;                  ///< v-disparity bin = 2^bin_shift / 8 px (0 -> 1/8 px)
  double max_disparity_px = 64;       ///< larger disparities are left out of the v-disparity
  int min_cell_count = 4;             ///< a cell becomes a point with at least this count ...
  double cell_fraction = 0.1;         ///< ... and this share of the row's valid pixels
  /// A cell's count is the sum of the bins within +-cell_radius_px (row-wise box smoothing of the
  /// v-disparity; 0: the bin alone). Dense stereo spreads a row's ground over several 1/8 px bins.
  double cell_radius_px = 0.25;
  bool cell_peaks = true;  ///< only local maxima of a row's smoothed counts become points
  // Ground line.
  /// Ground-line estimator; the inlier threshold used is max(ransac.threshold, threshold_rows *
  /// nominal slope), i.e. never below the disparity change of threshold_rows image rows.
  RansacConfig ransac{.threshold = 0.25, .max_hypotheses = 300, .weighted_sampling = true};
  double threshold_rows = 2.5;
  double min_row_gap = 2;        ///< samples on rows closer than this are degenerate
  double slope_min_ratio = 0.5;  ///< plausible slope range relative to the nominal slope
  double slope_max_ratio = 2.0;
  double min_inlier_row_fraction = 0.4;  ///< inliers must cover this share of the region's rows
  int min_inliers = 10;
  double min_height_m = 0.3;  ///< plausible camera height implied by the line
  double max_height_m = 3.0;
  int max_previous_frames = 10;  ///< frames the last fitted line is reused before nominal
  std::uint64_t seed = 1;
  RollConfig roll;
  ObstacleConfig obstacle;

  std::optional<ConfigIssue> validate() const;
  /// Throws glasses::Error("ground config: <key> must be in <range>") on the first bad key.
  void check() const;
};

enum class LineSource : std::uint8_t { kFit, kPrevious, kNominal };
const char* to_string(LineSource source);

struct GroundResult {
  bool found = false;  ///< a line was fitted in this frame
  double a = 0;        ///< ground line used for the map: d = a v + b
  double b = 0;
  LineSource source = LineSource::kNominal;
  double roll_deg = 0;  ///< estimated roll (0 when not found / disabled)
  bool roll_found = false;
  bool roll_from_previous = false;  ///< the roll's disparity mode came from the previous ground
  bool rotated = false;  ///< the frame was rotated by roll_deg before the ground detection
  double inlier_ratio = 0;
  int inliers = 0;
  int inlier_rows = 0;
  int points = 0;       ///< v-disparity points handed to the fit
  double height_m = 0;  ///< camera height used for the tolerances
  int frames_since_fit = 0;
  /// First labelled row of this frame's map (>= map_top()): the far limits (map_max_distance_m,
  /// map_min_disparity_px) applied to the plane of the line in use, so that a head pitched up does
  /// not map ground beyond the far limit (docs/ground.md, "Far region"). Rows in
  /// [scan_top(), map_top_frame) map only the obstacles nearer than the limit (else kOutside).
  int map_top_frame = 0;
  RansacStats ground_stats;
  RansacStats roll_stats;
};

class GroundDetector {
 public:
  GroundDetector(const CameraGeometry& geometry, const GroundConfig& config = {});

  /// One CV_16UC1 frame of the geometry's size (value = round(8 d), 0 = invalid).
  const GroundResult& process(const cv::Mat& disparity, ObstacleMap& map);

  const GroundResult& result() const { return result_; }
  /// The frame the ground was detected in (the input or its rotation).
  /// Points to the caller's frame when it was not rotated: valid until that frame changes. A
  /// rotation holds only the rows the stages read, from the obstacle map's first row less the
  /// confidence window's radius (rows above hold kOutsideWord or an earlier rotation).
  const cv::Mat& compensated() const { return *work_; }
  /// Inlier threshold of the ground line in pixels of disparity.
  double ground_threshold_px() const { return ground_ransac_.threshold; }
  const VDisparity& vdisparity() const { return vdisp_; }
  const std::vector<WeightedPoint>& points() const { return points_; }
  const GroundConfig& config() const { return config_; }
  const CameraGeometry& geometry() const { return geometry_; }
  int region_top() const { return region_top_; }
  /// First row of the obstacle map (<= region_top(); from the nominal geometry, fixed; the
  /// ObstacleMap's region_top). Per frame the labelled rows may start lower
  /// (GroundResult::map_top_frame).
  int map_top() const { return map_top_; }
  /// First row of the obstacle map (the ObstacleMap's region_top): map_top_fraction x height, at
  /// most map_top(). Rows in [scan_top(), map_top_frame) see the ground beyond the far limit:
  /// there only kObstacle nearer than the limit is mapped, every other pixel is kOutside.
  int scan_top() const { return scan_top_; }
  /// Forget the previous frame (line, labels) and reseed the generator.
  void reset();

 private:
  CameraGeometry geometry_;
  GroundConfig config_;
  RollConfig roll_config_;  // config_.roll with the band widened to band_rows of the nominal line
  RansacConfig ground_ransac_;  // config_.ransac with the threshold widened to threshold_rows
  int max_word_;
  int region_top_;
  int map_top_;
  int scan_top_;
  int rotate_top_ = 0;        // first row of the rotated frame any stage reads
  int first_rotate_top_ = 0;  // and with the second roll pass reading the first rotation too
  int cell_radius_bins_;
  GroundLine nominal_;
  Rng rng_;
  VDisparity vdisp_;
  RollEstimator roll_;
  ObstacleMapper mapper_;
  RobustEstimator<LineModel> estimator_;
  std::vector<WeightedPoint> points_;
  std::vector<std::uint8_t> row_seen_;
  cv::Mat rotated_;
  cv::Mat prev_labels_;
  const cv::Mat* work_ = nullptr;
  cv::Mat empty_;
  bool have_prev_labels_ = false;
  double prev_roll_ = 0;
  bool have_last_ = false;
  GroundLine last_;
  int misses_ = 0;
  GroundResult result_;
  RollResult roll_result_;
  RollResult roll_result2_;
  RansacResult<LineModel::Params> fit_;
};

}  // namespace glasses::ground

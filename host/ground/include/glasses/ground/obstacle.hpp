// SPDX-License-Identifier: Apache-2.0
// Obstacle map from a ground line (docs/ground.md, "Obstacle map").
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "glasses/ground/confidence.hpp"
#include "glasses/ground/geometry.hpp"
#include "glasses/ground/obstacle_map.hpp"

namespace glasses::ground {

struct ObstacleConfig {
  double obstacle_tolerance_m = 0.10;  ///< higher above the ground than this -> kObstacle
  double dropoff_tolerance_m = 0.15;   ///< lower below the ground than this -> kDropOff
  double min_margin_px = 0.25;         ///< and at least this far from the ground line in disparity
  /// Rows above the ground search region (the far region, GroundConfig::map_top_fraction) get the
  /// line extrapolated: their margin is far_margin_px (instead of min_margin_px) plus
  /// line_slope_error x the line's slope per row above the search region's top (a relative error
  /// of the fitted slope; docs/ground.md, "Far region").
  double far_margin_px = 0.6;
  double line_slope_error = 0.1;
  double near_field_m = 2.5;  ///< rows whose ground is nearer than this form the near field
  int invalid_block_px = 16;  ///< block size of the near-field invalid-area test
  double invalid_block_fraction = 0.5;  ///< invalid share of a block that makes its holes obstacles
  bool depth = true;                    ///< fill ObstacleMap::depth_m (analysed region; 0 above)
  /// Left border: at column u a matcher can only find disparities <= u (the match u - d must lie
  /// in the right image), so where u < (the row's obstacle threshold in pixels) + this margin the
  /// disparity cannot tell an obstacle from the ground: such pixels become kUnknown. The margin
  /// covers the matching window reaching past the right image's border. < 0: off.
  int left_border_margin_px = 4;
  /// Speckle filter: a morphological opening of the hazard mask (kObstacle and kDropOff) with a
  /// (2r+1) x (2r+1) square; hazard pixels it removes (isolated stereo errors, blobs thinner than
  /// 2r+1 pixels) become kUnknown. 0: off.
  int speckle_radius_px = 2;
  /// Size filter (docs/ground.md, "Obstacle map"): after the speckle filter, each 8-connected
  /// component of one hazard class (kObstacle or kDropOff) is measured in metres at its depth
  /// (Z = f B / its mean disparity): width = columns spanned x Z / f, extent = rows spanned x
  /// Z / f. An obstacle component whose larger dimension is below min_obstacle_size_m, or a
  /// drop-off component below min_dropoff_size_m, is not a hazard the disparity can show: the
  /// stereo's coherent error patches on a weak, noisy texture (about +-1 px over a patch of the
  /// matching window's size) are 4-10 cm across, those below the ground (where the engines'
  /// mismatches fall) up to about 0.25 m. Such a component becomes kGround: a patch of the ground
  /// seen with a stereo error, not an unseen area (kUnknown would count towards the region's
  /// "cannot see" share on every noisy floor). A thin pole passes by its extent, a low box or a
  /// kerb by its width. Components holding invalid pixels (the near-field invalid-block rule) are
  /// kept. 0: off (both 0, the default for now: the filter is skipped). Measured setting: 0.15 and
  /// 0.20 (docs/ground.md; not the default yet: it costs one frame of a head-height bar in
  /// SimEvaluate.HangingBarAtHeadHeightIsDetected, 5 of 6, and the full sweep is to be re-run).
  double min_obstacle_size_m = 0;
  double min_dropoff_size_m = 0;
  /// Confidence (docs/ground.md, "Confidence"): a valid pixel is trusted when at least
  /// min_support of the valid samples of its support window (every support_step_px pixels within
  /// support_radius_px; at least kMinSupportSamples counted) are within support_tolerance_px of
  /// its disparity, widened by the ground line's slope per row of vertical offset; untrusted
  /// pixels become kUnknown. support_radius_px 0: off (every valid pixel trusted). On by
  /// default (radius 4 with invalid_ground_fraction 0.5, README "Issue 13's new rules").
  int support_radius_px = 4;
  int support_step_px = 2;
  double support_tolerance_px = 1.0;
  double min_support = 0.5;
  /// A mostly invalid near-field block (invalid_block_*) is an obstacle only where what can be
  /// seen ends just nearer than it: the trusted pixels (valid and not kUnknown: the ground, or an
  /// obstacle's lower part) of the block below it (nearer, same columns) are at least this share
  /// of that block's in-frame pixels, or the block below is such an obstacle block itself.
  /// Otherwise its invalid pixels stay kUnknown. 0: every mostly invalid block is an obstacle (the
  /// rule before the confidence); 0.5, the default, goes with the confidence.
  double invalid_ground_fraction = 0.5;
};

class ObstacleMapper {
 public:
  ObstacleMapper(const CameraGeometry& geometry, int max_word);

  /// Labels rows >= region_top of `disparity` (the compensated frame) against the line; height_m is
  /// the camera height used to turn the tolerances in metres into disparity thresholds per row.
  /// roll_rad: the rotation that turned the input frame into `disparity` (rotate_disparity about
  /// the principal point; 0 = not rotated), for the left-border band of the input.
  /// fit_top: first row of the region the line was fitted on (rows above it are extrapolated and
  /// get the wider margin); < 0: region_top.
  /// far_limit_row: rows in [region_top, far_limit_row) see the ground beyond the far limit
  /// (docs/ground.md, "Far region"): there only what stands nearer than the limit row's ground
  /// point is labelled (kObstacle where the word exceeds that row's obstacle threshold, with the
  /// margin of its own row), every other pixel is kOutside; < 0: region_top (no such rows).
  void build(const cv::Mat& disparity, int region_top, const GroundLine& line, double height_m,
             const ObstacleConfig& cfg, ObstacleMap& map, double roll_rad = 0.0, int fit_top = -1,
             int far_limit_row = -1);

  /// Per-row thresholds of the last build (words): obstacle if w > obstacle_word, drop-off if
  /// w < dropoff_word.
  int obstacle_word(int v) const { return obstacle_word_[v]; }
  int dropoff_word(int v) const { return dropoff_word_[v]; }
  int near_field_top() const { return near_top_; }

 private:
  void remove_speckles(ObstacleMap& map, int region_top, int radius);
  void remove_small_hazards(const cv::Mat& disparity, ObstacleMap& map, int region_top,
                            double min_obstacle_m, double min_dropoff_m);

  /// A run of one hazard class in one row: the unit of the size filter's union-find.
  struct HazardRun {
    int row = 0, u0 = 0, u1 = 0;  ///< columns [u0, u1)
    int parent = 0;               ///< union-find parent (a run index)
    std::uint8_t label = 0;
  };
  /// Per component root: its bounding box and disparity sum.
  struct HazardExtent {
    int u0 = 0, u1 = 0, v0 = 0, v1 = 0;
    std::int64_t word_sum = 0;
    int valid = 0, invalid = 0;
  };

  CameraGeometry geometry_;
  std::vector<float> depth_lut_;
  std::vector<int> obstacle_word_, dropoff_word_;
  DisparityConfidence confidence_;
  std::vector<std::uint8_t> zero_row_;  // the confidence of a row when it is off
  std::vector<int> block_pixels_, block_invalid_, block_trusted_;  // near-field blocks, row-major
  std::vector<std::uint8_t> block_obstacle_;
  std::vector<std::uint8_t> hazard_, row_run_, eroded_;  // speckle filter buffers (w * h)
  std::vector<std::uint8_t> pad_;                        // and one padded row
  std::vector<HazardRun> runs_;        // size filter: the runs of a frame (fixed capacity)
  std::vector<HazardExtent> extents_;  // and the extent of each run's component (at its root)
  std::vector<int> row_first_run_;     // first run index of each row (+1 sentinel)
  int near_top_ = 0;
};

}  // namespace glasses::ground

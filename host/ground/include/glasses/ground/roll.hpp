// SPDX-License-Identifier: Apache-2.0
// Roll (lateral tilt) estimation and compensation (seed 001 section 5, docs/ground.md "Roll").
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "glasses/ground/robust.hpp"

namespace glasses::ground {

/// Nearest-neighbour rotation of a CV_16UC1 disparity frame about (cx, cy), integer-exact (16.16
/// fixed point): dst(u, v) = src(R(angle) * ((u, v) - c) + c), kOutsideWord where the source pixel
/// falls outside. The disparity of a pixel is unchanged by a rotation about the optical axis.
/// dst must already be a CV_16UC1 matrix of the same size (never reallocated here). Only rows
/// >= row_begin of dst are written (the rows a caller reads; rows above are left as they are).
void rotate_disparity(const cv::Mat& src, cv::Mat& dst, double angle_rad, double cx, double cy,
                      int row_begin = 0);

struct RollConfig {
  bool enabled = true;
  /// Rotate the frame only when the roll spreads the ground's disparity along a row by more than
  /// this: |tan(roll)| * nominal slope * width > threshold_px (0.25 px: 1.7 deg for the glasses).
  double threshold_px = 0.25;
  /// When the frame is rotated, estimate the residual roll of the rotated frame and rotate the
  /// input once more by the sum (costs one more estimate and rotation on rotated frames).
  bool second_pass = true;
  double max_deg = 20.0;            ///< plausible roll range of the row-trend fit
  double scan_top_fraction = 0.25;  ///< rows >= this * height of the raw frame are scanned
  double mode_top_fraction =
      0.55;  ///< the mode is taken from rows [mode_top, mode_bottom) * height
  double mode_bottom_fraction = 0.85;
  int mode_areas = 3;         ///< fixed voting areas side by side when no previous ground
  int min_mode_pixels = 200;  ///< previous-ground pixels needed to use them for the mode
  double band_px = 0.25;      ///< points with |d - mode| <= band form the iso-disparity band,
  double band_rows = 3;       ///< band = max(band_px, band_rows * nominal slope) (detector)
  int min_column_count = 2;   ///< band pixels for a column to give a point ...
  /// ... and at most this many (0: no limit). The detector sets it to 1.5 x the band's expected
  /// thickness in rows (2 band / nominal slope + 1): thicker columns mix the ground band with an
  /// upright surface at the same disparity (a box face) and would pull the row trend.
  int max_column_count = 0;
  int min_columns = 30;  ///< inlier columns for a valid roll
  double min_dx = 4;     ///< degenerate sample: columns closer than this
  RansacConfig ransac{.threshold = 3.0, .max_hypotheses = 200};  ///< threshold in rows
};

struct RollResult {
  bool found = false;
  double roll_rad = 0;  ///< iso-disparity lines of the ground run along v = tan(roll) * u + c
  double mode_px = 0;   ///< mode of disparity used
  bool mode_from_previous = false;
  int columns = 0;  ///< columns handed to the fit
  RansacResult<LineModel::Params> fit;
};

class RollEstimator {
 public:
  /// (cx, cy): rotation centre (the principal point).
  RollEstimator(int width, int height, int max_word, double cx, double cy);

  /// prev_labels (CV_8UC1 in the previous compensated frame, Label values) may be empty; prev_roll
  /// is the rotation that produced it.
  void estimate(const cv::Mat& disparity, const cv::Mat& prev_labels, double prev_roll_rad,
                const RollConfig& cfg, Rng& rng, RollResult& out);

 private:
  int width_, height_, max_word_;
  double cx_, cy_;
  std::vector<std::uint32_t> hist_;
  std::vector<std::int32_t> col_sum_;  // sums of rows (< height^2 / 2)
  std::vector<std::int32_t> col_count_;
  std::vector<double> map_x_, map_y_;     // per column: the previous frame's x and y terms
  std::vector<std::uint16_t> row_votes_;  // words of one row's previous-ground votes
  std::vector<WeightedPoint> points_;
  RobustEstimator<LineModel> estimator_;
};

}  // namespace glasses::ground

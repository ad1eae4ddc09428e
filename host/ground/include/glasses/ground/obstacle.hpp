// SPDX-License-Identifier: Apache-2.0
// Obstacle map from a ground line (docs/ground.md, "Obstacle map").
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "glasses/ground/geometry.hpp"
#include "glasses/ground/obstacle_map.hpp"

namespace glasses::ground {

struct ObstacleConfig {
  double obstacle_tolerance_m = 0.10;  ///< higher above the ground than this -> kObstacle
  double dropoff_tolerance_m = 0.15;   ///< lower below the ground than this -> kDropOff
  double min_margin_px = 0.25;         ///< and at least this far from the ground line in disparity
  double near_field_m = 2.5;  ///< rows whose ground is nearer than this form the near field
  int invalid_block_px = 16;  ///< block size of the near-field invalid-area test
  double invalid_block_fraction = 0.5;  ///< invalid share of a block that makes its holes obstacles
  bool depth = true;                    ///< fill ObstacleMap::depth_m (analysed region; 0 above)
};

class ObstacleMapper {
 public:
  ObstacleMapper(const CameraGeometry& geometry, int max_word);

  /// Labels rows >= region_top of `disparity` (the compensated frame) against the line; height_m is
  /// the camera height used to turn the tolerances in metres into disparity thresholds per row.
  void build(const cv::Mat& disparity, int region_top, const GroundLine& line, double height_m,
             const ObstacleConfig& cfg, ObstacleMap& map);

  /// Per-row thresholds of the last build (words): obstacle if w > obstacle_word, drop-off if
  /// w < dropoff_word.
  int obstacle_word(int v) const { return obstacle_word_[v]; }
  int dropoff_word(int v) const { return dropoff_word_[v]; }
  int near_field_top() const { return near_top_; }

 private:
  CameraGeometry geometry_;
  std::vector<float> depth_lut_;
  std::vector<int> obstacle_word_, dropoff_word_;
  std::vector<std::uint8_t> invalid_label_;
  int near_top_ = 0;
};

}  // namespace glasses::ground

// SPDX-License-Identifier: Apache-2.0
// The shared real stereo scenes (../shared/data/stereo, see its README) and the metrics used to
// compare engines on them: bad-T "bad or missing", bad-T among estimates, and density.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace glasses::eval {

enum class BadRule { kAbsolute, kKitti };  // |e| > T, or KITTI's |e| > 3 px and |e| > 5 % of truth

struct StereoScene {
  std::string name;      ///< e.g. "teddy", "kitti-000005", "playground"
  cv::Mat left, right;   ///< CV_8UC1
  cv::Mat truth;         ///< CV_32FC1 disparity in pixels, 0 or non-finite = unknown
  cv::Mat mask;          ///< CV_8UC1, 255 where evaluated (mask and truth known)
  int disparities = 64;  ///< the scene's search range
  double threshold = 1;  ///< T of bad-T
  BadRule rule = BadRule::kAbsolute;
};

struct StereoScore {
  double bad_or_missing_pct = 0;  ///< evaluated pixels invalid or off by more than T
  double bad_estimates_pct = 0;   ///< among evaluated pixels with an estimate
  double density_pct = 0;         ///< evaluated pixels with an estimate
  double mean_abs_error_px = 0;   ///< over estimates that are not bad (sub-pixel accuracy)
  long evaluated = 0;
};

/// The data folder: `option` if given, else $GLASSES_DATA, else ../shared/data/stereo above the
/// repository root (found from the working directory upwards), else empty.
std::string find_data_dir(const std::string& option);

/// Names of the scenes with ground truth, in a fixed order.
std::vector<std::string> scene_names();

/// Loads one scene; throws glasses::Error naming the missing or bad file.
StereoScene load_scene(const std::string& data_dir, const std::string& name);

/// Reads a PFM file (grey "Pf"), rows stored bottom-to-top, returns CV_32FC1 top-to-bottom.
cv::Mat read_pfm(const std::string& path);

/// Scores pipeline words (CV_16UC1, round(8 d), 0 = invalid) against the scene's truth.
StereoScore score(const StereoScene& scene, const cv::Mat& words);

}  // namespace glasses::eval

// SPDX-License-Identifier: Apache-2.0
// Real scenes with ground-truth disparity (KITTI 2015 000005, ETH3D playground) and their reference
// ground line, for the real-scene test and the ablation (docs/ground.md, "Real scenes").
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "glasses/ground/geometry.hpp"

namespace glasses::ground::testing {

/// $GLASSES_DATA, else ../shared/data/stereo relative to the repository root; empty if missing.
std::string data_root();

/// Little-endian or big-endian PFM (Pf), rows stored bottom-to-top; returns CV_32FC1 top-to-bottom.
cv::Mat read_pfm(const std::string& path);

/// Where the detector's input disparity of a real scene comes from.
enum class Source {
  kGroundTruth,  ///< the scene's ground truth (KITTI: sparse LiDAR; ETH3D: dense)
  kModel,        ///< the stereo engine "model" on the scene's image pair, default StereoConfig
};
const char* to_string(Source source);

/// True when the "model" engine is linked in (development build).
bool have_model_engine();

struct RealScene {
  std::string name;
  Source source = Source::kGroundTruth;
  CameraGeometry
      geometry;          ///< height/tilt from the reference plane (KITTI: checked against 1.65 m)
  cv::Mat disparity_px;  ///< CV_32FC1, 0 = unknown
  cv::Mat words;         ///< CV_16UC1, round(8 d), 0 = unknown (ground truth)
  cv::Mat input;         ///< CV_16UC1 detector input: `words`, or the engine's output
  int stereo_disparities = 0;  ///< engine search range D for the scene (KITTI 128, ETH3D 32)
  cv::Mat ground_mask;         ///< CV_8UC1, 255 = ground-truth ground pixel (lower rows only)
  double plane_height_m = 0;   ///< camera height above the reference plane
  double plane_tilt_rad = 0;
  GroundLine reference;  ///< LS line d = a v + b over the ground-truth ground pixels
  int region_top = 0;    ///< lower rows: v >= region_top
  int ground_pixels = 0;
  double max_disparity_px = 0;
};

/// Loads "kitti" or "eth3d" from data_root(); nullopt when the files are absent (or, for
/// Source::kModel, when the model engine is not built). The reference line and ground pixels always
/// come from the ground truth; `input` from `source` (the model takes a few seconds on KITTI).
std::optional<RealScene> load_real_scene(const std::string& which, double region_top_fraction = 0.5,
                                         Source source = Source::kGroundTruth);

/// The reference line in the frame the detector worked in: for roll_rad != 0 the ground truth and
/// its ground pixels are rotated like the detector's input (rotate_disparity) and the line
/// refitted. mask receives the ground pixels in that frame.
GroundLine reference_in_frame(const RealScene& scene, double roll_rad, cv::Mat& mask);

}  // namespace glasses::ground::testing

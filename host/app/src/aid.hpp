// SPDX-License-Identifier: Apache-2.0
// The aid's per-frame path, shared by `glasses run` and `glasses sim evaluate` so that the
// evaluation measures exactly what runs: stereo engine (stereo frames) -> ground::GroundDetector ->
// feedback::Feedback. No allocation per frame after the first (except a spoken message's text).
#pragma once

#include <cstddef>
#include <memory>
#include <opencv2/core.hpp>
#include <ostream>
#include <string>

#include "glasses/calib/calibration.hpp"
#include "glasses/feedback/feedback.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/stereo/engine.hpp"
#include "run_config.hpp"

namespace glasses::app {

struct AidOptions {
  std::string engine = "fast";  ///< stereo engine for stereo frames
  int threads = 1;              ///< engine threads (>= 1)
  bool stereo = true;           ///< frames are stereo pairs (false: disparity words)
  /// The pairs are already rectified (simulator): the engine gets no rectification table.
  bool rectified = false;
};

/// What one frame gave; valid until the next process call.
struct AidStep {
  const cv::Mat* words = nullptr;  ///< CV_16UC1 disparity words the ground stage used
  const ground::GroundResult* ground = nullptr;
  feedback::Decision decision;
};

/// The ground stage's camera from a rectified calibration (mounting height and tilt included).
ground::CameraGeometry geometry_from(const calib::RectifiedGeometry& g);

class Aid {
 public:
  /// Throws glasses::Error (one line) on a bad configuration, calibration or engine.
  Aid(const RunConfig& config, const calib::StereoCalibration& calibration,
      const AidOptions& options);
  ~Aid();
  Aid(const Aid&) = delete;
  Aid& operator=(const Aid&) = delete;

  /// One stereo pair (CV_8UC1 of the calibration's size); requires a stereo Aid.
  const AidStep& process_stereo(const cv::Mat& left, const cv::Mat& right, double t_ms);
  /// One frame of disparity words (CV_16UC1); works for either kind of Aid.
  const AidStep& process_disparity(const cv::Mat& words, double t_ms);

  [[nodiscard]] const ground::ObstacleMap& map() const { return map_; }
  [[nodiscard]] const ground::GroundDetector& detector() const { return detector_; }
  [[nodiscard]] const feedback::Feedback& feedback() const { return feedback_; }
  [[nodiscard]] const RunConfig& config() const { return config_; }
  [[nodiscard]] const ground::CameraGeometry& geometry() const { return geometry_; }
  [[nodiscard]] cv::Size size() const { return {geometry_.width, geometry_.height}; }
  [[nodiscard]] bool has_engine() const { return engine_ != nullptr; }
  /// The annotated video frame of the last processed frame (seed 001, Figure 5): the left image
  /// (stereo) or the coloured disparity above the obstacle map, regions, motors and distance.
  void annotate(const cv::Mat& left, cv::Mat& out);

 private:
  RunConfig config_;
  ground::CameraGeometry geometry_;
  std::unique_ptr<stereo::Engine> engine_;
  ground::GroundDetector detector_;
  feedback::Feedback feedback_;
  ground::ObstacleMap map_;
  cv::Mat disparity_;
  cv::Mat picture_;
  AidStep step_;
};

/// Writes one JSON line of the per-frame log (docs/run.md, "Log") and flushes it.
void write_log_line(std::ostream& log, int frame, double t_ms, const AidStep& step,
                    double latency_ms, std::size_t dropped, const std::string& file);

}  // namespace glasses::app

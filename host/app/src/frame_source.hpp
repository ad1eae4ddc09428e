// SPDX-License-Identifier: Apache-2.0
// Where `glasses run` gets its frames: a folder of disparity PNGs, a folder of stereo pairs, live
// cameras (OpenCV videoio) or the simulator (a scenario file rendered frame by frame). Sources that
// need image files, videoio or the simulator are part of the app's development build.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "glasses/calib/calibration.hpp"

namespace glasses::app {

struct Frame {
  int index = 0;          ///< frame number from the source (0-based)
  double t_ms = 0;        ///< time stamp of the frame (recordings: index * 1000 / fps)
  double arrival_ms = 0;  ///< steady-clock time the frame entered the queue
  std::string name;       ///< file name or camera description, for messages
  cv::Mat disparity;      ///< CV_16UC1 pipeline words, or empty when left/right are given
  cv::Mat left, right;    ///< CV_8UC1 raw pair (stereo sources)
  std::string error;      ///< a frame that could not be read: one line, frame skipped
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Fills the next frame; false at the end. A frame that cannot be read is returned with `error`
  /// set (the loop logs it and counts it as dropped) so that one bad file does not stop the aid.
  virtual bool next(Frame& frame) = 0;
  /// Live sources (cameras) drop old frames when processing falls behind; recordings do not.
  [[nodiscard]] virtual bool live() const = 0;
  /// Whether frames carry a stereo pair (true) or disparity (false).
  [[nodiscard]] virtual bool stereo() const = 0;
  [[nodiscard]] virtual cv::Size size() const = 0;
  /// The rig's calibration when the source knows it (simulator), so that --calib is optional.
  [[nodiscard]] virtual std::optional<calib::StereoCalibration> calibration() const {
    return std::nullopt;
  }
  /// The source's own frame rate (simulator), else the configured one is used.
  [[nodiscard]] virtual std::optional<double> fps() const { return std::nullopt; }
  /// Whether the pairs are already rectified (the engine then needs no rectification table).
  [[nodiscard]] virtual bool rectified() const { return false; }
};

/// "disparity:DIR", "stereo:DIR" (DIR/left/*.png + DIR/right/*.png, matched by name),
/// "camera:L[,R]" (two UVC cameras, or one side-by-side stereo camera when only L is given; L and R
/// are device numbers or paths) or "sim:FILE" (a scenario file rendered by the simulator at its own
/// frame rate; `fps` is not used). Throws glasses::Error with one line on a bad spec, a missing or
/// empty folder, or a camera that cannot be opened.
std::unique_ptr<FrameSource> open_frame_source(const std::string& spec, double fps);

}  // namespace glasses::app

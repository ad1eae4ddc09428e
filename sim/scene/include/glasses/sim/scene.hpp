// SPDX-License-Identifier: Apache-2.0
// The simulator: a scenario (scenario file, docs/simulator.md) ray-cast into rectified stereo pairs
// of a virtual glasses rig as the wearer walks, with exact ground truth per frame.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "glasses/calib/calibration.hpp"
#include "glasses/ground/geometry.hpp"

namespace glasses::sim {

/// Per-pixel truth label (values written to DIR/labels/*.png).
enum class TruthLabel : std::uint8_t {
  kGround = 0,    ///< the walkable ground plane (within obstacle tolerance of it)
  kObstacle = 1,  ///< standing obstacle (box, pole, wall, pedestrian, curb up, ...)
  kHanging = 2,   ///< hanging obstacle (bottom above the ground)
  kDropOff = 3,   ///< below the ground plane (stairs down, curb down, hole)
  kFar = 4,       ///< nothing hit within the far limit (sky, far background)
};

/// One object of the scenario as seen in one frame.
struct ObjectTruth {
  int id = 0;             ///< index in the scenario's object list (0-based), stable over frames
  std::string name;       ///< scenario name of the object (or "<kind><id>")
  std::string kind;       ///< box, pole, wall, bar, pedestrian, curb, stairs, hole
  bool hanging = false;   ///< bottom above the ground (label kHanging)
  bool dropoff = false;   ///< below the ground (label kDropOff)
  double height_m = 0;    ///< standing: top above ground; hanging: bottom (clearance) above ground;
                          ///< drop-off: depth below ground
  double distance_m = 0;  ///< horizontal distance from the wearer to the object's nearest point
  int pixels = 0;         ///< visible pixels of the object in the whole image
  std::array<int, 3> region_pixels{};  ///< of those, hazard pixels inside each feedback region
  bool in_range =
      false;  ///< hazard pixels within the alarm range fill >= alarm_fraction of a region
};

/// Truth of one frame (one line of DIR/truth.jsonl).
struct FrameTruth {
  int frame = 0;
  double t_s = 0;
  double x_m = 0, z_m = 0, heading_deg = 0;  ///< wearer position on the ground and heading
  double roll_deg = 0, pitch_deg = 0;        ///< head roll and pitch added to the rig's tilt
  /// True ground line d = a v + b in the roll-compensated frame (the frame rotated by -roll about
  /// the principal point, as the ground stage does), d in pixels.
  double ground_a = 0, ground_b = 0;
  std::array<double, 3>
      region_hazard_fraction{};        ///< hazard pixels within alarm range / region pixels
  std::array<bool, 3> region_alarm{};  ///< fraction >= alarm_fraction
  /// Horizontal distance from the point on the ground below the left camera to the nearest hazard
  /// point (within the alarm range) of the centre region; none without such a point.
  std::optional<double> centre_distance_m;
  std::vector<ObjectTruth> objects;  ///< objects with at least one visible pixel
  double yaw_deg = 0;          ///< head yaw added to the heading (camera looks along heading + yaw)
  double camera_height_m = 0;  ///< left camera centre above the ground (rig height + head bob)
};

/// One rendered frame.
struct SimFrame {
  cv::Mat left, right;      ///< CV_8UC1 rectified pair with the imaging effects
  cv::Mat disparity_words;  ///< CV_16UC1 round(8 d), 0 where kFar (the pipeline's word format)
  cv::Mat disparity;        ///< CV_32FC1 exact disparity in pixels, 0 where kFar
  cv::Mat labels;           ///< CV_8UC1 TruthLabel
  cv::Mat object_ids;       ///< CV_16UC1 object id + 1, 0 for ground / far
  FrameTruth truth;
};

struct Scenario;  // parsed scenario file (scenario.hpp)

/// Reads and checks a scenario file (YAML). Throws glasses::Error with one line naming the file,
/// the key and what is wrong.
std::shared_ptr<const Scenario> load_scenario(const std::string& path);

class Renderer {
 public:
  explicit Renderer(std::shared_ptr<const Scenario> scenario);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  [[nodiscard]] int frame_count() const;  ///< duration * fps
  [[nodiscard]] double fps() const;
  [[nodiscard]] cv::Size size() const;
  [[nodiscard]] std::string name() const;  ///< scenario name
  [[nodiscard]] const Scenario& scenario() const;
  /// The rig as a rectified calibration (identity rectification, no distortion, mounting height and
  /// tilt): what `glasses run` uses for sim: sources.
  [[nodiscard]] calib::StereoCalibration calibration() const;
  [[nodiscard]] ground::CameraGeometry geometry() const;
  /// Renders frame `index` (0 <= index < frame_count()); deterministic for the scenario's seed
  /// (frames may be rendered in any order). No allocation after the first frame of a size.
  void render(int index, SimFrame& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace glasses::sim

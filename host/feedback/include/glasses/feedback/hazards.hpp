// SPDX-License-Identifier: Apache-2.0
// Hazards judged in metres and over time: connected components of the obstacle map's hazard
// pixels, each sized from the calibration, and a tracker that confirms a hazard only when it is
// seen in k of the last n frames at positions a walker can reach (docs/feedback.md, "Hazards").
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "glasses/feedback/config.hpp"
#include "glasses/ground/obstacle_map.hpp"

namespace glasses::feedback {

/// One connected component (8-connected, one class) of hazard pixels of one frame.
struct HazardBlob {
  bool dropoff = false;   ///< kDropOff pixels (else kObstacle)
  int pixels = 0;         ///< pixels of the component
  int depth_pixels = 0;   ///< of those, with a valid depth (0: placed on the ground plane)
  int u0 = 0, u1 = 0;     ///< columns, inclusive
  int v0 = 0, v1 = 0;     ///< rows, inclusive
  double depth_m = 0;     ///< mean depth Z along the optical axis
  double width_m = 0;     ///< lateral extent: columns spanned x depth / f
  double extent_m = 0;    ///< vertical extent in the image plane: rows spanned x depth / f
  double lateral_m = 0;   ///< centroid, to the right of the wearer
  double forward_m = 0;   ///< centroid, ahead of the wearer's feet along the ground
  double distance_m = 0;  ///< hypot(lateral_m, forward_m)
  std::array<int, 3> region_pixels{};  ///< pixels inside each feedback region
  bool plausible = false;              ///< passes the size rule (hazard_plausible)
};

/// The size rule: at least hazard_min_pixels pixels, hazard_min_width_m wide and
/// hazard_min_extent_m tall (in the image plane, at the component's depth).
[[nodiscard]] bool hazard_plausible(const FeedbackConfig& config, const HazardBlob& blob);

/// Finds the hazard components of a map (kObstacle, and kDropOff when dropoff_is_obstacle) inside
/// the bounding box of the three regions, and sizes them with map.camera. Needs a camera
/// (focal_px > 0) and, for components without depth, its height_m (else they are skipped).
/// Capacity is reserved on the first frame of a size; afterwards no allocation.
class HazardFinder {
 public:
  static constexpr int kMaxBlobs = 64;  ///< plausible components kept per frame (the nearest)

  /// Returns false (no blobs) when the map cannot be measured: no camera, or neither depth nor a
  /// camera height. Throws glasses::Error like
  /// count_regions on maps of the wrong types.
  bool find(const FeedbackConfig& config, const ground::ObstacleMap& map);
  /// The plausible components of the last find(), at most kMaxBlobs, in no particular order.
  [[nodiscard]] const std::vector<HazardBlob>& blobs() const { return blobs_; }
  /// Components found (plausible or not) in the last find(), for diagnostics and tests.
  [[nodiscard]] int components() const { return components_; }

 private:
  struct Run {
    int v, u0, u1;  // row, columns inclusive
    std::uint8_t cls;
    int parent;
    int depth_pixels;
    float sum_z, sum_u_z, sum_v_z;  // sums over depth pixels of Z, u Z, v Z
  };
  struct Sum {
    int root = -1;
    HazardBlob blob;
    double sum_z = 0, sum_u_z = 0, sum_v_z = 0;
  };
  int find_root(int r);
  void reserve_for(int cols, int rows);

  std::vector<Run> runs_;
  std::vector<int> sum_of_root_;  ///< per run: index into sums_, -1 when none yet
  std::vector<Sum> sums_;
  std::vector<HazardBlob> blobs_;
  int components_ = 0;
  int reserved_cols_ = 0, reserved_rows_ = 0;
};

/// Tracks hazard components over frames by their position on the ground (no odometry): a component
/// continues a track of its class when its centroid lies within the gate
///   hazard_max_speed_mps x dt + Z^2 hazard_disparity_error_px / (f B)
/// of the track's last position (dt since the track was last seen, Z the larger depth; the second
/// term is the depth error of a disparity off by that many pixels). A track is confirmed while it
/// was seen in at least hazard_confirm_hits of the last hazard_confirm_frames frames. Fixed
/// capacity, no allocation.
class HazardTracker {
 public:
  static constexpr int kCapacity = 32;

  struct Track {
    bool active = false;
    bool dropoff = false;
    bool seen_now = false;      ///< matched in the last update
    std::uint32_t history = 0;  ///< bit 0: the last frame, bit k: k frames before
    double last_seen_ms = 0;
    double lateral_m = 0, forward_m = 0, depth_m = 0, distance_m = 0, width_m = 0;
    std::array<int, 3> region_pixels{};  ///< of the last matched component
    int id = 0;                          ///< unique while the tracker lives
  };

  explicit HazardTracker(const FeedbackConfig& config);
  /// One frame: the plausible components of HazardFinder, the frame time and the map's camera.
  void update(const std::vector<HazardBlob>& blobs, double t_ms,
              const ground::CameraGeometry& camera);
  void reset();
  [[nodiscard]] bool confirmed(const Track& t) const;
  /// Whether a confirmed track lies in region i: at least hazard_min_pixels pixels of its last
  /// component inside the region.
  [[nodiscard]] std::array<bool, 3> region_alarms() const;
  [[nodiscard]] const std::array<Track, kCapacity>& tracks() const { return tracks_; }

 private:
  [[nodiscard]] double gate_m(const Track& t, const HazardBlob& b, double dt_s,
                              const ground::CameraGeometry& camera) const;

  int confirm_hits_, confirm_frames_, min_pixels_;
  double max_speed_mps_, disparity_error_px_;
  std::array<Track, kCapacity> tracks_{};
  std::array<bool, HazardFinder::kMaxBlobs> taken_{};
  int next_id_ = 1;
};

}  // namespace glasses::feedback

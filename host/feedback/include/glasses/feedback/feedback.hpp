// SPDX-License-Identifier: Apache-2.0
// The feedback stage: obstacle map -> three motor states, centre distance and spoken message.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "glasses/feedback/config.hpp"
#include "glasses/feedback/hazards.hpp"
#include "glasses/feedback/speech_policy.hpp"
#include "glasses/ground/obstacle_map.hpp"

namespace glasses::feedback {

/// Hazard pixel counts of one region in one frame.
struct RegionCounts {
  int analysed = 0;  ///< pixels with a label other than kOutside
  /// kObstacle, + kDropOff when configured, except the kDropOff pixels of a band that cannot see
  /// its ground (band_visibility: a drop-off is a surface below a ground that is not seen there;
  /// docs/feedback.md, "Cannot see").
  int hazard = 0;
  int unknown = 0;  ///< kUnknown: the ground stage cannot tell ground from obstacle there
  int dropoff = 0;  ///< kDropOff pixels, counted as hazards or not
  /// The near band (FeedbackConfig::alarm_reference_top): the analysed, hazard, kUnknown and
  /// kDropOff pixels of the region's rows at or below that row (all of them for a region entirely
  /// above it). The rest of the region is the far band.
  int reference = 0;
  int reference_hazard = 0;
  int reference_unknown = 0;
  int reference_dropoff = 0;
  [[nodiscard]] int far_analysed() const { return analysed - reference; }
  [[nodiscard]] int far_hazard() const { return hazard - reference_hazard; }
  [[nodiscard]] int far_unknown() const { return unknown - reference_unknown; }
  /// kUnknown share of the near band (whether the ground near the wearer can be seen; the far
  /// band's weak texture far away does not hide it); of the whole region without a near band.
  [[nodiscard]] double unknown_fraction() const {
    if (reference > 0) return double(reference_unknown) / reference;
    return analysed > 0 ? double(unknown) / analysed : 0.0;
  }
  /// Whether the region cannot see its ground: it has analysed pixels and unknown_fraction() is
  /// at least `share` (FeedbackConfig::unknown_fraction).
  [[nodiscard]] bool cannot_see(double share) const {
    return analysed > 0 && unknown_fraction() >= share;
  }
  /// kUnknown share of the far band (0 without far band).
  [[nodiscard]] double far_unknown_fraction() const {
    return far_analysed() > 0 ? double(far_unknown()) / far_analysed() : 0.0;
  }
  /// The near band's hazard fraction.
  [[nodiscard]] double fraction() const {
    return reference > 0 ? double(reference_hazard) / reference : 0.0;
  }
  /// The far band's hazard fraction (0 without far band).
  [[nodiscard]] double far_fraction() const {
    return far_analysed() > 0 ? double(far_hazard()) / far_analysed() : 0.0;
  }
};

/// Whether each band of a region sees its ground: the near band where the region does not
/// cannot_see(unknown_fraction) (the cue's test), the far band where its own kUnknown share is
/// below unknown_fraction (a band without analysed pixels sees).
struct BandVisibility {
  bool near = true;
  bool far = true;
};
[[nodiscard]] BandVisibility band_visibility(const RegionCounts& c, double unknown_fraction);

/// Counts hazard pixels of the three regions; no allocation.
/// Throws glasses::Error when the map's labels are not CV_8UC1 or depth_m is neither empty nor
/// CV_32FC1 of the same size.
void count_regions(const FeedbackConfig& config, const ground::ObstacleMap& map,
                   std::array<RegionCounts, 3>& out);

/// Horizontal distances, in metres along the ground from the point below the camera (the wearer's
/// feet), of the centre region's hazard pixels with depth: pixel (u, v) at depth Z is the point
/// X = (u - cx) Z / f, Y = (v - cy) Z / f of map.camera, at hypot(X, Z cos(tilt) - Y sin(tilt)).
/// A drop-off pixel counts at the depth where its ray crosses the ground plane (map.camera.height_m
/// below the camera; the edge for the nearest of them), when that is nearer than its own depth
/// (the lower surface beyond the edge).
/// `band` limits the rows to the centre region's near band (its rows below
/// `alarm_reference_top`), its far band (the rows above) or neither (the whole region); drop-off
/// pixels count only in the bands that `seen` says see their ground (count_regions' rule).
/// Clears `out` first; with the centre region's pixel count reserved it does not allocate.
/// Returns false (out empty) when the map has no depth or no camera (map.camera.focal_px <= 0).
enum class CentreBand { kWhole, kNear, kFar };
bool centre_hazard_distances(const FeedbackConfig& config, const ground::ObstacleMap& map,
                             std::vector<float>& out, CentreBand band = CentreBand::kWhole,
                             BandVisibility seen = {});

/// The q-quantile (0 <= q <= 1) of `values` by nearest rank below: the element of rank
/// floor(q (n - 1)) in ascending order. Reorders `values`; NaN when it is empty. No allocation.
double low_quantile(std::vector<float>& values, double q);

/// Median of the distances of the last `frames` frames (frames without a distance count as
/// frames: a value older than `frames` frames is dropped). Fixed capacity, no allocation.
class DistanceFilter {
 public:
  static constexpr int kMaxFrames = 15;
  /// frames in 1..kMaxFrames (FeedbackConfig::validate checks it).
  explicit DistanceFilter(int frames);
  /// One frame: its distance if it has one. Returns the filtered distance when this frame has one.
  std::optional<double> update(std::optional<double> distance_m);
  void reset();

 private:
  int frames_;
  long frame_ = 0;
  int count_ = 0;  ///< valid entries of value_ / when_ (the last count_ pushed)
  int next_ = 0;
  std::array<double, kMaxFrames> value_{};
  std::array<long, kMaxFrames> when_{};
};

/// On after on_frames consecutive true inputs, off after off_frames consecutive false inputs.
class Persistence {
 public:
  Persistence(int on_frames, int off_frames) : on_frames_(on_frames), off_frames_(off_frames) {}
  bool update(bool alarm) { return update(alarm, on_frames_); }
  /// The same with this frame's on-delay (a region that cannot see its ground needs a longer one).
  bool update(bool alarm, int on_frames);
  [[nodiscard]] bool state() const { return state_; }
  void reset() { state_ = false, run_ = 0; }

 private:
  int on_frames_;
  int off_frames_;
  bool state_ = false;
  int run_ = 0;  ///< consecutive frames disagreeing with state_
};

/// What Decision::speech says.
enum class SpeechKind : std::uint8_t { kNone, kDistance, kCannotSee };

struct Decision {
  std::array<bool, 3> motors{};  ///< left, centre, right after persistence
  /// This frame's alarm before persistence: a confirmed hazard (HazardTracker) lies in the region;
  /// for a map without camera, its hazard fraction > alarm_fraction.
  std::array<bool, 3> raw_alarm{};
  std::array<double, 3> fraction{};      ///< hazard fraction of each region's near band
  std::array<double, 3> far_fraction{};  ///< and of its far band (0 without one)
  /// Logged and spoken centre distance: horizontal distance from the wearer's feet to the nearest
  /// hazard of the centre region (center_distance_frame_m filtered over the episode's frames).
  std::optional<double> center_distance_m;
  /// This frame's distance: the distance_percentile quantile of centre_hazard_distances.
  std::optional<double> center_distance_frame_m;
  std::optional<std::string> speech;  ///< message to speak now, if any
  SpeechKind speech_kind = SpeechKind::kNone;
  /// The cannot-see cue (CannotSeeCue): regions whose ground cannot be seen, after their own
  /// persistence, without the regions whose motor is on (a confirmed obstacle wins:
  /// docs/feedback.md, "Cannot see"). Never a motor alarm: the haptic pattern is the double tick.
  std::array<bool, 3> cannot_see{};
  std::array<double, 3> unknown_fraction{};  ///< kUnknown share of each region's analysed pixels
  /// motors as protocol bits: bit0 left, bit1 centre, bit2 right.
  [[nodiscard]] std::uint8_t motor_bits() const {
    return static_cast<std::uint8_t>((motors[0] ? 1 : 0) | (motors[1] ? 2 : 0) |
                                     (motors[2] ? 4 : 0));
  }
  /// cannot_see as bits (bit0 left, bit1 centre, bit2 right).
  [[nodiscard]] std::uint8_t cannot_see_bits() const {
    return static_cast<std::uint8_t>((cannot_see[0] ? 1 : 0) | (cannot_see[1] ? 2 : 0) |
                                     (cannot_see[2] ? 4 : 0));
  }
  [[nodiscard]] bool any_cannot_see() const { return cannot_see_bits() != 0; }
};

/// The "cannot see" decision (docs/feedback.md, "Cannot see"): per region, unknown share >=
/// unknown_fraction -> a state with its own persistence (cannot_see_on_frames / off_frames); the
/// cue of a region is that state while its motor is off; and "Ground not visible" once per cue.
class CannotSeeCue {
 public:
  explicit CannotSeeCue(const FeedbackConfig& config);
  /// One frame, after the motors and the distance message were decided: fills d.unknown_fraction
  /// and d.cannot_see, and puts the phrase in d.speech when it is due and d has no message.
  void update(const std::array<RegionCounts, 3>& counts, double t_ms, Decision& d);
  void reset();

 private:
  double unknown_fraction_;
  double rearm_ms_;
  std::string phrase_;
  std::array<Persistence, 3> state_;
  bool pending_ = false;     ///< the phrase is owed (the cue started, not spoken yet)
  bool was_on_ = false;      ///< the cue was on (any region) in the last frame
  bool ever_on_ = false;     ///< the cue was on at some point since the start or reset
  double last_on_ms_ = 0.0;  ///< time of the last frame with the cue on
};

class Feedback {
 public:
  /// Throws glasses::Error with validate()'s message when the config is not usable.
  explicit Feedback(const FeedbackConfig& config);

  /// One frame. No allocation unless a message is produced (or the map's size grows).
  Decision update(const ground::ObstacleMap& map, double t_ms);
  void reset();
  [[nodiscard]] const FeedbackConfig& config() const { return config_; }
  [[nodiscard]] const std::array<RegionCounts, 3>& counts() const { return counts_; }
  /// The hazard components of the last frame and their tracks (for overlays and logs).
  [[nodiscard]] const HazardFinder& hazard_finder() const { return hazard_finder_; }
  [[nodiscard]] const HazardTracker& hazard_tracker() const { return hazard_tracker_; }

 private:
  FeedbackConfig config_;
  std::array<Persistence, 3> persistence_;
  SpeechPolicy speech_;
  std::array<RegionCounts, 3> counts_{};
  std::vector<float> distances_;  ///< centre_hazard_distances of the frame
  DistanceFilter distance_filter_;
  HazardFinder hazard_finder_;
  HazardTracker hazard_tracker_;
  CannotSeeCue cannot_see_;
};

}  // namespace glasses::feedback

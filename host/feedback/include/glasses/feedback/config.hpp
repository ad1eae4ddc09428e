// SPDX-License-Identifier: Apache-2.0
// Every threshold, region and phrase of the feedback stage (docs/feedback.md).
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace glasses::feedback {

/// A rectangle in fractions of the image: columns [x0 * W, x1 * W), rows [y0 * H, y1 * H), with
/// the products rounded down, so that regions sharing an edge share no pixel and leave no gap.
struct Region {
  double x0 = 0.0;
  double y0 = 0.0;
  double x1 = 1.0;
  double y1 = 1.0;
};

enum RegionIndex : int { kLeft = 0, kCentre = 1, kRight = 2 };

struct FeedbackConfig {
  /// Left, centre, right: by default side by side over the lower half of the image (the ground
  /// stage's map; with its far region on, ground.map_top_fraction 0, set y0 to 0: docs/ground.md,
  /// "Far region").
  std::array<Region, 3> regions{
      {{0.0, 0.5, 1.0 / 3.0, 1.0}, {1.0 / 3.0, 0.5, 2.0 / 3.0, 1.0}, {2.0 / 3.0, 0.5, 1.0, 1.0}}};
  /// How a region alarms (docs/feedback.md, "Hazards"): "fraction": hazard pixels / analysed
  /// pixels (labels other than kOutside) > alarm_fraction; "metric": a confirmed hazard of the
  /// sizes and persistence below lies in it; "both": the two together. Maps without a camera
  /// (ObstacleMap::camera.focal_px 0, e.g. made by hand) cannot be measured in metres and always
  /// use the fraction.
  std::string hazard_rule = "fraction";
  double alarm_fraction = 0.05;
  /// The fraction rule per distance band (docs/feedback.md, "Regions"): a region's rows >= this x
  /// height (keep it at ground.region_top_fraction: the ground search region, the near band) are
  /// judged against alarm_fraction of their own analysed pixels, its rows above it (the far band,
  /// the ground stage's far region) against alarm_fraction_far of theirs; the region alarms when
  /// either band does. Regions with y0 >= it (the default lower half): one band, unchanged.
  double alarm_reference_top = 0.5;
  double alarm_fraction_far = 0.05;  // [0, 1)
  /// Whether kDropOff pixels (stairs down, curb, hole) count as hazard pixels like kObstacle.
  bool dropoff_is_obstacle = true;
  /// Hazards (hazards.hpp): a connected component of hazard pixels is a hazard when it has at
  /// least hazard_min_pixels pixels and is at least hazard_min_width_m wide and
  /// hazard_min_extent_m tall at its depth (a 5 cm pole passes, a speckle does not)...
  int hazard_min_pixels = 6;          // 1..10000
  double hazard_min_width_m = 0.04;   // [0, 2]
  double hazard_min_extent_m = 0.04;  // [0, 2]
  /// ... and it is confirmed while seen in hazard_confirm_hits of the last hazard_confirm_frames
  /// frames within the gate hazard_max_speed_mps x dt + Z^2 hazard_disparity_error_px / (f B).
  int hazard_confirm_hits = 3;             // 1..hazard_confirm_frames
  int hazard_confirm_frames = 5;           // 1..31
  double hazard_max_speed_mps = 2.5;       // (0, 50]
  double hazard_disparity_error_px = 1.0;  // [0, 10]
  /// Persistence: a motor turns on after on_frames consecutive alarm frames and off after
  /// off_frames consecutive clear frames (1 and 1 = no persistence). With hazard_rule "metric"
  /// the hazard confirmation is the on-delay and on_frames 1 is the matching setting.
  int on_frames = 2;
  int off_frames = 4;
  /// "Cannot see" (docs/feedback.md, "Cannot see"): a region whose kUnknown pixels are at least
  /// this share of its analysed pixels cannot see its ground this frame; the cue turns on after
  /// cannot_see_on_frames such frames in a row and off after cannot_see_off_frames frames without.
  /// A distance band with this share of kUnknown pixels has no drop-off hazards.
  double unknown_fraction = 0.5;  // (0, 1]
  int cannot_see_on_frames = 3;   // 1..100
  int cannot_see_off_frames = 5;  // 1..100
  /// A motor whose region cannot see its ground this frame (the unknown share above) turns on only
  /// after max(on_frames, this) alarm frames in a row: where the ground is unseen, the hazard
  /// pixels are mostly the trusted islands of a plain floor, whose alarms last a frame or two.
  int cannot_see_alarm_on_frames = 3;  // 1..100
  /// The centre distance needs at least this many centre hazard pixels with valid depth.
  int distance_min_pixels = 20;
  /// The centre distance of a frame: this quantile of the horizontal distances (from the wearer's
  /// feet, along the ground) of the centre region's hazard pixels (docs/feedback.md, "Centre
  /// distance"). Low enough to be the nearest surface, high enough that stray pixels do not move
  /// it.
  double distance_percentile = 0.05;  // (0, 0.5]
  /// The logged and spoken distance: the median of the frame distances of the last this many
  /// frames of the centre-alarm episode (1 = unfiltered).
  int distance_filter_frames = 3;  // 1..15

  // Speech.
  std::string phrase = "Obstacle, {} metres";     ///< "{}" = the rounded distance
  std::string phrase_one = "Obstacle, {} metre";  ///< used when the spoken value is exactly 1
  std::string voice = "en";                       ///< espeak-ng voice name (language)
  /// The live-source cues of `glasses run` (SourceWatch): spoken once at start until the first
  /// frame, when frames stop (again every 30 s), and when they resume.
  std::string waiting_phrase = "Waiting for camera";
  std::string camera_lost_phrase = "Camera lost";
  std::string camera_back_phrase = "Camera back";
  /// Spoken once when the cannot-see cue starts (in any region), never in a frame that speaks a
  /// distance (it waits for the next frame), and again only at a start after the cue was off in
  /// every region for cannot_see_rearm_ms.
  std::string cannot_see_phrase = "Ground not visible";
  double cannot_see_rearm_ms = 10000.0;  // 100..600000
  /// Spoken once at start when the glasses run on the packaged nominal calibration.
  std::string nominal_calibration_phrase = "Glasses not calibrated, using nominal values";
  double speech_resolution_m = 1.0;  ///< spoken distance rounded to a multiple of this (half up)
  double speech_change_m = 1.0;      ///< speak again when the distance moved by at least this
  /// An alarm that restarts after this long without a centre alarm is a new obstacle: spoken at
  /// once, whatever the distance.
  double speech_rearm_ms = 1500.0;  // 100..600000

  /// Empty when usable, else a one-line message naming the bad key and its range.
  [[nodiscard]] std::string validate() const;

  /// Sets one key from text (keys listed by keys()); returns an empty string or a one-line
  /// message naming the key. Region values are "x0,y0,x1,y1"; booleans true/false/1/0.
  std::string set(std::string_view key, std::string_view value);
  /// All keys understood by set(), for help texts.
  static const std::array<std::string_view, 37>& keys();
};

}  // namespace glasses::feedback

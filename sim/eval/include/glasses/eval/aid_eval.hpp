// SPDX-License-Identifier: Apache-2.0
// End-to-end scoring of the aid on simulated scenarios (docs/simulator.md, "Evaluation"): what the
// aid did in each frame (obstacle map, motors, speech, disparity) against the renderer's exact
// truth (labels, object ids, FrameTruth). ScenarioEvaluator::add is allocation-free after the first
// frames (its per-frame records are reserved for the scenario's frame count).
#pragma once

#include <array>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "glasses/feedback/feedback.hpp"
#include "glasses/feedback/speech_policy.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/sim/scene.hpp"

namespace glasses::eval {

/// hits of total; value() is NaN when total is 0.
struct Rate {
  long hits = 0;
  long total = 0;
  [[nodiscard]] double value() const;
  void add(bool hit) { hits += hit ? 1 : 0, ++total; }
  Rate& operator+=(const Rate& o) { return hits += o.hits, total += o.total, *this; }
};

struct Confusion {
  long tp = 0, fp = 0, fn = 0, tn = 0;
  [[nodiscard]] double precision() const;  ///< NaN without positive predictions
  [[nodiscard]] double recall() const;     ///< NaN without positive truth
  Confusion& operator+=(const Confusion& o);
};

/// Bins of the detection tables. Standing obstacles by height (top above ground) and distance;
/// hanging obstacles by clearance (bottom above ground); drop-offs by depth. Lower edges inclusive.
inline constexpr std::array<double, 5> kHeightEdges{0.05, 0.10, 0.20, 0.30, 0.50};
inline constexpr std::array<double, 4> kDistanceEdges{1.0, 2.0, 3.0, 5.0};
inline constexpr std::array<double, 4> kClearanceEdges{1.0, 1.5, 1.8, 2.1};
inline constexpr std::array<double, 2> kDepthEdges{0.10, 0.20};
inline constexpr std::size_t kHeightBins = kHeightEdges.size() + 1;  ///< [0] below the first edge
inline constexpr std::size_t kDistanceBins = kDistanceEdges.size() + 1;
inline constexpr std::size_t kClearanceBins = kClearanceEdges.size() + 1;
inline constexpr std::size_t kDepthBins = kDepthEdges.size() + 1;

/// The first warning of one object: from its first in-range frame to the first frame its region's
/// motor is on (a region holding its hazard pixels).
struct Warning {
  std::string scenario, object, kind;
  bool hanging = false, dropoff = false;
  double height_m = 0;
  double entry_t_s = 0, entry_distance_m = 0;  ///< first in-range frame
  bool signalled = false;
  double warning_s = 0;          ///< signal time - entry time
  double warning_m = 0;          ///< entry distance - signal distance (walked while waiting)
  double signal_distance_m = 0;  ///< distance when the motor turned on
  double closest_m = 0;          ///< nearest distance seen while visible
  /// The rig's visibility distance for it (visibility_distance): the farthest horizontal distance
  /// at which its reference point is inside the analysed rows and the disparity range.
  double visibility_m = 0;
  double visibility_rows_m = 0;       ///< the analysed rows' limit alone
  double visibility_disparity_m = 0;  ///< the disparity range's limit alone
};

/// The farthest horizontal distance at which a point `point_height_m` above the ground (negative:
/// below) straight ahead of the rig is seen in the analysed rows (top_row .. height - 1) and in the
/// disparity range (disparity >= 1/8 px, the smallest word). Nominal geometry: camera height,
/// tilt, focal length, principal point; the head's bob, pitch and yaw are left out.
struct Visibility {
  double distance_m = 0;   ///< min(rows_m, disparity_m); 0: never
  double rows_m = 0;       ///< the point is below the top analysed row's ray up to here
  double disparity_m = 0;  ///< the point's disparity is >= 1/8 px up to here
};
Visibility visibility_distance(const ground::CameraGeometry& geometry, int top_row,
                               double point_height_m);

/// The point of an object that visibility_distance is taken for: a standing object lower than the
/// camera: its top (the whole hazard part is inside the analysed rows); one as high as the camera
/// or higher (pole, wall, pedestrian), whose top is never in the lower rows: the lowest hazard
/// point (obstacle tolerance); a hanging object: its bottom; a drop-off: its edge (0).
double visibility_point_height(bool hanging, bool dropoff, double height_m, double camera_height_m,
                               double obstacle_tolerance_m);

struct SpeechSample {
  double t_s = 0;
  double measured_m = 0;          ///< the aid's centre distance that was spoken
  double spoken_m = 0;            ///< the value in the message
  std::optional<double> truth_m;  ///< FrameTruth::centre_distance_m (horizontal, from the feet)
  /// spoken_m within half the speech resolution of truth_m (or the smallest step spoken for a
  /// truth below it): the message tells the truth at its rounding.
  bool within_rounding = false;
  bool repeat = false;        ///< not the first message of its centre-alarm episode
  bool noise_repeat = false;  ///< repeat whose true distance moved < half the change step
};

/// Everything measured on one or more scenarios; operator+= merges (targets use the merged set).
struct EvalCounts {
  long frames = 0;
  double seconds = 0;
  std::array<Confusion, 3> regions{};  ///< motor state vs FrameTruth::region_alarm, per frame
  std::array<std::array<Rate, kDistanceBins>, kHeightBins> standing{};
  std::array<Rate, kClearanceBins> hanging{};
  std::array<Rate, kDepthBins> dropoff{};
  Rate standing_020_1to3;      ///< standing >= 0.20 m at 1-3 m (target)
  Rate standing_010_1to3;      ///< standing 0.10-0.20 m at 1-3 m (target)
  Rate hanging_150;            ///< hanging with clearance <= 1.50 m (target)
  Rate pole_1to3;              ///< poles (kind "pole") at 1-3 m
  long turn_ons = 0;           ///< motor off -> on events
  long false_alarms = 0;       ///< turn-ons without truth alarm in their region within +-0.5 s
  long false_alarms_free = 0;  ///< of those, in obstacle-free stretches
  double free_seconds = 0;     ///< time without truth alarm in any region within +-0.5 s
  /// What a wearer feels in the obstacle-free stretches (free_frames of them): frames with each
  /// region's motor on, with any and with all three on, and false turn-ons per region.
  long free_frames = 0;
  std::array<long, 3> free_motor_frames{};
  long free_any_motor_frames = 0;
  long free_all_motor_frames = 0;
  std::array<long, 3> false_alarms_free_region{};
  /// "Cannot see": the time under the cannot-see cue (Decision::cannot_see, docs/feedback.md),
  /// per region and in any region, over all frames and the obstacle-free ones. Motor-on time is
  /// counted apart (a region under the cue has its motor off).
  std::array<long, 3> cannot_see_region_frames{};
  long cannot_see_frames = 0;  ///< the cue in any region
  std::array<long, 3> cannot_see_free_region_frames{};
  long cannot_see_free_frames = 0;
  long cannot_see_messages = 0;  ///< "Ground not visible" spoken (SpeechKind::kCannotSee)
  /// Frames with all three motors on while the truth does not alarm in all three regions.
  long all_three_without_cause_frames = 0;
  long ground_previous_frames = 0;  ///< frames that reused the last fitted line
  /// Walks where the ground cannot be seen (EvalOptions::ground_not_visible): their frames, the
  /// frames under the cue (any region; per region), and all_three_without_cause_frames of them.
  long unseen_walks = 0;
  long unseen_frames = 0;
  long unseen_cue_frames = 0;
  std::array<long, 3> unseen_cue_region_frames{};
  long unseen_all_three_frames = 0;
  /// The same on the free walks only (scenarios without any truth alarm: the targets).
  long free_walk_frames = 0;
  std::array<long, 3> free_walk_motor_frames{};
  long free_walk_cannot_see_frames = 0;
  /// Obstacle-free walks: scenarios without a truth alarm in any frame (the false-alarm target).
  long false_alarms_free_walk = 0;
  double free_walk_seconds = 0;
  std::vector<Warning> warnings;
  std::vector<double> ground_error_px;  ///< per frame with a fitted or reused line
  long ground_nominal_frames = 0;       ///< frames that used the nominal line (not scored)
  std::vector<SpeechSample> speech;
  /// Logged centre distance (Decision::center_distance_m) against FrameTruth::centre_distance_m:
  /// |logged - truth| per frame with the centre motor on and both known; frames with the centre
  /// motor on and a logged distance but no true one are counted apart.
  std::vector<double> distance_error_m;
  long distance_without_truth = 0;
  long disparity_truth = 0, disparity_valid = 0, disparity_bad1 = 0;  ///< over GT-valid pixels

  EvalCounts& operator+=(const EvalCounts& o);
};

struct ScenarioResult {
  std::string name;
  EvalCounts counts;
  double render_s = 0;  ///< wall time of the renderer (producer thread)
  double aid_s = 0;     ///< wall time of the aid (engine, ground, feedback)
  double wall_s = 0;    ///< wall time of the whole scenario
};

/// Knobs of the object-level detection criterion (docs/simulator.md, "Evaluation").
struct EvalOptions {
  /// The truth's alarm range (TruthSpec::alarm_range_m): an object whose nearest point is this near
  /// and whose visible hazard surface in the regions meets the host's size rule (hazard.min_pixels,
  /// hazard.min_width_m, hazard.min_extent_m) is in range (docs/simulator.md, "Evaluation").
  double alarm_range_m = 3.0;
  double false_alarm_window_s = 0.5;  ///< +- window of the false-alarm and free-stretch tests
  double signal_before_m = 1.0;       ///< warning target: motor on before the object is this near
  /// The host's obstacle tolerance (GroundConfig::obstacle): the lowest hazard point of objects
  /// taller than the camera (visibility_point_height).
  double obstacle_tolerance_m = 0.10;
  /// The walk is one where the ground cannot be seen (ground_not_visible(scenario)): its counts
  /// go into the "ground not visible" target as well.
  bool ground_not_visible = false;
};

/// Whether a scenario's ground cannot be seen by the stereo: a plain (texture-less) floor, or a
/// texture at contrast <= 0.3 under sensor noise >= 5 grey levels (issue 13's "cannot see" walks;
/// the sweep's SweepPoint::unseeable uses the same rule).
bool ground_not_visible(const sim::Scenario& scenario);

/// The visible hazard surface of one object in the feedback regions (truth labels obstacle,
/// hanging, drop-off; roll-compensated frame as the renderer's region truth): pixels, spans and
/// depth, sized like the host's feedback::HazardBlob.
struct ObjectExtent {
  int pixels = 0, depth_pixels = 0;
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;
  double sum_z = 0;
};

class ScenarioEvaluator {
 public:
  ScenarioEvaluator(std::string name, const ground::CameraGeometry& geometry, double fps,
                    int frame_count, const feedback::FeedbackConfig& feedback, int disparities,
                    const EvalOptions& options = {});

  /// One frame: the renderer's frame and truth, the disparity words the ground stage used, the
  /// ground result and obstacle map, the feedback decision and its region counts.
  void add(const sim::SimFrame& frame, const cv::Mat& words, const ground::GroundResult& ground,
           const ground::ObstacleMap& map, int region_top, const feedback::Decision& decision,
           const std::array<feedback::RegionCounts, 3>& counts);

  /// Closes the scenario (false alarms need the frames after each turn-on).
  [[nodiscard]] EvalCounts finish();

 private:
  struct Track {
    bool seen = false;
    Warning warning;
  };
  void count_object_overlap(const sim::SimFrame& frame, const ground::ObstacleMap& map);
  void score_disparity(const sim::SimFrame& frame, const cv::Mat& words);

  std::string name_;
  double cx_, cy_;  ///< principal point: the centre of the ground stage's roll compensation
  ground::CameraGeometry geometry_;
  double fps_;
  feedback::FeedbackConfig feedback_;
  feedback::SpeechPolicy speech_policy_;
  int disparities_;
  EvalOptions options_;
  EvalCounts counts_;
  std::vector<std::uint8_t> truth_bits_, motor_bits_;  ///< per frame, bit i = region i
  std::vector<std::uint8_t> cannot_see_;               ///< per frame, bit i = region i's cue
  std::vector<Track> tracks_;                          ///< by object id
  std::vector<std::array<int, 3>> overlap_;  ///< host hazard pixels on object id, per region
  std::vector<ObjectExtent> extents_;        ///< visible hazard surface per object id (truth)
  std::vector<std::uint8_t> in_range_;       ///< per FrameTruth::objects entry: in range
  std::optional<double> last_message_truth_;
  bool have_message_ = false;
  double centre_off_since_s_ = -1;
};

/// The targets of the evaluation (issue "sim evaluate"), measured on merged counts.
struct TargetResult {
  std::string name;      ///< what is measured
  std::string goal;      ///< e.g. ">= 99 %"
  double value = 0;      ///< measured (NaN: no data)
  std::string measured;  ///< value as printed
  bool has_data = false;
  bool pass = false;
};

/// seconds_per_1200 <= 0: the speed target is left out.
std::vector<TargetResult> evaluate_targets(const EvalCounts& all, double seconds_per_1200);

/// The summary table: one block per scenario and the merged one, then the targets.
void print_summary(std::FILE* out, const std::vector<ScenarioResult>& scenarios,
                   const EvalCounts& all, const std::vector<TargetResult>& targets);

/// The same as JSON text (the file --json writes).
std::string summary_json(const std::vector<ScenarioResult>& scenarios, const EvalCounts& all,
                         const std::vector<TargetResult>& targets, const std::string& engine);

}  // namespace glasses::eval

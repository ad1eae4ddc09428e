// SPDX-License-Identifier: Apache-2.0
#include "glasses/feedback/feedback.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "glasses/stereo/error.hpp"
#include "map_access.hpp"

namespace glasses::feedback {
namespace {

using detail::scale;

}  // namespace

// The near band of a region (docs/feedback.md, "Regions"): from the reference row, or from the
// region's top when that is lower, to the region's bottom; a region entirely above the reference
// row is its own near band. The rows above it are the far band.
int near_band_top(const FeedbackConfig& config, int y0, int y1, int rows) {
  const int reference_row = scale(config.alarm_reference_top, rows);
  return reference_row < y1 ? std::max(y0, reference_row) : y0;
}

BandVisibility band_visibility(const RegionCounts& c, double unknown_fraction) {
  BandVisibility v;
  v.near = !c.cannot_see(unknown_fraction);
  v.far = !(c.far_analysed() > 0 && c.far_unknown_fraction() >= unknown_fraction);
  return v;
}

void count_regions(const FeedbackConfig& config, const ground::ObstacleMap& map,
                   std::array<RegionCounts, 3>& out) {
  detail::check_map(map);
  const cv::Mat& labels = map.labels;
  const auto obstacle = static_cast<std::uint8_t>(ground::Label::kObstacle);
  const auto dropoff = static_cast<std::uint8_t>(ground::Label::kDropOff);
  const auto outside = static_cast<std::uint8_t>(ground::Label::kOutside);
  const auto unknown = static_cast<std::uint8_t>(ground::Label::kUnknown);
  for (std::size_t i = 0; i < 3; ++i) {
    const Region& r = config.regions[i];
    const int x0 = scale(r.x0, labels.cols), x1 = scale(r.x1, labels.cols);
    const int y0 = scale(r.y0, labels.rows), y1 = scale(r.y1, labels.rows);
    const int reference_top = near_band_top(config, y0, y1, labels.rows);
    RegionCounts c;
    int obstacles = 0, reference_obstacles = 0;
    for (int y = y0; y < y1; ++y) {
      const std::uint8_t* l = labels.ptr<std::uint8_t>(y);
      int analysed = 0, obstacle_row = 0, unknown_row = 0, dropoff_row = 0;
      for (int x = x0; x < x1; ++x) {
        const std::uint8_t v = l[x];
        analysed += v != outside;
        obstacle_row += v == obstacle;
        unknown_row += v == unknown;
        dropoff_row += v == dropoff;
      }
      c.analysed += analysed;
      obstacles += obstacle_row;
      c.unknown += unknown_row;
      c.dropoff += dropoff_row;
      if (y >= reference_top) {
        c.reference += analysed;
        reference_obstacles += obstacle_row;
        c.reference_unknown += unknown_row;
        c.reference_dropoff += dropoff_row;
      }
    }
    // Drop-offs count where their band sees its ground (docs/feedback.md, "Cannot see").
    const BandVisibility seen = band_visibility(c, config.unknown_fraction);
    const bool dropoffs = config.dropoff_is_obstacle;
    const int near_dropoffs = dropoffs && seen.near ? c.reference_dropoff : 0;
    const int far_dropoffs = dropoffs && seen.far ? c.dropoff - c.reference_dropoff : 0;
    c.reference_hazard = reference_obstacles + near_dropoffs;
    c.hazard = obstacles + near_dropoffs + far_dropoffs;
    out[i] = c;
  }
}

bool centre_hazard_distances(const FeedbackConfig& config, const ground::ObstacleMap& map,
                             std::vector<float>& out, CentreBand band, BandVisibility seen) {
  out.clear();
  const cv::Mat& labels = map.labels;
  const cv::Mat& depth = map.depth_m;
  const ground::CameraGeometry& cam = map.camera;
  if (depth.empty() || !(cam.focal_px > 0) || labels.type() != CV_8UC1 ||
      depth.type() != CV_32FC1 || depth.size() != labels.size()) {
    return false;
  }
  const auto obstacle = static_cast<std::uint8_t>(ground::Label::kObstacle);
  const auto dropoff = static_cast<std::uint8_t>(ground::Label::kDropOff);
  const Region& r = config.regions[kCentre];
  const int x0 = scale(r.x0, labels.cols), x1 = scale(r.x1, labels.cols);
  const int top = scale(r.y0, labels.rows), bottom = scale(r.y1, labels.rows);
  const int near_top = near_band_top(config, top, bottom, labels.rows);
  const int y0 = band == CentreBand::kNear ? near_top : top;
  const int y1 = band == CentreBand::kFar ? near_top : bottom;
  const double inv_f = 1.0 / cam.focal_px;
  const double cos_t = std::cos(cam.tilt_rad), sin_t = std::sin(cam.tilt_rad);
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* l = labels.ptr<std::uint8_t>(y);
    const float* z = depth.ptr<float>(y);
    const bool count_dropoff = config.dropoff_is_obstacle && (y >= near_top ? seen.near : seen.far);
    // Per unit depth: forward = cos(tilt) - (v - cy) sin(tilt) / f, lateral = (u - cx) / f.
    const auto forward = static_cast<float>(cos_t - (y - cam.cy) * inv_f * sin_t);
    const float forward2 = forward * forward;
    // Depth at which this row's rays meet the ground plane (the camera height below): a drop-off
    // pixel sees the lower surface beyond the edge, and its ray crossed the ground plane above the
    // hole, at or beyond the edge, so that crossing is its hazard point (the edge for the nearest
    // drop-off pixels), not the lower surface (0.15 m lower: 9 % farther at 1.6 m height).
    const double descent = (y - cam.cy) * inv_f * cos_t + sin_t;  // drop per unit depth
    const auto ground_z = static_cast<float>(cam.height_m > 0 && descent > 0
                                                 ? cam.height_m / descent
                                                 : std::numeric_limits<double>::infinity());
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t v = l[x];
      if (v != obstacle && !(count_dropoff && v == dropoff)) continue;
      float zx = z[x];
      if (!(zx > 0.0f) || !std::isfinite(zx)) continue;
      if (v == dropoff) zx = std::min(zx, ground_z);
      const auto lateral = static_cast<float>((x - cam.cx) * inv_f);
      out.push_back(zx * std::sqrt(lateral * lateral + forward2));
    }
  }
  return true;
}

double low_quantile(std::vector<float>& values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto n = values.size();
  const auto k =
      std::min(n - 1, static_cast<std::size_t>(std::floor(q * static_cast<double>(n - 1))));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

DistanceFilter::DistanceFilter(int frames) : frames_(std::clamp(frames, 1, kMaxFrames)) {}

void DistanceFilter::reset() {
  count_ = 0;
  next_ = 0;
}

std::optional<double> DistanceFilter::update(std::optional<double> distance_m) {
  ++frame_;
  if (!distance_m) return std::nullopt;
  value_[static_cast<std::size_t>(next_)] = *distance_m;
  when_[static_cast<std::size_t>(next_)] = frame_;
  next_ = (next_ + 1) % kMaxFrames;
  count_ = std::min(count_ + 1, kMaxFrames);
  // The entries of the last frames_ frames, newest first.
  std::array<double, kMaxFrames> window{};
  int n = 0;
  for (int i = 0; i < count_; ++i) {
    const auto slot = static_cast<std::size_t>((next_ - 1 - i + kMaxFrames) % kMaxFrames);
    if (when_[slot] <= frame_ - frames_) break;
    window[static_cast<std::size_t>(n++)] = value_[slot];
  }
  std::sort(window.begin(), window.begin() + n);
  const auto mid = static_cast<std::size_t>(n / 2);
  return n % 2 == 1 ? window[mid] : 0.5 * (window[mid - 1] + window[mid]);
}

bool Persistence::update(bool alarm, int on_frames) {
  if (alarm == state_) {
    run_ = 0;
    return state_;
  }
  ++run_;
  if (run_ >= (state_ ? off_frames_ : on_frames)) {
    state_ = alarm;
    run_ = 0;
  }
  return state_;
}

CannotSeeCue::CannotSeeCue(const FeedbackConfig& config)
    : unknown_fraction_(config.unknown_fraction),
      rearm_ms_(config.cannot_see_rearm_ms),
      phrase_(config.cannot_see_phrase),
      state_{Persistence(config.cannot_see_on_frames, config.cannot_see_off_frames),
             Persistence(config.cannot_see_on_frames, config.cannot_see_off_frames),
             Persistence(config.cannot_see_on_frames, config.cannot_see_off_frames)} {}

void CannotSeeCue::reset() {
  for (Persistence& p : state_) p.reset();
  pending_ = false;
  was_on_ = false;
  ever_on_ = false;
  last_on_ms_ = 0.0;
}

void CannotSeeCue::update(const std::array<RegionCounts, 3>& counts, double t_ms, Decision& d) {
  for (std::size_t i = 0; i < 3; ++i) {
    d.unknown_fraction[i] = counts[i].unknown_fraction();
    const bool blind = counts[i].cannot_see(unknown_fraction_);
    // A confirmed obstacle in the part of the region that can be seen still alarms and wins: the
    // region shows its motor, not the cue (a missed obstacle is the worst failure).
    d.cannot_see[i] = state_[i].update(blind) && !d.motors[i];
  }
  const bool on = d.any_cannot_see();
  // The phrase is owed when the cue starts for the first time or after it was off in every
  // region for rearm_ms; it is spoken in the first frame of the cue without another message.
  if (on && !was_on_ && (!ever_on_ || t_ms - last_on_ms_ >= rearm_ms_)) pending_ = true;
  was_on_ = on;
  if (!on) return;
  ever_on_ = true;
  last_on_ms_ = t_ms;
  if (pending_ && !d.speech) {
    d.speech = phrase_;
    d.speech_kind = SpeechKind::kCannotSee;
    pending_ = false;
  }
}

namespace {

const FeedbackConfig& checked(const FeedbackConfig& c) {
  if (std::string why = c.validate(); !why.empty()) throw Error("feedback config: " + why);
  return c;
}

}  // namespace

Feedback::Feedback(const FeedbackConfig& config)
    : config_(checked(config)),
      persistence_{Persistence(config.on_frames, config.off_frames),
                   Persistence(config.on_frames, config.off_frames),
                   Persistence(config.on_frames, config.off_frames)},
      speech_(config),
      distance_filter_(config.distance_filter_frames),
      hazard_tracker_(config),
      cannot_see_(config) {}

Decision Feedback::update(const ground::ObstacleMap& map, double t_ms) {
  count_regions(config_, map, counts_);
  Decision d;
  // Hazards in metres and over time (docs/feedback.md, "Hazards"); a map without camera cannot be
  // measured in metres and falls back to the hazard fraction.
  const bool fraction_only = config_.hazard_rule == "fraction";
  const bool both = config_.hazard_rule == "both";
  const bool metric = !fraction_only && hazard_finder_.find(config_, map);
  std::array<bool, 3> confirmed{};
  if (metric) {
    hazard_tracker_.update(hazard_finder_.blobs(), t_ms, map.camera);
    confirmed = hazard_tracker_.region_alarms();
  } else {
    hazard_tracker_.reset();
  }
  for (std::size_t i = 0; i < 3; ++i) {
    // The fraction rule per distance band (docs/feedback.md, "Regions").
    d.fraction[i] = counts_[i].fraction();
    d.far_fraction[i] = counts_[i].far_fraction();
    const bool by_fraction =
        (counts_[i].reference > 0 && d.fraction[i] > config_.alarm_fraction) ||
        (counts_[i].far_analysed() > 0 && d.far_fraction[i] > config_.alarm_fraction_far);
    d.raw_alarm[i] = !metric ? by_fraction : (both ? by_fraction && confirmed[i] : confirmed[i]);
    // Where the region cannot see its ground this frame, its hazard pixels are mostly the
    // trusted islands of a plain floor, whose alarms last a frame or two: a longer on-delay
    // (docs/feedback.md, "Cannot see"). A seen obstacle persists and still turns the motor on.
    const bool blind = counts_[i].cannot_see(config_.unknown_fraction);
    d.motors[i] = persistence_[i].update(
        d.raw_alarm[i], blind ? std::max(config_.on_frames, config_.cannot_see_alarm_on_frames)
                              : config_.on_frames);
  }
  // Room for every pixel of the centre region: allocates on the first frame of a size only.
  const Region& r = config_.regions[kCentre];
  const auto region_pixels =
      static_cast<std::size_t>(scale(r.x1, map.labels.cols) - scale(r.x0, map.labels.cols)) *
      static_cast<std::size_t>(scale(r.y1, map.labels.rows) - scale(r.y0, map.labels.rows));
  if (distances_.capacity() < region_pixels) distances_.reserve(region_pixels);
  // The distance is that of the band whose hazards alarm the centre: stray hazard pixels of the
  // near rows, too few to alarm, must not set the distance of an obstacle seen in the far rows.
  const RegionCounts& centre = counts_[kCentre];
  const CentreBand band =
      centre.reference > 0 && d.fraction[kCentre] > config_.alarm_fraction ? CentreBand::kNear
      : centre.far_analysed() > 0 && d.far_fraction[kCentre] > config_.alarm_fraction_far
          ? CentreBand::kFar
          : CentreBand::kWhole;
  if (centre_hazard_distances(config_, map, distances_, band,
                              band_visibility(centre, config_.unknown_fraction)) &&
      static_cast<int>(distances_.size()) >= config_.distance_min_pixels) {
    d.center_distance_frame_m = low_quantile(distances_, config_.distance_percentile);
  }
  // The filter starts afresh with each centre-alarm episode (the speech policy's episodes), so a
  // new obstacle's first message is not pulled towards the last one's distance.
  if (speech_.episode_starts(d.motors[kCentre], t_ms)) distance_filter_.reset();
  d.center_distance_m = distance_filter_.update(d.center_distance_frame_m);
  d.speech = speech_.update(d.motors[kCentre], d.center_distance_m, t_ms);
  if (d.speech) d.speech_kind = SpeechKind::kDistance;
  cannot_see_.update(counts_, t_ms, d);
  return d;
}

void Feedback::reset() {
  for (Persistence& p : persistence_) p.reset();
  hazard_tracker_.reset();
  speech_.reset();
  distance_filter_.reset();
  cannot_see_.reset();
}

}  // namespace glasses::feedback

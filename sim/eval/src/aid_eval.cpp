// SPDX-License-Identifier: Apache-2.0
#include "glasses/eval/aid_eval.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>

#include "glasses/sim/scenario.hpp"
#include "glasses/stereo/disparity.hpp"

namespace glasses::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <std::size_t N>
std::size_t bin_of(double value, const std::array<double, N>& edges) {
  std::size_t b = 0;
  while (b < N && value >= edges[b] - 1e-9) ++b;
  return b;
}

template <std::size_t N>
std::string bin_name(std::size_t b, const std::array<double, N>& edges, const char* unit) {
  if (b == 0) return fmt::format("<{:.2f}{}", edges[0], unit);
  if (b == N) return fmt::format(">={:.2f}{}", edges[N - 1], unit);
  return fmt::format("{:.2f}-{:.2f}{}", edges[b - 1], edges[b], unit);
}

bool is_hazard(std::uint8_t label, bool dropoff_counts) {
  return label == static_cast<std::uint8_t>(ground::Label::kObstacle) ||
         (dropoff_counts && label == static_cast<std::uint8_t>(ground::Label::kDropOff));
}

cv::Rect region_rect(const feedback::Region& r, int w, int h) {
  const int x0 = static_cast<int>(r.x0 * w), x1 = static_cast<int>(r.x1 * w);
  const int y0 = static_cast<int>(r.y0 * h), y1 = static_cast<int>(r.y1 * h);
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

void object_extents(const sim::SimFrame& frame, const feedback::FeedbackConfig& fb, double cx,
                    double cy, double fb_px_m, std::vector<ObjectExtent>& out) {
  for (ObjectExtent& e : out) e = {};
  const int w = frame.object_ids.cols, h = frame.object_ids.rows;
  // Without the truth's label and disparity planes of the same size (a frame made by hand) no
  // object has a measurable extent.
  if (frame.object_ids.type() != CV_16UC1 || frame.labels.type() != CV_8UC1 ||
      frame.disparity.type() != CV_32FC1 || frame.labels.size() != frame.object_ids.size() ||
      frame.disparity.size() != frame.object_ids.size()) {
    return;
  }
  const double roll = frame.truth.roll_deg * std::numbers::pi / 180.0;
  const double c = std::cos(roll), s = std::sin(roll);
  const auto hanging = static_cast<std::uint8_t>(sim::TruthLabel::kHanging);
  const auto obstacle = static_cast<std::uint8_t>(sim::TruthLabel::kObstacle);
  const auto dropoff = static_cast<std::uint8_t>(sim::TruthLabel::kDropOff);
  int y0 = h, y1 = 0, x0 = w, x1 = 0;  // the regions' bounding box: each pixel once
  for (const feedback::Region& r : fb.regions) {
    const cv::Rect rect = region_rect(r, w, h);
    x0 = std::min(x0, rect.x), x1 = std::max(x1, rect.x + rect.width);
    y0 = std::min(y0, rect.y), y1 = std::max(y1, rect.y + rect.height);
  }
  for (int v = y0; v < y1; ++v) {
    for (int u = x0; u < x1; ++u) {
      const int su = static_cast<int>(std::floor(cx + c * (u - cx) - s * (v - cy) + 0.5));
      const int sv = static_cast<int>(std::floor(cy + s * (u - cx) + c * (v - cy) + 0.5));
      if (su < 0 || sv < 0 || su >= w || sv >= h) continue;
      const int id = frame.object_ids.at<std::uint16_t>(sv, su);
      if (id <= 0) continue;
      const std::uint8_t l = frame.labels.at<std::uint8_t>(sv, su);
      if (l != obstacle && l != hanging && l != dropoff) continue;
      const auto k = static_cast<std::size_t>(id - 1);
      if (k >= out.size()) out.resize(k + 1);
      ObjectExtent& e = out[k];
      if (e.pixels++ == 0) e.u0 = e.u1 = u, e.v0 = e.v1 = v;
      e.u0 = std::min(e.u0, u), e.u1 = std::max(e.u1, u);
      e.v0 = std::min(e.v0, v), e.v1 = std::max(e.v1, v);
      const float d = frame.disparity.at<float>(sv, su);
      if (d > 0.0f) ++e.depth_pixels, e.sum_z += fb_px_m / d;
    }
  }
}

/// Whether an object's visible hazard surface meets the host's size rule (hazard_plausible).
bool meets_size_rule(const ObjectExtent& e, const feedback::FeedbackConfig& fb, double focal_px) {
  if (e.depth_pixels == 0 || !(focal_px > 0)) return false;
  const double z = e.sum_z / e.depth_pixels;
  return e.pixels >= fb.hazard_min_pixels &&
         (e.u1 - e.u0 + 1) * z / focal_px >= fb.hazard_min_width_m &&
         (e.v1 - e.v0 + 1) * z / focal_px >= fb.hazard_min_extent_m;
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::string pct(double v) {
  return std::isnan(v) ? std::string("-") : fmt::format("{:.1f}", 100.0 * v);
}
std::string pct_rate(const Rate& r) {
  return r.total == 0 ? std::string("-") : fmt::format("{:.1f} ({})", 100.0 * r.value(), r.total);
}
std::string num(double v, int decimals) {
  return std::isnan(v) ? std::string("-") : fmt::format("{:.{}f}", v, decimals);
}

nlohmann::ordered_json jnum(double v) {
  return std::isnan(v) || std::isinf(v) ? nlohmann::ordered_json(nullptr)
                                        : nlohmann::ordered_json(v);
}
nlohmann::ordered_json jrate(const Rate& r) {
  return {{"rate", jnum(r.value())}, {"hits", r.hits}, {"frames", r.total}};
}

/// The bins of a one-dimensional table that saw frames: rate, hits, frames and the bin's name.
template <std::size_t N, std::size_t E>
nlohmann::ordered_json jbins(const std::array<Rate, N>& rates, const std::array<double, E>& edges,
                             const char* key) {
  nlohmann::ordered_json bins = nlohmann::ordered_json::array();
  for (std::size_t b = 0; b < N; ++b) {
    if (rates[b].total == 0) continue;
    nlohmann::ordered_json e = jrate(rates[b]);
    e[key] = bin_name(b, edges, " m");
    bins.push_back(e);
  }
  return bins;
}

}  // namespace

double Rate::value() const {
  return total > 0 ? static_cast<double>(hits) / static_cast<double>(total) : kNaN;
}

double Confusion::precision() const {
  return tp + fp > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fp) : kNaN;
}
double Confusion::recall() const {
  return tp + fn > 0 ? static_cast<double>(tp) / static_cast<double>(tp + fn) : kNaN;
}
Confusion& Confusion::operator+=(const Confusion& o) {
  tp += o.tp, fp += o.fp, fn += o.fn, tn += o.tn;
  return *this;
}

EvalCounts& EvalCounts::operator+=(const EvalCounts& o) {
  frames += o.frames;
  seconds += o.seconds;
  for (std::size_t i = 0; i < 3; ++i) regions[i] += o.regions[i];
  for (std::size_t h = 0; h < kHeightBins; ++h)
    for (std::size_t d = 0; d < kDistanceBins; ++d) standing[h][d] += o.standing[h][d];
  for (std::size_t b = 0; b < kClearanceBins; ++b) hanging[b] += o.hanging[b];
  for (std::size_t b = 0; b < kDepthBins; ++b) dropoff[b] += o.dropoff[b];
  standing_020_1to3 += o.standing_020_1to3;
  standing_010_1to3 += o.standing_010_1to3;
  hanging_150 += o.hanging_150;
  pole_1to3 += o.pole_1to3;
  turn_ons += o.turn_ons;
  false_alarms += o.false_alarms;
  false_alarms_free += o.false_alarms_free;
  free_seconds += o.free_seconds;
  free_frames += o.free_frames;
  for (std::size_t i = 0; i < 3; ++i) {
    free_motor_frames[i] += o.free_motor_frames[i];
    false_alarms_free_region[i] += o.false_alarms_free_region[i];
  }
  free_any_motor_frames += o.free_any_motor_frames;
  free_all_motor_frames += o.free_all_motor_frames;
  for (std::size_t i = 0; i < 3; ++i) {
    cannot_see_region_frames[i] += o.cannot_see_region_frames[i];
    cannot_see_free_region_frames[i] += o.cannot_see_free_region_frames[i];
    unseen_cue_region_frames[i] += o.unseen_cue_region_frames[i];
  }
  cannot_see_frames += o.cannot_see_frames;
  cannot_see_free_frames += o.cannot_see_free_frames;
  cannot_see_messages += o.cannot_see_messages;
  all_three_without_cause_frames += o.all_three_without_cause_frames;
  unseen_walks += o.unseen_walks;
  unseen_frames += o.unseen_frames;
  unseen_cue_frames += o.unseen_cue_frames;
  unseen_all_three_frames += o.unseen_all_three_frames;
  ground_previous_frames += o.ground_previous_frames;
  free_walk_frames += o.free_walk_frames;
  for (std::size_t i = 0; i < 3; ++i) free_walk_motor_frames[i] += o.free_walk_motor_frames[i];
  free_walk_cannot_see_frames += o.free_walk_cannot_see_frames;
  false_alarms_free_walk += o.false_alarms_free_walk;
  free_walk_seconds += o.free_walk_seconds;
  warnings.insert(warnings.end(), o.warnings.begin(), o.warnings.end());
  ground_error_px.insert(ground_error_px.end(), o.ground_error_px.begin(), o.ground_error_px.end());
  ground_nominal_frames += o.ground_nominal_frames;
  speech.insert(speech.end(), o.speech.begin(), o.speech.end());
  distance_error_m.insert(distance_error_m.end(), o.distance_error_m.begin(),
                          o.distance_error_m.end());
  distance_without_truth += o.distance_without_truth;
  disparity_truth += o.disparity_truth;
  disparity_valid += o.disparity_valid;
  disparity_bad1 += o.disparity_bad1;
  return *this;
}

Visibility visibility_distance(const ground::CameraGeometry& g, int top_row,
                               double point_height_m) {
  Visibility out;
  const double drop = g.height_m - point_height_m;  // the point below the camera
  if (!(drop > 0) || !(g.focal_px > 0)) return out;
  // Depression of the top analysed row's ray below the horizontal (rays pass through integer
  // pixel coordinates, as the renderer draws them).
  const double depression = g.tilt_rad + std::atan((top_row - g.cy) / g.focal_px);
  constexpr double kFar = 1e6;
  out.rows_m = depression > 1e-9 ? drop / std::tan(depression) : kFar;
  // Depth along the optical axis of the point at horizontal distance D: D cos(tilt) + drop
  // sin(tilt); disparity f B / Z >= 1/8 px (stereo::kSubpixelScale) up to Z = 8 f B.
  const double z_max = stereo::kSubpixelScale * g.focal_px * g.baseline_m;
  const double c = std::cos(g.tilt_rad);
  out.disparity_m = c > 1e-9 ? std::max(0.0, (z_max - drop * std::sin(g.tilt_rad)) / c) : kFar;
  out.distance_m = std::min(out.rows_m, out.disparity_m);
  return out;
}

bool ground_not_visible(const sim::Scenario& scenario) {
  return scenario.ground.texture == sim::GroundTexture::kPlain ||
         (scenario.ground.contrast <= 0.3 + 1e-9 && scenario.imaging.noise_sigma >= 5 - 1e-9);
}

double visibility_point_height(bool hanging, bool dropoff, double height_m, double camera_height_m,
                               double obstacle_tolerance_m) {
  if (dropoff) return 0.0;
  if (hanging) return height_m;
  return height_m < camera_height_m ? height_m : obstacle_tolerance_m;
}

ScenarioEvaluator::ScenarioEvaluator(std::string name, const ground::CameraGeometry& geometry,
                                     double fps, int frame_count,
                                     const feedback::FeedbackConfig& feedback, int disparities,
                                     const EvalOptions& options)
    : name_(std::move(name)),
      cx_(geometry.cx),
      cy_(geometry.cy),
      geometry_(geometry),
      fps_(fps),
      feedback_(feedback),
      speech_policy_(feedback),
      disparities_(disparities),
      options_(options) {
  const auto n = static_cast<std::size_t>(std::max(frame_count, 0));
  truth_bits_.reserve(n);
  motor_bits_.reserve(n);
  cannot_see_.reserve(n);
  counts_.ground_error_px.reserve(n);
  counts_.distance_error_m.reserve(n);
  tracks_.reserve(64);
  overlap_.reserve(64);
}

void ScenarioEvaluator::count_object_overlap(const sim::SimFrame& frame,
                                             const ground::ObstacleMap& map) {
  for (auto& o : overlap_) o = {0, 0, 0};
  const int w = map.labels.cols, h = map.labels.rows;
  const double c = std::cos(map.roll_rad), s = std::sin(map.roll_rad);
  const bool dropoff_counts = feedback_.dropoff_is_obstacle;
  for (std::size_t i = 0; i < 3; ++i) {
    const cv::Rect r = region_rect(feedback_.regions[i], w, h);
    for (int v = r.y; v < r.y + r.height; ++v) {
      const auto* labels = map.labels.ptr<std::uint8_t>(v);
      for (int u = r.x; u < r.x + r.width; ++u) {
        if (!is_hazard(labels[u], dropoff_counts)) continue;
        int su = u, sv = v;
        if (map.rotated) {
          // The map pixel (u, v) shows input pixel R(roll) ((u, v) - c) + c (rotate_disparity).
          su = static_cast<int>(std::floor(cx_ + c * (u - cx_) - s * (v - cy_) + 0.5));
          sv = static_cast<int>(std::floor(cy_ + s * (u - cx_) + c * (v - cy_) + 0.5));
          if (su < 0 || sv < 0 || su >= w || sv >= h) continue;
        }
        const int id = frame.object_ids.at<std::uint16_t>(sv, su);
        if (id <= 0) continue;
        const auto k = static_cast<std::size_t>(id - 1);
        if (k >= overlap_.size()) overlap_.resize(k + 1, {0, 0, 0});
        ++overlap_[k][i];
      }
    }
  }
}

void ScenarioEvaluator::score_disparity(const sim::SimFrame& frame, const cv::Mat& words) {
  const float max_d = static_cast<float>(disparities_);
  long truth = 0, valid = 0, bad = 0;
  for (int v = 0; v < words.rows; ++v) {
    const auto* gt = frame.disparity.ptr<float>(v);
    const auto* w = words.ptr<std::uint16_t>(v);
    for (int u = 0; u < words.cols; ++u) {
      const float g = gt[u];
      if (!(g > 0.0f) || g >= max_d) continue;  // far or outside the engine's search range
      ++truth;
      if (!stereo::is_valid_disparity(w[u])) {
        ++bad;
        continue;
      }
      ++valid;
      if (std::abs(static_cast<float>(w[u]) * (1.0f / stereo::kSubpixelScale) - g) > 1.0f) ++bad;
    }
  }
  counts_.disparity_truth += truth;
  counts_.disparity_valid += valid;
  counts_.disparity_bad1 += bad;
}

void ScenarioEvaluator::add(const sim::SimFrame& frame, const cv::Mat& words,
                            const ground::GroundResult& ground, const ground::ObstacleMap& map,
                            int region_top, const feedback::Decision& decision,
                            const std::array<feedback::RegionCounts, 3>& /*counts*/) {
  const sim::FrameTruth& t = frame.truth;
  ++counts_.frames;
  // Objects in range by the host's physical standard (or by the renderer's 5 % rule); a region
  // holding hazard pixels of one is a region the aid must signal.
  object_extents(frame, feedback_, cx_, cy_, geometry_.focal_px * geometry_.baseline_m, extents_);
  in_range_.assign(t.objects.size(), 0);
  std::array<bool, 3> object_truth{};
  for (std::size_t j = 0; j < t.objects.size(); ++j) {
    const sim::ObjectTruth& o = t.objects[j];
    const auto k = static_cast<std::size_t>(std::max(o.id, 0));
    const bool hazard = o.region_pixels[0] + o.region_pixels[1] + o.region_pixels[2] > 0;
    const bool physical = hazard && o.distance_m <= options_.alarm_range_m && k < extents_.size() &&
                          meets_size_rule(extents_[k], feedback_, geometry_.focal_px);
    in_range_[j] = o.in_range || physical ? 1 : 0;
    if (!in_range_[j]) continue;
    for (std::size_t i = 0; i < 3; ++i)
      object_truth[i] = object_truth[i] || o.region_pixels[i] >= feedback_.hazard_min_pixels;
  }
  std::uint8_t truth_bits = 0, motor_bits = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const bool truth = t.region_alarm[i] || object_truth[i], motor = decision.motors[i];
    truth_bits |= static_cast<std::uint8_t>(truth ? 1u << i : 0u);
    motor_bits |= static_cast<std::uint8_t>(motor ? 1u << i : 0u);
    Confusion& c = counts_.regions[i];
    (truth ? (motor ? c.tp : c.fn) : (motor ? c.fp : c.tn)) += 1;
  }
  truth_bits_.push_back(truth_bits);
  motor_bits_.push_back(motor_bits);
  // The cannot-see cue: time under it per region (the motor-on time is counted apart).
  const std::uint8_t cue_bits = decision.cannot_see_bits();
  cannot_see_.push_back(cue_bits);
  for (std::size_t i = 0; i < 3; ++i) counts_.cannot_see_region_frames[i] += (cue_bits >> i) & 1u;
  counts_.cannot_see_frames += cue_bits != 0 ? 1 : 0;
  if (decision.speech && decision.speech_kind == feedback::SpeechKind::kCannotSee) {
    ++counts_.cannot_see_messages;
  }
  if (motor_bits == 7 && truth_bits != 7) ++counts_.all_three_without_cause_frames;

  // Objects: per-frame detection (the alarm before persistence, object-level) and warnings.
  count_object_overlap(frame, map);
  for (std::size_t j = 0; j < t.objects.size(); ++j) {
    const sim::ObjectTruth& o = t.objects[j];
    const bool in_range = in_range_[j] != 0;
    const auto k = static_cast<std::size_t>(std::max(o.id, 0));
    if (k >= tracks_.size()) tracks_.resize(k + 1);
    if (k >= overlap_.size()) overlap_.resize(k + 1, {0, 0, 0});
    Track& track = tracks_[k];
    if (track.seen) track.warning.closest_m = std::min(track.warning.closest_m, o.distance_m);
    if (!in_range && !track.seen) continue;
    if (!track.seen && in_range) {
      track.seen = true;
      Warning& w = track.warning;
      w.scenario = name_;
      w.object = o.name;
      w.kind = o.kind;
      w.hanging = o.hanging;
      w.dropoff = o.dropoff;
      w.height_m = o.height_m;
      w.entry_t_s = t.t_s;
      w.entry_distance_m = o.distance_m;
      w.closest_m = o.distance_m;
      // The analysed rows: the obstacle map's (map.region_top: the ground stage's far region,
      // docs/ground.md "Far region"; region_top is the ground line's search region) and the
      // feedback regions' top.
      int top = map.labels.empty() ? region_top : map.region_top;
      // Standing objects and drop-offs are mapped to the far limit of the frame's plane; the rows
      // above it (from map.region_top) map only what stands nearer: a hanging object there.
      if (!o.hanging && !map.labels.empty()) top = std::max(top, ground.map_top_frame);
      const int rows = frame.labels.rows > 0 ? frame.labels.rows : geometry_.height;
      int regions_top = rows;
      for (const feedback::Region& r : feedback_.regions)
        regions_top = std::min(regions_top, static_cast<int>(r.y0 * rows));
      top = std::max(top, regions_top);
      const Visibility vis = visibility_distance(
          geometry_, top,
          visibility_point_height(o.hanging, o.dropoff, o.height_m, geometry_.height_m,
                                  options_.obstacle_tolerance_m));
      w.visibility_m = vis.distance_m;
      w.visibility_rows_m = vis.rows_m;
      w.visibility_disparity_m = vis.disparity_m;
    }
    if (!track.warning.signalled) {
      for (std::size_t i = 0; i < 3; ++i) {
        if (o.region_pixels[i] > 0 && decision.motors[i]) {
          Warning& w = track.warning;
          w.signalled = true;
          w.warning_s = t.t_s - w.entry_t_s;
          w.signal_distance_m = o.distance_m;
          w.warning_m = w.entry_distance_m - o.distance_m;
          break;
        }
      }
    }
    if (!in_range) continue;
    // Detected: a region holding the object alarms before persistence (a confirmed hazard lies in
    // it) and at least a hazard's minimum support (hazard.min_pixels) of its host hazard pixels
    // lie on the object.
    bool detected = false;
    for (std::size_t i = 0; i < 3 && !detected; ++i) {
      detected = decision.raw_alarm[i] && o.region_pixels[i] > 0 && overlap_[k][i] > 0 &&
                 overlap_[k][i] >= feedback_.hazard_min_pixels;
    }
    const bool near_1_3 = o.distance_m >= kDistanceEdges[0] && o.distance_m < kDistanceEdges[2];
    if (o.dropoff) {
      counts_.dropoff[bin_of(o.height_m, kDepthEdges)].add(detected);
    } else if (o.hanging) {
      counts_.hanging[bin_of(o.height_m, kClearanceEdges)].add(detected);
      if (o.height_m <= 1.5 + 1e-9) counts_.hanging_150.add(detected);
    } else {
      counts_.standing[bin_of(o.height_m, kHeightEdges)][bin_of(o.distance_m, kDistanceEdges)].add(
          detected);
      if (near_1_3 && o.height_m >= 0.20 - 1e-9) counts_.standing_020_1to3.add(detected);
      if (near_1_3 && o.height_m >= 0.10 - 1e-9 && o.height_m < 0.20 - 1e-9)
        counts_.standing_010_1to3.add(detected);
      if (near_1_3 && o.kind == "pole") counts_.pole_1to3.add(detected);
    }
  }

  // Ground line (roll-compensated frame), only when the detector fitted or reused a line.
  if (ground.source == ground::LineSource::kNominal) {
    ++counts_.ground_nominal_frames;
  } else {
    if (ground.source == ground::LineSource::kPrevious) ++counts_.ground_previous_frames;
    const double da = ground.a - t.ground_a, db = ground.b - t.ground_b;
    double sum = 0;
    int rows = 0;
    for (int v = region_top; v < map.labels.rows; ++v, ++rows) sum += std::abs(da * v + db);
    if (rows > 0) counts_.ground_error_px.push_back(sum / rows);
  }

  // Logged centre distance against the true horizontal one, while the centre motor is on.
  if (decision.motors[1] && decision.center_distance_m) {
    if (t.centre_distance_m) {
      counts_.distance_error_m.push_back(
          std::abs(*decision.center_distance_m - *t.centre_distance_m));
    } else {
      ++counts_.distance_without_truth;
    }
  }

  // Speech: the spoken distance against the truth; a new centre-alarm episode starts after
  // speech_rearm_ms without the centre motor (the speech policy's rule).
  if (decision.motors[1]) {
    centre_off_since_s_ = -1;
  } else if (centre_off_since_s_ < 0) {
    centre_off_since_s_ = t.t_s;
  } else if (have_message_ && (t.t_s - centre_off_since_s_) * 1000.0 > feedback_.speech_rearm_ms) {
    have_message_ = false;
  }
  if (decision.speech && decision.speech_kind == feedback::SpeechKind::kDistance &&
      decision.center_distance_m) {
    SpeechSample m;
    m.t_s = t.t_s;
    m.measured_m = *decision.center_distance_m;
    m.spoken_m = speech_policy_.spoken_value(m.measured_m);
    m.truth_m = t.centre_distance_m;
    if (m.truth_m) {
      const double half = 0.5 * feedback_.speech_resolution_m + 1e-9;
      m.within_rounding = std::abs(m.spoken_m - *m.truth_m) <= half ||
                          (m.spoken_m <= feedback_.speech_resolution_m + 1e-9 && *m.truth_m < half);
    }
    m.repeat = have_message_;
    m.noise_repeat = m.repeat && m.truth_m && last_message_truth_ &&
                     std::abs(*m.truth_m - *last_message_truth_) < 0.5 * feedback_.speech_change_m;
    counts_.speech.push_back(m);
    have_message_ = true;
    last_message_truth_ = m.truth_m;
  }

  score_disparity(frame, words);
}

EvalCounts ScenarioEvaluator::finish() {
  EvalCounts out = counts_;
  const auto n = static_cast<long>(truth_bits_.size());
  out.seconds = fps_ > 0 ? static_cast<double>(n) / fps_ : 0;
  const long window = std::lround(options_.false_alarm_window_s * fps_);
  // Any-region truth within the window (prefix counts make each query O(1)).
  std::vector<std::array<long, 4>> prefix(static_cast<std::size_t>(n) + 1, {0, 0, 0, 0});
  for (long k = 0; k < n; ++k) {
    const std::uint8_t b = truth_bits_[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < 3; ++i)
      prefix[static_cast<std::size_t>(k) + 1][i] =
          prefix[static_cast<std::size_t>(k)][i] + ((b >> i) & 1u);
    prefix[static_cast<std::size_t>(k) + 1][3] = prefix[static_cast<std::size_t>(k)][3] + (b != 0);
  }
  const auto truth_in = [&](long k, std::size_t i) {
    const long lo = std::max(0L, k - window), hi = std::min(n, k + window + 1);
    return prefix[static_cast<std::size_t>(hi)][i] - prefix[static_cast<std::size_t>(lo)][i] > 0;
  };
  long free_frames = 0;
  for (long k = 0; k < n; ++k) {
    const bool free = !truth_in(k, 3);
    free_frames += free ? 1 : 0;
    const std::uint8_t now = motor_bits_[static_cast<std::size_t>(k)];
    const std::uint8_t before = k > 0 ? motor_bits_[static_cast<std::size_t>(k) - 1] : 0;
    if (free) {
      for (std::size_t i = 0; i < 3; ++i) out.free_motor_frames[i] += (now >> i) & 1u;
      out.free_any_motor_frames += now != 0 ? 1 : 0;
      out.free_all_motor_frames += now == 7 ? 1 : 0;
      const std::uint8_t cue = cannot_see_[static_cast<std::size_t>(k)];
      for (std::size_t i = 0; i < 3; ++i) out.cannot_see_free_region_frames[i] += (cue >> i) & 1u;
      out.cannot_see_free_frames += cue != 0 ? 1 : 0;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      if (((now >> i) & 1u) == 0 || ((before >> i) & 1u) != 0) continue;
      ++out.turn_ons;
      if (truth_in(k, i)) continue;
      ++out.false_alarms;
      if (free) ++out.false_alarms_free, ++out.false_alarms_free_region[i];
    }
  }
  out.free_frames = free_frames;
  out.free_seconds = fps_ > 0 ? static_cast<double>(free_frames) / fps_ : 0;
  if (n > 0 && prefix[static_cast<std::size_t>(n)][3] == 0) {
    out.false_alarms_free_walk = out.false_alarms;
    out.free_walk_seconds = out.seconds;
    out.free_walk_frames = n;
    out.free_walk_motor_frames = out.free_motor_frames;
    out.free_walk_cannot_see_frames = out.cannot_see_frames;
  }
  if (options_.ground_not_visible && n > 0) {
    out.unseen_walks = 1;
    out.unseen_frames = n;
    out.unseen_cue_frames = out.cannot_see_frames;
    out.unseen_cue_region_frames = out.cannot_see_region_frames;
    out.unseen_all_three_frames = out.all_three_without_cause_frames;
  }
  for (const Track& t : tracks_)
    if (t.seen) out.warnings.push_back(t.warning);
  return out;
}

namespace {

struct WarningStats {
  long population = 0, signalled_in_time = 0;
  std::vector<double> seconds, metres;
};

/// Objects that enter the alarm range farther than `before_m`: signalled while still farther?
WarningStats warning_stats(const EvalCounts& c, double before_m) {
  WarningStats s;
  for (const Warning& w : c.warnings) {
    if (w.signalled) {
      s.seconds.push_back(w.warning_s);
      s.metres.push_back(w.warning_m);
    }
    if (w.entry_distance_m <= before_m) continue;
    ++s.population;
    if (w.signalled && w.signal_distance_m > before_m) ++s.signalled_in_time;
  }
  return s;
}

double false_alarms_per_minute(const EvalCounts& c) {
  return c.free_seconds > 0 ? static_cast<double>(c.false_alarms_free) / (c.free_seconds / 60.0)
                            : kNaN;
}

double share(long part, long whole) {
  return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : kNaN;
}

/// Warning distance against the rig's visibility distance, over the tracked objects.
struct VisibilityStats {
  std::vector<double> ratios;  ///< signal distance / visibility (0: never signalled)
  long at_90 = 0;              ///< ratio >= 0.9
  long tall_population = 0;    ///< standing >= 0.20 m
  long tall_at_2m = 0;         ///< of those, first signalled at >= 2 m
};

double visibility_ratio(const Warning& w) {
  if (!(w.visibility_m > 0)) return kNaN;
  return w.signalled ? w.signal_distance_m / w.visibility_m : 0.0;
}

VisibilityStats visibility_stats(const EvalCounts& c) {
  VisibilityStats s;
  for (const Warning& w : c.warnings) {
    const double r = visibility_ratio(w);
    if (!std::isnan(r)) {
      s.ratios.push_back(r);
      s.at_90 += r >= 0.9 - 1e-9 ? 1 : 0;
    }
    if (!w.hanging && !w.dropoff && w.height_m >= 0.20 - 1e-9) {
      ++s.tall_population;
      s.tall_at_2m += w.signalled && w.signal_distance_m >= 2.0 - 1e-9 ? 1 : 0;
    }
  }
  return s;
}

/// The worst region's share of obstacle-free time with its motor on.
double worst_free_motor_share(const std::array<long, 3>& motor_frames, long frames) {
  double worst = kNaN;
  for (long m : motor_frames) {
    const double v = share(m, frames);
    if (!std::isnan(v) && (std::isnan(worst) || v > worst)) worst = v;
  }
  return worst;
}

std::vector<double> speech_errors(const EvalCounts& c, bool spoken) {
  std::vector<double> e;
  for (const SpeechSample& m : c.speech)
    if (m.truth_m) e.push_back(std::abs((spoken ? m.spoken_m : m.measured_m) - *m.truth_m));
  return e;
}

TargetResult target(std::string name, std::string goal, double value, bool pass,
                    std::string measured) {
  TargetResult t;
  t.name = std::move(name);
  t.goal = std::move(goal);
  t.value = value;
  t.has_data = !std::isnan(value);
  t.pass = t.has_data && pass;
  t.measured = t.has_data ? std::move(measured) : std::string("no data");
  return t;
}

TargetResult rate_target(std::string name, const Rate& r, double goal) {
  const double v = r.value();
  return target(std::move(name), fmt::format(">= {:.0f} %", 100 * goal), v, v >= goal - 1e-12,
                fmt::format("{:.2f} % of {} frames", 100 * v, r.total));
}

}  // namespace

std::vector<TargetResult> evaluate_targets(const EvalCounts& all, double seconds_per_1200) {
  std::vector<TargetResult> t;
  t.push_back(rate_target("standing >= 0.20 m at 1-3 m detected", all.standing_020_1to3, 0.99));
  t.push_back(rate_target("standing 0.10-0.20 m at 1-3 m detected", all.standing_010_1to3, 0.90));
  t.push_back(rate_target("hanging, clearance <= 1.50 m, detected", all.hanging_150, 0.95));
  const double fa = all.free_walk_seconds > 0 ? static_cast<double>(all.false_alarms_free_walk) /
                                                    (all.free_walk_seconds / 60.0)
                                              : kNaN;
  t.push_back(target("false alarms per minute, free walk", "<= 1", fa, fa <= 1.0,
                     fmt::format("{:.2f} ({} in {:.1f} s)", fa, all.false_alarms_free_walk,
                                 all.free_walk_seconds)));
  const double on = worst_free_motor_share(all.free_walk_motor_frames, all.free_walk_frames);
  t.push_back(target("motor on, free walk, worst region", "<= 2 %", on, on <= 0.02 + 1e-12,
                     fmt::format("{:.2f} % of {} frames", 100 * on, all.free_walk_frames)));
  const double blind = share(all.free_walk_cannot_see_frames, all.free_walk_frames);
  t.push_back(target("cannot see (the cue), free walk", "<= 5 %", blind, blind <= 0.05 + 1e-12,
                     fmt::format("{:.2f} % of {} frames", 100 * blind, all.free_walk_frames)));
  // Where the ground cannot be seen (plain floor, or contrast 0.3 with noise 5): the cue for at
  // least half of the time, and never all three motors on without all three regions alarming.
  const double cue = share(all.unseen_cue_frames, all.unseen_frames);
  t.push_back(
      target("ground not visible: cue, never all three", ">= 50 %, 0", cue,
             cue >= 0.5 - 1e-12 && all.unseen_all_three_frames == 0,
             fmt::format("cue {:.1f} % (L/C/R {:.0f}/{:.0f}/{:.0f} %), all three {} of {} frames "
                         "({} walks)",
                         100 * cue, 100 * share(all.unseen_cue_region_frames[0], all.unseen_frames),
                         100 * share(all.unseen_cue_region_frames[1], all.unseen_frames),
                         100 * share(all.unseen_cue_region_frames[2], all.unseen_frames),
                         all.unseen_all_three_frames, all.unseen_frames, all.unseen_walks)));
  const WarningStats w = warning_stats(all, 1.0);
  const double in_time =
      w.population > 0 ? static_cast<double>(w.signalled_in_time) / w.population : kNaN;
  t.push_back(target("obstacles signalled before 1 m", "100 %", in_time,
                     w.signalled_in_time == w.population,
                     fmt::format("{} of {}", w.signalled_in_time, w.population)));
  const VisibilityStats v = visibility_stats(all);
  const double at_90 = share(v.at_90, static_cast<long>(v.ratios.size()));
  t.push_back(target("signalled at >= 90 % of visibility distance", "100 %", at_90,
                     v.at_90 == static_cast<long>(v.ratios.size()),
                     fmt::format("{} of {}", v.at_90, v.ratios.size())));
  const double at_2m = share(v.tall_at_2m, v.tall_population);
  t.push_back(target("standing >= 0.20 m signalled at >= 2 m", "100 %", at_2m,
                     v.tall_at_2m == v.tall_population,
                     fmt::format("{} of {}", v.tall_at_2m, v.tall_population)));
  const double de = median(all.distance_error_m);
  t.push_back(target("median centre distance error (logged)", "<= 0.10 m", de, de <= 0.10 + 1e-12,
                     fmt::format("{:.3f} m over {} frames", de, all.distance_error_m.size())));
  long spoken_truth = 0, spoken_within = 0, noise_repeats = 0;
  for (const SpeechSample& m : all.speech) {
    spoken_truth += m.truth_m ? 1 : 0, spoken_within += m.within_rounding;
    noise_repeats += m.noise_repeat ? 1 : 0;
  }
  const double sw = share(spoken_within, spoken_truth);
  t.push_back(target("spoken distance within its rounding", ">= 95 %", sw, sw >= 0.95 - 1e-12,
                     fmt::format("{} of {} messages", spoken_within, spoken_truth)));
  t.push_back(target("repeats with the true distance moved < 0.5 m", "0",
                     all.speech.empty() ? kNaN : static_cast<double>(noise_repeats),
                     noise_repeats == 0,
                     fmt::format("{} of {} messages", noise_repeats, all.speech.size())));
  const double g = median(all.ground_error_px);
  t.push_back(
      target("median ground line error", "<= 0.25 px", g, g <= 0.25, fmt::format("{:.3f} px", g)));
  if (seconds_per_1200 > 0) {
    t.push_back(target("evaluation time per 1200 frames", "<= 60 s", seconds_per_1200,
                       seconds_per_1200 <= 60.0, fmt::format("{:.1f} s", seconds_per_1200)));
  }
  return t;
}

namespace {

void print_counts(std::FILE* out, const EvalCounts& c, bool per_object) {
  fmt::print(out, "  frames {} ({:.1f} s), obstacle-free {:.1f} s\n", c.frames, c.seconds,
             c.free_seconds);
  fmt::print(out, "  region alarms (motor vs truth, per frame): ");
  static constexpr std::array<const char*, 3> kRegion{"left", "centre", "right"};
  for (std::size_t i = 0; i < 3; ++i) {
    fmt::print(out, "{} P {} R {}{}", kRegion[i], pct(c.regions[i].precision()),
               pct(c.regions[i].recall()), i < 2 ? ", " : " (%)\n");
  }
  fmt::print(out, "  standing obstacles detected, % of in-range frames (frames):\n");
  fmt::print(out, "    {:<12}", "height");
  for (std::size_t d = 0; d < kDistanceBins; ++d)
    fmt::print(out, "{:>16}", bin_name(d, kDistanceEdges, " m"));
  fmt::print(out, "\n");
  for (std::size_t h = 0; h < kHeightBins; ++h) {
    long total = 0;
    for (const Rate& r : c.standing[h]) total += r.total;
    if (total == 0) continue;
    fmt::print(out, "    {:<12}", bin_name(h, kHeightEdges, " m"));
    for (const Rate& r : c.standing[h]) fmt::print(out, "{:>16}", pct_rate(r));
    fmt::print(out, "\n");
  }
  fmt::print(out, "  hanging by clearance:");
  for (std::size_t b = 0; b < kClearanceBins; ++b)
    if (c.hanging[b].total > 0)
      fmt::print(out, "  {} {}", bin_name(b, kClearanceEdges, " m"), pct_rate(c.hanging[b]));
  fmt::print(out, "\n  poles at 1-3 m: {}", pct_rate(c.pole_1to3));
  fmt::print(out, "\n  drop-offs by depth:");
  for (std::size_t b = 0; b < kDepthBins; ++b)
    if (c.dropoff[b].total > 0)
      fmt::print(out, "  {} {}", bin_name(b, kDepthEdges, " m"), pct_rate(c.dropoff[b]));
  fmt::print(out, "\n");
  fmt::print(out, "  motor turn-ons {}, false alarms {} ({} in obstacle-free stretches: {}/min)\n",
             c.turn_ons, c.false_alarms, c.false_alarms_free, num(false_alarms_per_minute(c), 2));
  const double free_min = c.free_seconds / 60.0;
  const auto per_min = [&](long n) {
    return free_min > 0 ? num(static_cast<double>(n) / free_min, 2) : std::string("-");
  };
  fmt::print(out,
             "  obstacle-free time, motor on: left {} %, centre {} %, right {} % (any {} %, all "
             "three {} %); false turn-ons per minute {} / {} / {}\n",
             pct(share(c.free_motor_frames[0], c.free_frames)),
             pct(share(c.free_motor_frames[1], c.free_frames)),
             pct(share(c.free_motor_frames[2], c.free_frames)),
             pct(share(c.free_any_motor_frames, c.free_frames)),
             pct(share(c.free_all_motor_frames, c.free_frames)),
             per_min(c.false_alarms_free_region[0]), per_min(c.false_alarms_free_region[1]),
             per_min(c.false_alarms_free_region[2]));
  fmt::print(out,
             "  cannot see (the cue): {} % of the time ({} frames; left {} %, centre {} %, right "
             "{} %), {} % of the obstacle-free time (left {} %, centre {} %, right {} %); spoken "
             "{} times; all three motors on without cause {} frames; no line fitted (nominal {} "
             "%, the last line reused {} %)\n",
             pct(share(c.cannot_see_frames, c.frames)), c.cannot_see_frames,
             pct(share(c.cannot_see_region_frames[0], c.frames)),
             pct(share(c.cannot_see_region_frames[1], c.frames)),
             pct(share(c.cannot_see_region_frames[2], c.frames)),
             pct(share(c.cannot_see_free_frames, c.free_frames)),
             pct(share(c.cannot_see_free_region_frames[0], c.free_frames)),
             pct(share(c.cannot_see_free_region_frames[1], c.free_frames)),
             pct(share(c.cannot_see_free_region_frames[2], c.free_frames)), c.cannot_see_messages,
             c.all_three_without_cause_frames, pct(share(c.ground_nominal_frames, c.frames)),
             pct(share(c.ground_previous_frames, c.frames)));
  const VisibilityStats vis = visibility_stats(c);
  fmt::print(
      out,
      "  warning distance / visibility distance: median {}, worst {}; at >= 90 %: {} of {}; "
      "standing >= 0.20 m signalled at >= 2 m: {} of {}\n",
      num(median(vis.ratios), 2),
      num(vis.ratios.empty() ? kNaN : *std::min_element(vis.ratios.begin(), vis.ratios.end()), 2),
      vis.at_90, vis.ratios.size(), vis.tall_at_2m, vis.tall_population);
  if (per_object) {
    for (const Warning& x : c.warnings) {
      fmt::print(out, "    {} '{}' ({} {:.2f} m): visible from {:.2f} m, {}\n", x.kind, x.object,
                 x.dropoff ? "depth" : (x.hanging ? "clearance" : "height"), x.height_m,
                 x.visibility_m,
                 x.signalled ? fmt::format("signalled at {:.2f} m ({:.0f} %)", x.signal_distance_m,
                                           100.0 * visibility_ratio(x))
                             : std::string("never signalled"));
    }
  }
  const WarningStats w = warning_stats(c, 1.0);
  fmt::print(out,
             "  warning: median {} s / {} m after entering the range (worst {} s); signalled "
             "before 1 m: {} of {}\n",
             num(median(w.seconds), 2), num(median(w.metres), 2), num(quantile(w.seconds, 1.0), 2),
             w.signalled_in_time, w.population);
  for (const Warning& x : c.warnings) {
    if (x.entry_distance_m > 1.0 && (!x.signalled || x.signal_distance_m <= 1.0)) {
      fmt::print(out, "    late: {} {} '{}' ({} {:.2f} m) entered at {:.2f} m, {}\n", x.scenario,
                 x.kind, x.object, x.dropoff ? "depth" : (x.hanging ? "clearance" : "height"),
                 x.height_m, x.entry_distance_m,
                 x.signalled ? fmt::format("signalled at {:.2f} m", x.signal_distance_m)
                             : fmt::format("never signalled (closest {:.2f} m)", x.closest_m));
    }
  }
  fmt::print(out, "  ground line error: median {} px, mean {}, p95 {} ({} frames; {} nominal)\n",
             num(median(c.ground_error_px), 3), num(mean(c.ground_error_px), 3),
             num(quantile(c.ground_error_px, 0.95), 3), c.ground_error_px.size(),
             c.ground_nominal_frames);
  long repeats = 0, noise = 0, within = 0;
  for (const SpeechSample& m : c.speech) {
    repeats += m.repeat ? 1 : 0, noise += m.noise_repeat, within += m.within_rounding;
  }
  const std::vector<double> measured = speech_errors(c, false), spoken = speech_errors(c, true);
  fmt::print(out,
             "  centre distance (horizontal, from the feet): logged error median {} m, p90 {} m "
             "({} frames with the centre motor on; {} without a true distance)\n",
             num(median(c.distance_error_m), 3), num(quantile(c.distance_error_m, 0.9), 3),
             c.distance_error_m.size(), c.distance_without_truth);
  fmt::print(out,
             "  speech: {} messages; distance error median {} m (measured) / {} m (spoken), "
             "spoken within its rounding: {} of {}; 1 m rule: {} repeats, {} with the true "
             "distance moved < 0.5 m\n",
             c.speech.size(), num(median(measured), 2), num(median(spoken), 2), within,
             spoken.size(), repeats, noise);
  const double density =
      c.disparity_truth > 0 ? static_cast<double>(c.disparity_valid) / c.disparity_truth : kNaN;
  const double bad1 =
      c.disparity_truth > 0 ? static_cast<double>(c.disparity_bad1) / c.disparity_truth : kNaN;
  fmt::print(out, "  disparity vs truth: bad-1 {} %, density {} %\n", pct(bad1), pct(density));
}

}  // namespace

void print_summary(std::FILE* out, const std::vector<ScenarioResult>& scenarios,
                   const EvalCounts& all, const std::vector<TargetResult>& targets) {
  for (const ScenarioResult& s : scenarios) {
    fmt::print(out, "scenario {}: {:.1f} s wall (render {:.1f} s, aid {:.1f} s)\n", s.name,
               s.wall_s, s.render_s, s.aid_s);
    print_counts(out, s.counts, true);
  }
  if (scenarios.size() > 1) {
    fmt::print(out, "all {} scenarios:\n", scenarios.size());
    print_counts(out, all, false);
  }
  fmt::print(out, "targets:\n");
  for (const TargetResult& t : targets) {
    fmt::print(out, "  {:<42} {:>12}  {:<28} {}\n", t.name, t.goal, t.measured,
               !t.has_data ? "NO DATA" : (t.pass ? "PASS" : "MISS"));
  }
}

namespace {

nlohmann::ordered_json counts_json(const EvalCounts& c) {
  nlohmann::ordered_json j;
  j["frames"] = c.frames;
  j["seconds"] = c.seconds;
  j["obstacle_free_seconds"] = c.free_seconds;
  static constexpr std::array<const char*, 3> kRegion{"left", "centre", "right"};
  for (std::size_t i = 0; i < 3; ++i) {
    const Confusion& r = c.regions[i];
    j["regions"][kRegion[i]] = {{"precision", jnum(r.precision())},
                                {"recall", jnum(r.recall())},
                                {"tp", r.tp},
                                {"fp", r.fp},
                                {"fn", r.fn},
                                {"tn", r.tn}};
  }
  nlohmann::ordered_json standing = nlohmann::ordered_json::array();
  for (std::size_t h = 0; h < kHeightBins; ++h)
    for (std::size_t d = 0; d < kDistanceBins; ++d)
      if (c.standing[h][d].total > 0) {
        nlohmann::ordered_json e = jrate(c.standing[h][d]);
        e["height"] = bin_name(h, kHeightEdges, " m");
        e["distance"] = bin_name(d, kDistanceEdges, " m");
        standing.push_back(e);
      }
  j["standing"] = standing;
  j["hanging"] = jbins(c.hanging, kClearanceEdges, "clearance");
  j["dropoff"] = jbins(c.dropoff, kDepthEdges, "depth");
  j["standing_020_1to3"] = jrate(c.standing_020_1to3);
  j["standing_010_1to3"] = jrate(c.standing_010_1to3);
  j["hanging_150"] = jrate(c.hanging_150);
  j["motor_turn_ons"] = c.turn_ons;
  j["false_alarms"] = c.false_alarms;
  j["false_alarms_obstacle_free"] = c.false_alarms_free;
  j["false_alarms_per_minute"] = jnum(false_alarms_per_minute(c));
  {
    static constexpr std::array<const char*, 3> kNames{"left", "centre", "right"};
    const double free_min = c.free_seconds / 60.0;
    nlohmann::ordered_json on;
    for (std::size_t i = 0; i < 3; ++i) {
      on[kNames[i]] = {
          {"motor_on_share", jnum(share(c.free_motor_frames[i], c.free_frames))},
          {"motor_on_frames", c.free_motor_frames[i]},
          {"false_turn_ons", c.false_alarms_free_region[i]},
          {"false_turn_ons_per_minute",
           free_min > 0 ? jnum(static_cast<double>(c.false_alarms_free_region[i]) / free_min)
                        : nullptr}};
    }
    on["any_motor_on_share"] = jnum(share(c.free_any_motor_frames, c.free_frames));
    on["all_motors_on_share"] = jnum(share(c.free_all_motor_frames, c.free_frames));
    on["frames"] = c.free_frames;
    j["obstacle_free"] = on;
    nlohmann::ordered_json cue;
    cue["definition"] = "time under the cannot-see cue (Decision::cannot_see)";
    cue["frames"] = c.cannot_see_frames;
    cue["share"] = jnum(share(c.cannot_see_frames, c.frames));
    cue["obstacle_free_frames"] = c.cannot_see_free_frames;
    cue["obstacle_free_share"] = jnum(share(c.cannot_see_free_frames, c.free_frames));
    for (std::size_t i = 0; i < 3; ++i) {
      cue[kNames[i]] = {
          {"frames", c.cannot_see_region_frames[i]},
          {"share", jnum(share(c.cannot_see_region_frames[i], c.frames))},
          {"obstacle_free_share", jnum(share(c.cannot_see_free_region_frames[i], c.free_frames))}};
    }
    cue["messages"] = c.cannot_see_messages;
    cue["all_three_without_cause_frames"] = c.all_three_without_cause_frames;
    cue["nominal_line_frames"] = c.ground_nominal_frames;
    cue["previous_line_frames"] = c.ground_previous_frames;
    cue["ground_not_visible_walks"] = c.unseen_walks;
    j["cannot_see"] = cue;
    j["free_walk_frames"] = c.free_walk_frames;
    const VisibilityStats v = visibility_stats(c);
    j["visibility"] = {
        {"objects", v.ratios.size()},
        {"median_ratio", jnum(median(v.ratios))},
        {"worst_ratio",
         jnum(v.ratios.empty() ? kNaN : *std::min_element(v.ratios.begin(), v.ratios.end()))},
        {"at_90_percent", v.at_90},
        {"standing_020", v.tall_population},
        {"standing_020_at_2m", v.tall_at_2m}};
  }
  j["pole_1to3"] = jrate(c.pole_1to3);
  j["free_walk_seconds"] = c.free_walk_seconds;
  j["false_alarms_free_walk"] = c.false_alarms_free_walk;
  nlohmann::ordered_json warnings = nlohmann::ordered_json::array();
  for (const Warning& w : c.warnings) {
    warnings.push_back({{"scenario", w.scenario},
                        {"object", w.object},
                        {"kind", w.kind},
                        {"hanging", w.hanging},
                        {"dropoff", w.dropoff},
                        {"height_m", w.height_m},
                        {"entry_t_s", w.entry_t_s},
                        {"entry_distance_m", w.entry_distance_m},
                        {"signalled", w.signalled},
                        {"warning_s", w.signalled ? jnum(w.warning_s) : nullptr},
                        {"warning_m", w.signalled ? jnum(w.warning_m) : nullptr},
                        {"signal_distance_m", w.signalled ? jnum(w.signal_distance_m) : nullptr},
                        {"closest_m", w.closest_m},
                        {"visibility_m", w.visibility_m},
                        {"visibility_rows_m", w.visibility_rows_m},
                        {"visibility_disparity_m", w.visibility_disparity_m},
                        {"warning_over_visibility", jnum(visibility_ratio(w))}});
  }
  j["warnings"] = warnings;
  j["ground_line_error_px"] = {{"median", jnum(median(c.ground_error_px))},
                               {"mean", jnum(mean(c.ground_error_px))},
                               {"p95", jnum(quantile(c.ground_error_px, 0.95))},
                               {"frames", c.ground_error_px.size()},
                               {"nominal_frames", c.ground_nominal_frames}};
  const std::vector<double> measured = speech_errors(c, false), spoken = speech_errors(c, true);
  long repeats = 0, noise = 0, within = 0;
  for (const SpeechSample& m : c.speech) {
    repeats += m.repeat ? 1 : 0, noise += m.noise_repeat, within += m.within_rounding;
  }
  j["centre_distance"] = {{"error_median_m", jnum(median(c.distance_error_m))},
                          {"error_p90_m", jnum(quantile(c.distance_error_m, 0.9))},
                          {"frames", c.distance_error_m.size()},
                          {"frames_without_truth", c.distance_without_truth}};
  j["speech"] = {{"messages", c.speech.size()},
                 {"measured_error_median_m", jnum(median(measured))},
                 {"spoken_error_median_m", jnum(median(spoken))},
                 {"spoken_within_rounding", within},
                 {"with_truth", spoken.size()},
                 {"repeats", repeats},
                 {"noise_repeats", noise}};
  // Each distance message: when, the aid's (filtered) distance, the spoken value and the truth.
  nlohmann::ordered_json messages = nlohmann::ordered_json::array();
  for (const SpeechSample& m : c.speech) {
    messages.push_back({{"t_s", m.t_s},
                        {"measured_m", m.measured_m},
                        {"spoken_m", m.spoken_m},
                        {"truth_m", m.truth_m ? jnum(*m.truth_m) : nlohmann::ordered_json()},
                        {"within_rounding", m.within_rounding},
                        {"repeat", m.repeat}});
  }
  j["speech"]["messages_detail"] = messages;
  j["disparity"] = {
      {"bad1", c.disparity_truth > 0 ? jnum(static_cast<double>(c.disparity_bad1) /
                                            static_cast<double>(c.disparity_truth))
                                     : nullptr},
      {"density", c.disparity_truth > 0 ? jnum(static_cast<double>(c.disparity_valid) /
                                               static_cast<double>(c.disparity_truth))
                                        : nullptr},
      {"truth_pixels", c.disparity_truth}};
  return j;
}

}  // namespace

std::string summary_json(const std::vector<ScenarioResult>& scenarios, const EvalCounts& all,
                         const std::vector<TargetResult>& targets, const std::string& engine) {
  nlohmann::ordered_json j;
  j["engine"] = engine;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const ScenarioResult& s : scenarios) {
    nlohmann::ordered_json e;
    e["name"] = s.name;
    e["wall_s"] = s.wall_s;
    e["render_s"] = s.render_s;
    e["aid_s"] = s.aid_s;
    e["counts"] = counts_json(s.counts);
    list.push_back(e);
  }
  j["scenarios"] = list;
  j["all"] = counts_json(all);
  nlohmann::ordered_json t = nlohmann::ordered_json::array();
  for (const TargetResult& x : targets) {
    t.push_back({{"name", x.name},
                 {"goal", x.goal},
                 {"value", x.has_data ? jnum(x.value) : nullptr},
                 {"measured", x.measured},
                 {"result", !x.has_data ? "no data" : (x.pass ? "pass" : "miss")}});
  }
  j["targets"] = t;
  return j.dump(2) + "\n";
}

}  // namespace glasses::eval

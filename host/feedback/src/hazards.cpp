// SPDX-License-Identifier: Apache-2.0
#include "glasses/feedback/hazards.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>

#include "glasses/stereo/error.hpp"
#include "map_access.hpp"

namespace glasses::feedback {
namespace {

using detail::scale;

constexpr std::uint8_t kNone = 0, kObstacleClass = 1, kDropOffClass = 2;

}  // namespace

bool hazard_plausible(const FeedbackConfig& config, const HazardBlob& blob) {
  return blob.pixels >= config.hazard_min_pixels && blob.width_m >= config.hazard_min_width_m &&
         blob.extent_m >= config.hazard_min_extent_m;
}

void HazardFinder::reserve_for(int cols, int rows) {
  if (cols <= reserved_cols_ && rows <= reserved_rows_) return;
  reserved_cols_ = std::max(cols, reserved_cols_);
  reserved_rows_ = std::max(rows, reserved_rows_);
  // At most one run per two columns and row (a run is followed by a gap or a class change).
  const auto runs =
      static_cast<std::size_t>(reserved_rows_) * static_cast<std::size_t>(reserved_cols_ / 2 + 1);
  runs_.reserve(runs);
  sum_of_root_.reserve(runs);
  sums_.reserve(runs);
  blobs_.reserve(kMaxBlobs);
}

int HazardFinder::find_root(int r) {
  while (runs_[static_cast<std::size_t>(r)].parent != r) {
    Run& run = runs_[static_cast<std::size_t>(r)];
    run.parent = runs_[static_cast<std::size_t>(run.parent)].parent;  // path halving
    r = run.parent;
  }
  return r;
}

bool HazardFinder::find(const FeedbackConfig& config, const ground::ObstacleMap& map) {
  runs_.clear();
  sum_of_root_.clear();
  sums_.clear();
  blobs_.clear();
  components_ = 0;
  const cv::Mat& labels = map.labels;
  detail::check_map(map);
  const cv::Mat& depth = map.depth_m;
  const bool have_depth = !depth.empty();
  const ground::CameraGeometry& cam = map.camera;
  if (!(cam.focal_px > 0) || (!have_depth && !(cam.height_m > 0))) return false;
  reserve_for(labels.cols, labels.rows);

  std::array<int, 3> rx0{}, rx1{}, ry0{}, ry1{};
  int bx0 = labels.cols, bx1 = 0, by0 = labels.rows, by1 = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const Region& r = config.regions[i];
    rx0[i] = scale(r.x0, labels.cols), rx1[i] = scale(r.x1, labels.cols);
    ry0[i] = scale(r.y0, labels.rows), ry1[i] = scale(r.y1, labels.rows);
    bx0 = std::min(bx0, rx0[i]), bx1 = std::max(bx1, rx1[i]);
    by0 = std::min(by0, ry0[i]), by1 = std::max(by1, ry1[i]);
  }
  const auto obstacle = static_cast<std::uint8_t>(ground::Label::kObstacle);
  const auto dropoff = static_cast<std::uint8_t>(ground::Label::kDropOff);
  const bool count_dropoff = config.dropoff_is_obstacle;
  const auto class_of = [&](std::uint8_t l) {
    return l == obstacle ? kObstacleClass : (count_dropoff && l == dropoff) ? kDropOffClass : kNone;
  };

  // Runs of one class per row, joined to the 8-connected runs of the row above (union-find).
  int prev_begin = 0, prev_end = 0;
  for (int v = by0; v < by1; ++v) {
    const std::uint8_t* l = labels.ptr<std::uint8_t>(v);
    const float* z = have_depth ? depth.ptr<float>(v) : nullptr;
    const int row_begin = static_cast<int>(runs_.size());
    int u = bx0;
    while (u < bx1) {
      const std::uint8_t cls = class_of(l[u]);
      if (cls == kNone) {
        ++u;
        continue;
      }
      Run run{v, u, u, cls, static_cast<int>(runs_.size()), 0, 0.0f, 0.0f, 0.0f};
      for (; u < bx1 && class_of(l[u]) == cls; ++u) {
        run.u1 = u;
        if (z != nullptr) {
          const float zu = z[u];
          if (zu > 0.0f && std::isfinite(zu)) {
            ++run.depth_pixels;
            run.sum_z += zu;
            run.sum_u_z += static_cast<float>(u) * zu;
            run.sum_v_z += static_cast<float>(v) * zu;
          }
        }
      }
      runs_.push_back(run);
      const int me = static_cast<int>(runs_.size()) - 1;
      for (int p = prev_begin; p < prev_end; ++p) {
        const Run& above = runs_[static_cast<std::size_t>(p)];
        if (above.u1 < run.u0 - 1) continue;
        if (above.u0 > run.u1 + 1) break;
        if (above.cls != cls) continue;
        const int a = find_root(p), b = find_root(me);
        if (a != b) runs_[static_cast<std::size_t>(std::max(a, b))].parent = std::min(a, b);
      }
    }
    prev_begin = row_begin;
    prev_end = static_cast<int>(runs_.size());
  }

  // Sums per component.
  sum_of_root_.assign(runs_.size(), -1);
  for (std::size_t k = 0; k < runs_.size(); ++k) {
    const Run& run = runs_[k];
    const auto root = static_cast<std::size_t>(find_root(static_cast<int>(k)));
    int& s_index = sum_of_root_[root];
    if (s_index < 0) {
      s_index = static_cast<int>(sums_.size());
      Sum s;
      s.root = static_cast<int>(root);
      s.blob.dropoff = run.cls == kDropOffClass;
      s.blob.u0 = run.u0, s.blob.u1 = run.u1, s.blob.v0 = run.v, s.blob.v1 = run.v;
      sums_.push_back(s);
    }
    Sum& s = sums_[static_cast<std::size_t>(s_index)];
    HazardBlob& b = s.blob;
    b.pixels += run.u1 - run.u0 + 1;
    b.depth_pixels += run.depth_pixels;
    b.u0 = std::min(b.u0, run.u0), b.u1 = std::max(b.u1, run.u1);
    b.v0 = std::min(b.v0, run.v), b.v1 = std::max(b.v1, run.v);
    s.sum_z += run.sum_z, s.sum_u_z += run.sum_u_z, s.sum_v_z += run.sum_v_z;
    for (std::size_t i = 0; i < 3; ++i) {
      if (run.v < ry0[i] || run.v >= ry1[i]) continue;
      const int lo = std::max(run.u0, rx0[i]), hi = std::min(run.u1, rx1[i] - 1);
      if (hi >= lo) b.region_pixels[i] += hi - lo + 1;
    }
  }
  components_ = static_cast<int>(sums_.size());

  // Size and place each component; keep the nearest kMaxBlobs plausible ones.
  const double f = cam.focal_px;
  const double cos_t = std::cos(cam.tilt_rad), sin_t = std::sin(cam.tilt_rad);
  for (Sum& s : sums_) {
    HazardBlob& b = s.blob;
    double z = 0, u_c = 0, v_c = 0;
    if (b.depth_pixels > 0 && s.sum_z > 0) {
      z = s.sum_z / b.depth_pixels;
      u_c = s.sum_u_z / s.sum_z;
      v_c = s.sum_v_z / s.sum_z;
    } else {
      // No depth (an invalid area labelled hazard): stand it on the ground at its lowest row.
      const double down = sin_t + (b.v1 - cam.cy) / f * cos_t;  // per unit depth
      if (!(cam.height_m > 0) || !(down > 1e-6)) continue;
      z = cam.height_m / down;
      u_c = 0.5 * (b.u0 + b.u1);
      v_c = 0.5 * (b.v0 + b.v1);
    }
    b.depth_m = z;
    b.width_m = (b.u1 - b.u0 + 1) * z / f;
    b.extent_m = (b.v1 - b.v0 + 1) * z / f;
    b.lateral_m = (u_c - cam.cx) * z / f;
    b.forward_m = z * (cos_t - (v_c - cam.cy) / f * sin_t);
    b.distance_m = std::hypot(b.lateral_m, b.forward_m);
    b.plausible = hazard_plausible(config, b);
    if (!b.plausible) continue;
    if (static_cast<int>(blobs_.size()) < kMaxBlobs) {
      blobs_.push_back(b);
      continue;
    }
    auto farthest = std::max_element(
        blobs_.begin(), blobs_.end(),
        [](const HazardBlob& x, const HazardBlob& y) { return x.distance_m < y.distance_m; });
    if (b.distance_m < farthest->distance_m) *farthest = b;
  }
  return true;
}

HazardTracker::HazardTracker(const FeedbackConfig& config)
    : confirm_hits_(config.hazard_confirm_hits),
      confirm_frames_(config.hazard_confirm_frames),
      min_pixels_(config.hazard_min_pixels),
      max_speed_mps_(config.hazard_max_speed_mps),
      disparity_error_px_(config.hazard_disparity_error_px) {}

void HazardTracker::reset() {
  tracks_.fill(Track{});
}

bool HazardTracker::confirmed(const Track& t) const {
  const std::uint32_t window =
      confirm_frames_ >= 32 ? ~0u : (std::uint32_t{1} << confirm_frames_) - 1u;
  return t.active && std::popcount(t.history & window) >= confirm_hits_;
}

double HazardTracker::gate_m(const Track& t, const HazardBlob& b, double dt_s,
                             const ground::CameraGeometry& camera) const {
  double gate = max_speed_mps_ * std::max(0.0, dt_s);
  const double fb = camera.focal_px * camera.baseline_m;
  if (fb > 0) {
    const double z = std::max(t.depth_m, b.depth_m);
    gate += z * z * disparity_error_px_ / fb;
  }
  return gate;
}

void HazardTracker::update(const std::vector<HazardBlob>& blobs, double t_ms,
                           const ground::CameraGeometry& camera) {
  const int n = std::min(static_cast<int>(blobs.size()), HazardFinder::kMaxBlobs);
  // Nearest components first: they pick their track before farther ones.
  std::array<int, HazardFinder::kMaxBlobs> order{};
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.begin() + n, [&](int a, int b) {
    return blobs[static_cast<std::size_t>(a)].distance_m <
           blobs[static_cast<std::size_t>(b)].distance_m;
  });
  for (Track& t : tracks_) t.seen_now = false;
  taken_.fill(false);
  for (int k = 0; k < n; ++k) {
    const int bi = order[static_cast<std::size_t>(k)];
    const HazardBlob& b = blobs[static_cast<std::size_t>(bi)];
    Track* best = nullptr;
    double best_d = 0;
    for (Track& t : tracks_) {
      if (!t.active || t.seen_now || t.dropoff != b.dropoff) continue;
      const double d = std::hypot(b.lateral_m - t.lateral_m, b.forward_m - t.forward_m);
      if (d > gate_m(t, b, (t_ms - t.last_seen_ms) / 1000.0, camera)) continue;
      if (best == nullptr || d < best_d) best = &t, best_d = d;
    }
    if (best == nullptr) continue;
    taken_[static_cast<std::size_t>(bi)] = true;
    best->seen_now = true;
    best->history = (best->history << 1) | 1u;
    best->last_seen_ms = t_ms;
    best->lateral_m = b.lateral_m, best->forward_m = b.forward_m, best->depth_m = b.depth_m;
    best->distance_m = b.distance_m, best->width_m = b.width_m;
    best->region_pixels = b.region_pixels;
  }
  // Tracks not seen: one frame older; gone when not seen within the window.
  const std::uint32_t window =
      confirm_frames_ >= 32 ? ~0u : (std::uint32_t{1} << confirm_frames_) - 1u;
  for (Track& t : tracks_) {
    if (!t.active || t.seen_now) continue;
    t.history <<= 1;
    if ((t.history & window) == 0) t.active = false;
  }
  // Components without a track start one: in a free slot, else in place of the weakest
  // unconfirmed track (a full tracker keeps its confirmed hazards).
  for (int k = 0; k < n; ++k) {
    const int bi = order[static_cast<std::size_t>(k)];
    if (taken_[static_cast<std::size_t>(bi)]) continue;
    Track* slot = nullptr;
    for (Track& t : tracks_) {
      if (!t.active) {
        slot = &t;
        break;
      }
    }
    if (slot == nullptr) {
      for (Track& t : tracks_) {
        if (t.seen_now || confirmed(t)) continue;
        if (slot == nullptr ||
            std::popcount(t.history & window) < std::popcount(slot->history & window)) {
          slot = &t;
        }
      }
    }
    if (slot == nullptr) break;  // every track confirmed or seen now: the nearest are kept
    const HazardBlob& b = blobs[static_cast<std::size_t>(bi)];
    Track& t = *slot;
    t = Track{};
    t.active = true;
    t.dropoff = b.dropoff;
    t.seen_now = true;
    t.history = 1u;
    t.last_seen_ms = t_ms;
    t.lateral_m = b.lateral_m, t.forward_m = b.forward_m, t.depth_m = b.depth_m;
    t.distance_m = b.distance_m, t.width_m = b.width_m;
    t.region_pixels = b.region_pixels;
    t.id = next_id_++;
  }
}

std::array<bool, 3> HazardTracker::region_alarms() const {
  std::array<bool, 3> out{};
  for (const Track& t : tracks_) {
    if (!confirmed(t)) continue;
    for (std::size_t i = 0; i < 3; ++i) out[i] = out[i] || t.region_pixels[i] >= min_pixels_;
  }
  return out;
}

}  // namespace glasses::feedback

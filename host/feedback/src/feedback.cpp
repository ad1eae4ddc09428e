// SPDX-License-Identifier: Apache-2.0
#include "glasses/feedback/feedback.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "glasses/stereo/error.hpp"

namespace glasses::feedback {
namespace {

int scale(double f, int n) {
  return std::clamp(static_cast<int>(std::floor(f * n)), 0, n);
}

}  // namespace

void count_regions(const FeedbackConfig& config, const ground::ObstacleMap& map,
                   std::array<RegionCounts, 3>& out) {
  const cv::Mat& labels = map.labels;
  if (labels.type() != CV_8UC1) {
    throw Error(
        fmt::format("feedback: obstacle map labels must be CV_8UC1, not type {}", labels.type()));
  }
  const cv::Mat& depth = map.depth_m;
  const bool have_depth = !depth.empty();
  if (have_depth && (depth.type() != CV_32FC1 || depth.size() != labels.size())) {
    throw Error(fmt::format("feedback: obstacle map depth must be empty or CV_32FC1 {}x{}",
                            labels.cols, labels.rows));
  }
  const auto obstacle = static_cast<std::uint8_t>(ground::Label::kObstacle);
  const auto dropoff = static_cast<std::uint8_t>(ground::Label::kDropOff);
  const auto outside = static_cast<std::uint8_t>(ground::Label::kOutside);
  const bool count_dropoff = config.dropoff_is_obstacle;
  for (std::size_t i = 0; i < 3; ++i) {
    const Region& r = config.regions[i];
    const int x0 = scale(r.x0, labels.cols), x1 = scale(r.x1, labels.cols);
    const int y0 = scale(r.y0, labels.rows), y1 = scale(r.y1, labels.rows);
    RegionCounts c;
    for (int y = y0; y < y1; ++y) {
      const std::uint8_t* l = labels.ptr<std::uint8_t>(y);
      const float* z = have_depth ? depth.ptr<float>(y) : nullptr;
      for (int x = x0; x < x1; ++x) {
        const std::uint8_t v = l[x];
        if (v == outside) continue;
        ++c.analysed;
        if (v == obstacle || (count_dropoff && v == dropoff)) {
          ++c.hazard;
          if (z != nullptr && z[x] > 0.0f && std::isfinite(z[x])) {
            ++c.with_depth;
            c.depth_sum += z[x];
          }
        }
      }
    }
    out[i] = c;
  }
}

bool Persistence::update(bool alarm) {
  if (alarm == state_) {
    run_ = 0;
    return state_;
  }
  ++run_;
  if (run_ >= (state_ ? off_frames_ : on_frames_)) {
    state_ = alarm;
    run_ = 0;
  }
  return state_;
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
      speech_(config) {}

Decision Feedback::update(const ground::ObstacleMap& map, double t_ms) {
  count_regions(config_, map, counts_);
  Decision d;
  for (std::size_t i = 0; i < 3; ++i) {
    d.fraction[i] = counts_[i].fraction();
    d.raw_alarm[i] = counts_[i].analysed > 0 && d.fraction[i] > config_.alarm_fraction;
    d.motors[i] = persistence_[i].update(d.raw_alarm[i]);
  }
  const RegionCounts& c = counts_[kCentre];
  if (c.with_depth >= config_.distance_min_pixels) {
    d.center_distance_m = c.depth_sum / c.with_depth;
  }
  d.speech = speech_.update(d.motors[kCentre], d.center_distance_m, t_ms);
  return d;
}

void Feedback::reset() {
  for (Persistence& p : persistence_) p.reset();
  speech_.reset();
}

}  // namespace glasses::feedback

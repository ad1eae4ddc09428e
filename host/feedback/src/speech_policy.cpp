// SPDX-License-Identifier: Apache-2.0
#include "glasses/feedback/speech_policy.hpp"

#include <fmt/format.h>

#include <cmath>

namespace glasses::feedback {

SpeechPolicy::SpeechPolicy(const FeedbackConfig& config)
    : phrase_(config.phrase),
      phrase_one_(config.phrase_one),
      resolution_m_(config.speech_resolution_m),
      change_m_(config.speech_change_m),
      rearm_ms_(config.speech_rearm_ms) {}

void SpeechPolicy::reset() {
  new_episode_ = true;
  alarm_seen_ = false;
  last_alarm_ms_ = 0.0;
  last_spoken_m_ = 0.0;
}

double SpeechPolicy::spoken_value(double distance_m) const {
  const double steps = std::floor(distance_m / resolution_m_ + 0.5);
  return std::max(steps, 1.0) * resolution_m_;
}

std::string SpeechPolicy::message(double distance_m) const {
  const double v = spoken_value(distance_m);
  const double whole = std::round(v);
  const std::string number = std::fabs(v - whole) < 1e-9
                                 ? fmt::format("{}", static_cast<long>(whole))
                                 : fmt::format("{:.1f}", v);
  const std::string& phrase = std::fabs(v - 1.0) < 1e-9 ? phrase_one_ : phrase_;
  std::string out = phrase;
  const std::size_t p = out.find("{}");
  if (p != std::string::npos) out.replace(p, 2, number);
  return out;
}

std::optional<std::string> SpeechPolicy::update(bool centre_alarm, std::optional<double> distance_m,
                                                double t_ms) {
  if (!centre_alarm) return std::nullopt;
  // A centre alarm after a long enough quiet spell is a new obstacle.
  if (episode_starts(centre_alarm, t_ms)) new_episode_ = true;
  alarm_seen_ = true;
  last_alarm_ms_ = t_ms;
  if (!distance_m) return std::nullopt;  // the episode's first message waits for a distance
  const double d = *distance_m;
  if (!new_episode_ && std::fabs(d - last_spoken_m_) < change_m_) return std::nullopt;
  new_episode_ = false;
  last_spoken_m_ = d;
  return message(d);
}

}  // namespace glasses::feedback

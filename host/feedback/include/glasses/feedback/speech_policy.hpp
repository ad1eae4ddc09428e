// SPDX-License-Identifier: Apache-2.0
// When to speak the centre distance (docs/feedback.md, "Speech rules"). Pure: no audio, no clock.
#pragma once

#include <optional>
#include <string>

#include "glasses/feedback/config.hpp"

namespace glasses::feedback {

class SpeechPolicy {
 public:
  explicit SpeechPolicy(const FeedbackConfig& config);

  /// One frame: whether the centre motor alarms, the centre distance if known, the frame time.
  /// Returns the message to speak now, if any.
  std::optional<std::string> update(bool centre_alarm, std::optional<double> distance_m,
                                    double t_ms);
  /// Whether a frame with this centre alarm at t_ms starts a new centre-alarm episode (the first
  /// alarm, or one after speech_rearm_ms without any): what update() would decide, without
  /// changing the state.
  [[nodiscard]] bool episode_starts(bool centre_alarm, double t_ms) const {
    return centre_alarm && (!alarm_seen_ || t_ms - last_alarm_ms_ >= rearm_ms_);
  }
  /// The distance rounded as spoken (a multiple of the resolution, half up, at least one step).
  [[nodiscard]] double spoken_value(double distance_m) const;
  /// The message for a distance, e.g. "Obstacle, 2 metres".
  [[nodiscard]] std::string message(double distance_m) const;
  void reset();

 private:
  std::string phrase_;
  std::string phrase_one_;
  double resolution_m_;
  double change_m_;
  double rearm_ms_;
  bool new_episode_ = true;  ///< the next known distance is spoken whatever its value
  bool alarm_seen_ = false;
  double last_alarm_ms_ = 0.0;  ///< time of the last frame with a centre alarm
  double last_spoken_m_ = 0.0;  ///< measured (unrounded) distance of the last message
};

}  // namespace glasses::feedback

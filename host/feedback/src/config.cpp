// SPDX-License-Identifier: Apache-2.0
#include "glasses/feedback/config.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace glasses::feedback {
namespace {

constexpr std::array<std::string_view, 3> kRegionKeys = {"region.left", "region.centre",
                                                         "region.right"};

int count_placeholders(const std::string& s) {
  int n = 0;
  for (std::size_t p = s.find("{}"); p != std::string::npos; p = s.find("{}", p + 2)) ++n;
  return n;
}

bool parse_double(std::string_view text, double& out) {
  // std::from_chars for double is not in GCC 12's libstdc++ for all targets; use strtod on a copy.
  const std::string s(text);
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(out);
}

bool parse_int(std::string_view text, int& out) {
  const char* end = text.data() + text.size();
  auto [p, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && p == end;
}

}  // namespace

std::string FeedbackConfig::validate() const {
  for (int i = 0; i < 3; ++i) {
    const Region& r = regions[static_cast<std::size_t>(i)];
    const bool ok =
        r.x0 >= 0.0 && r.y0 >= 0.0 && r.x1 <= 1.0 && r.y1 <= 1.0 && r.x0 < r.x1 && r.y0 < r.y1;
    if (!ok) {
      return fmt::format("{} must satisfy 0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1, not {},{},{},{}",
                         kRegionKeys[static_cast<std::size_t>(i)], r.x0, r.y0, r.x1, r.y1);
    }
  }
  if (!(alarm_fraction >= 0.0 && alarm_fraction < 1.0)) {
    return fmt::format("alarm_fraction must be in [0, 1), not {}", alarm_fraction);
  }
  if (!(alarm_reference_top >= 0.0 && alarm_reference_top < 1.0)) {
    return fmt::format("alarm_reference_top must be in [0, 1), not {}", alarm_reference_top);
  }
  if (!(alarm_fraction_far >= 0.0 && alarm_fraction_far < 1.0)) {
    return fmt::format("alarm_fraction_far must be in [0, 1), not {}", alarm_fraction_far);
  }
  if (on_frames < 1 || on_frames > 100) {
    return fmt::format("on_frames must be in 1..100, not {}", on_frames);
  }
  if (off_frames < 1 || off_frames > 100) {
    return fmt::format("off_frames must be in 1..100, not {}", off_frames);
  }
  if (!(unknown_fraction > 0.0 && unknown_fraction <= 1.0)) {
    return fmt::format("unknown_fraction must be in (0, 1], not {}", unknown_fraction);
  }
  if (cannot_see_on_frames < 1 || cannot_see_on_frames > 100) {
    return fmt::format("cannot_see_on_frames must be in 1..100, not {}", cannot_see_on_frames);
  }
  if (cannot_see_off_frames < 1 || cannot_see_off_frames > 100) {
    return fmt::format("cannot_see_off_frames must be in 1..100, not {}", cannot_see_off_frames);
  }
  if (cannot_see_alarm_on_frames < 1 || cannot_see_alarm_on_frames > 100) {
    return fmt::format("cannot_see_alarm_on_frames must be in 1..100, not {}",
                       cannot_see_alarm_on_frames);
  }
  if (cannot_see_phrase.empty()) return "speech.cannot_see must not be empty";
  if (!(cannot_see_rearm_ms >= 100.0 && cannot_see_rearm_ms <= 600000.0)) {
    return fmt::format("speech.cannot_see_rearm_ms must be in [100, 600000], not {}",
                       cannot_see_rearm_ms);
  }
  if (hazard_rule != "fraction" && hazard_rule != "metric" && hazard_rule != "both") {
    return fmt::format("hazard.rule must be fraction, metric or both, not '{}'", hazard_rule);
  }
  if (hazard_min_pixels < 1 || hazard_min_pixels > 10000) {
    return fmt::format("hazard.min_pixels must be in 1..10000, not {}", hazard_min_pixels);
  }
  if (!(hazard_min_width_m >= 0.0 && hazard_min_width_m <= 2.0)) {
    return fmt::format("hazard.min_width_m must be in [0, 2], not {}", hazard_min_width_m);
  }
  if (!(hazard_min_extent_m >= 0.0 && hazard_min_extent_m <= 2.0)) {
    return fmt::format("hazard.min_extent_m must be in [0, 2], not {}", hazard_min_extent_m);
  }
  if (hazard_confirm_frames < 1 || hazard_confirm_frames > 31) {
    return fmt::format("hazard.confirm_frames must be in 1..31, not {}", hazard_confirm_frames);
  }
  if (hazard_confirm_hits < 1 || hazard_confirm_hits > hazard_confirm_frames) {
    return fmt::format("hazard.confirm_hits must be in 1..hazard.confirm_frames ({}), not {}",
                       hazard_confirm_frames, hazard_confirm_hits);
  }
  if (!(hazard_max_speed_mps > 0.0 && hazard_max_speed_mps <= 50.0)) {
    return fmt::format("hazard.max_speed_mps must be in (0, 50], not {}", hazard_max_speed_mps);
  }
  if (!(hazard_disparity_error_px >= 0.0 && hazard_disparity_error_px <= 10.0)) {
    return fmt::format("hazard.disparity_error_px must be in [0, 10], not {}",
                       hazard_disparity_error_px);
  }
  if (distance_min_pixels < 1) {
    return fmt::format("distance_min_pixels must be >= 1, not {}", distance_min_pixels);
  }
  if (!(distance_percentile > 0.0 && distance_percentile <= 0.5)) {
    return fmt::format("distance_percentile must be in (0, 0.5], not {}", distance_percentile);
  }
  if (distance_filter_frames < 1 || distance_filter_frames > 15) {
    return fmt::format("distance_filter_frames must be in 1..15, not {}", distance_filter_frames);
  }
  if (count_placeholders(phrase) != 1) {
    return fmt::format("speech.phrase must contain exactly one {{}}, not \"{}\"", phrase);
  }
  if (count_placeholders(phrase_one) != 1) {
    return fmt::format("speech.phrase_one must contain exactly one {{}}, not \"{}\"", phrase_one);
  }
  if (voice.empty()) return "speech.voice must not be empty";
  if (!(speech_resolution_m >= 0.1 && speech_resolution_m <= 10.0)) {
    return fmt::format("speech.resolution_m must be in [0.1, 10], not {}", speech_resolution_m);
  }
  if (!(speech_change_m > 0.0 && speech_change_m <= 100.0)) {
    return fmt::format("speech.change_m must be in (0, 100], not {}", speech_change_m);
  }
  if (!(speech_rearm_ms >= 100.0 && speech_rearm_ms <= 600000.0)) {
    return fmt::format("speech.rearm_ms must be in [100, 600000], not {}", speech_rearm_ms);
  }
  return {};
}

const std::array<std::string_view, 37>& FeedbackConfig::keys() {
  static const std::array<std::string_view, 37> k = {"region.left",
                                                     "region.centre",
                                                     "region.right",
                                                     "alarm_fraction",
                                                     "alarm_reference_top",
                                                     "alarm_fraction_far",
                                                     "dropoff_is_obstacle",
                                                     "on_frames",
                                                     "off_frames",
                                                     "distance_min_pixels",
                                                     "speech.phrase",
                                                     "speech.phrase_one",
                                                     "speech.voice",
                                                     "speech.resolution_m",
                                                     "speech.change_m",
                                                     "speech.rearm_ms",
                                                     "persistence_frames",
                                                     "speech.waiting",
                                                     "speech.camera_lost",
                                                     "speech.camera_back",
                                                     "speech.nominal_calibration",
                                                     "distance_percentile",
                                                     "distance_filter_frames",
                                                     "unknown_fraction",
                                                     "cannot_see_on_frames",
                                                     "cannot_see_off_frames",
                                                     "cannot_see_alarm_on_frames",
                                                     "speech.cannot_see",
                                                     "speech.cannot_see_rearm_ms",
                                                     "hazard.min_pixels",
                                                     "hazard.min_width_m",
                                                     "hazard.min_extent_m",
                                                     "hazard.confirm_hits",
                                                     "hazard.confirm_frames",
                                                     "hazard.max_speed_mps",
                                                     "hazard.disparity_error_px",
                                                     "hazard.rule"};
  return k;
}

std::string FeedbackConfig::set(std::string_view key, std::string_view value) {
  const auto bad = [&](std::string_view what) {
    return fmt::format("{}: expected {}, not \"{}\"", key, what, value);
  };
  for (std::size_t i = 0; i < 3; ++i) {
    if (key != kRegionKeys[i]) continue;
    double v[4];
    std::size_t start = 0;
    for (int k = 0; k < 4; ++k) {
      const std::size_t comma = value.find(',', start);
      const bool last = k == 3;
      if (last != (comma == std::string_view::npos)) return bad("x0,y0,x1,y1");
      const std::string_view part =
          value.substr(start, last ? std::string_view::npos : comma - start);
      if (!parse_double(part, v[k])) return bad("x0,y0,x1,y1");
      start = comma + 1;
    }
    regions[i] = {v[0], v[1], v[2], v[3]};
    return {};
  }
  double d = 0.0;
  int n = 0;
  if (key == "alarm_fraction") {
    if (!parse_double(value, d)) return bad("a number");
    alarm_fraction = d;
  } else if (key == "alarm_reference_top") {
    if (!parse_double(value, d)) return bad("a number");
    alarm_reference_top = d;
  } else if (key == "alarm_fraction_far") {
    if (!parse_double(value, d)) return bad("a number");
    alarm_fraction_far = d;
  } else if (key == "dropoff_is_obstacle") {
    if (value == "true" || value == "1") {
      dropoff_is_obstacle = true;
    } else if (value == "false" || value == "0") {
      dropoff_is_obstacle = false;
    } else {
      return bad("true or false");
    }
  } else if (key == "unknown_fraction") {
    if (!parse_double(value, d)) return bad("a number");
    unknown_fraction = d;
  } else if (key == "cannot_see_on_frames" || key == "cannot_see_off_frames") {
    if (!parse_int(value, n)) return bad("an integer");
    (key == "cannot_see_on_frames" ? cannot_see_on_frames : cannot_see_off_frames) = n;
  } else if (key == "cannot_see_alarm_on_frames") {
    if (!parse_int(value, n)) return bad("an integer");
    cannot_see_alarm_on_frames = n;
  } else if (key == "hazard.rule") {
    hazard_rule = value;
  } else if (key == "speech.cannot_see") {
    cannot_see_phrase = value;
  } else if (key == "speech.cannot_see_rearm_ms") {
    if (!parse_double(value, d)) return bad("a number");
    cannot_see_rearm_ms = d;
  } else if (key == "hazard.min_width_m" || key == "hazard.min_extent_m" ||
             key == "hazard.max_speed_mps" || key == "hazard.disparity_error_px") {
    if (!parse_double(value, d)) return bad("a number");
    if (key == "hazard.min_width_m") hazard_min_width_m = d;
    if (key == "hazard.min_extent_m") hazard_min_extent_m = d;
    if (key == "hazard.max_speed_mps") hazard_max_speed_mps = d;
    if (key == "hazard.disparity_error_px") hazard_disparity_error_px = d;
  } else if (key == "hazard.min_pixels" || key == "hazard.confirm_hits" ||
             key == "hazard.confirm_frames") {
    if (!parse_int(value, n)) return bad("an integer");
    if (key == "hazard.min_pixels") hazard_min_pixels = n;
    if (key == "hazard.confirm_hits") hazard_confirm_hits = n;
    if (key == "hazard.confirm_frames") hazard_confirm_frames = n;
  } else if (key == "distance_percentile") {
    if (!parse_double(value, d)) return bad("a number");
    distance_percentile = d;
  } else if (key == "on_frames" || key == "off_frames" || key == "distance_min_pixels" ||
             key == "persistence_frames" || key == "distance_filter_frames") {
    if (!parse_int(value, n)) return bad("an integer");
    if (key == "distance_filter_frames") distance_filter_frames = n;
    if (key == "on_frames") on_frames = n;
    if (key == "off_frames") off_frames = n;
    if (key == "distance_min_pixels") distance_min_pixels = n;
    if (key == "persistence_frames") on_frames = off_frames = n;
  } else if (key == "speech.phrase") {
    phrase = value;
  } else if (key == "speech.phrase_one") {
    phrase_one = value;
  } else if (key == "speech.voice") {
    voice = value;
  } else if (key == "speech.waiting") {
    waiting_phrase = value;
  } else if (key == "speech.camera_lost") {
    camera_lost_phrase = value;
  } else if (key == "speech.camera_back") {
    camera_back_phrase = value;
  } else if (key == "speech.nominal_calibration") {
    nominal_calibration_phrase = value;
  } else if (key == "speech.resolution_m" || key == "speech.change_m" || key == "speech.rearm_ms") {
    if (!parse_double(value, d)) return bad("a number");
    if (key == "speech.resolution_m") speech_resolution_m = d;
    if (key == "speech.change_m") speech_change_m = d;
    if (key == "speech.rearm_ms") speech_rearm_ms = d;
  } else {
    return fmt::format("unknown feedback key \"{}\"", key);
  }
  return {};
}

}  // namespace glasses::feedback

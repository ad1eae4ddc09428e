// SPDX-License-Identifier: Apache-2.0
#include "aid.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "annotate.hpp"
#include "colorize.hpp"
#include "glasses/calib/rect_build.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::app {
namespace {

const RunConfig& checked(const RunConfig& config) {
  const std::string issue = config.validate();
  if (!issue.empty()) throw Error(issue);
  return config;
}

ground::CameraGeometry checked_geometry(const calib::StereoCalibration& calibration) {
  const ground::CameraGeometry g = geometry_from(calibration.geometry());
  g.validate();
  return g;
}

}  // namespace

ground::CameraGeometry geometry_from(const calib::RectifiedGeometry& g) {
  ground::CameraGeometry c;
  c.focal_px = g.f;
  c.cx = g.cx;
  c.cy = g.cy;
  c.baseline_m = g.baseline_m;
  c.height_m = g.mount_height_m;
  c.tilt_rad = g.mount_tilt_deg * std::numbers::pi / 180.0;
  c.width = g.width;
  c.height = g.height;
  return c;
}

Aid::Aid(const RunConfig& config, const calib::StereoCalibration& calibration,
         const AidOptions& options)
    : config_(checked(config)),
      geometry_(checked_geometry(calibration)),
      detector_(geometry_, config_.ground),
      feedback_(config_.feedback) {
  if (options.threads < 1)
    throw Error(fmt::format("--threads must be >= 1, not {}", options.threads));
  if (options.stereo) {
    stereo::EngineOptions o;
    o.config = config_.stereo;
    o.config.width = geometry_.width;
    o.config.height = geometry_.height;
    o.threads = options.threads;
    if (!options.rectified) {
      o.rect = std::make_shared<const stereo::RectTable>(calib::build_rect_table(calibration, 4));
    }
    engine_ = stereo::make_engine(options.engine, o);
  }
}

Aid::~Aid() = default;

const AidStep& Aid::process_stereo(const cv::Mat& left, const cv::Mat& right, double t_ms) {
  if (!engine_) throw Error("the aid was set up for disparity frames, not stereo pairs");
  engine_->compute(left, right, disparity_);
  return process_disparity(disparity_, t_ms);
}

const AidStep& Aid::process_disparity(const cv::Mat& words, double t_ms) {
  step_.ground = &detector_.process(words, map_);
  step_.decision = feedback_.update(map_, t_ms);
  step_.words = &words;
  return step_;
}

void Aid::annotate(const cv::Mat& left, cv::Mat& out) {
  if (engine_) {
    picture_ = left;
  } else {
    const cv::Mat& w = *step_.words;
    picture_ = colorize_disparity(w, config_.stereo.disparities,
                                  std::nullopt)(cv::Rect(0, 0, w.cols, w.rows));
  }
  Annotation an;
  an.motors = step_.decision.motors;
  an.center_distance_m = step_.decision.center_distance_m;
  an.roll_deg = step_.ground->roll_deg;
  an.ground_source = ground::to_string(step_.ground->source);
  annotate_frame(picture_, map_, config_.feedback, an, out);
}

void write_log_line(std::ostream& log, int frame, double t_ms, const AidStep& step,
                    double latency_ms, std::size_t dropped, const std::string& file) {
  const ground::GroundResult& g = *step.ground;
  const feedback::Decision& d = step.decision;
  nlohmann::ordered_json j;
  j["frame"] = frame;
  j["t_ms"] = t_ms;
  j["ground"] = {{"found", g.found},
                 {"a", g.a},
                 {"b", g.b},
                 {"roll_deg", g.roll_deg},
                 {"source", ground::to_string(g.source)},
                 {"inliers", g.inlier_ratio}};
  j["motors"] = {{"left", d.motors[0]}, {"center", d.motors[1]}, {"right", d.motors[2]}};
  j["cannot_see"] = {
      {"left", d.cannot_see[0]}, {"center", d.cannot_see[1]}, {"right", d.cannot_see[2]}};
  j["center_distance_m"] = d.center_distance_m ? nlohmann::ordered_json(*d.center_distance_m)
                                               : nlohmann::ordered_json(nullptr);
  j["speech"] = d.speech ? nlohmann::ordered_json(*d.speech) : nlohmann::ordered_json(nullptr);
  j["latency_ms"] = latency_ms;
  j["dropped"] = dropped;
  j["file"] = file;
  log << j.dump() << '\n';
  log.flush();
}

}  // namespace glasses::app

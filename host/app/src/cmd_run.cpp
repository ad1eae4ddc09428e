// SPDX-License-Identifier: Apache-2.0
// `glasses run`: the device's main program. Frames come from a source (disparity or stereo folders,
// cameras), pass a bounded queue, the stereo engine (stereo sources), the ground detector and the
// feedback stage, and drive the haptic link and the speech output; one JSON line per frame.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "annotate.hpp"
#include "colorize.hpp"
#include "commands.hpp"
#include "frame_queue.hpp"
#include "frame_source.hpp"
#include "glasses/calib/calibration.hpp"
#include "glasses/calib/dev.hpp"
#include "glasses/calib/rect_build.hpp"
#include "glasses/feedback/audio.hpp"
#include "glasses/feedback/feedback.hpp"
#include "glasses/feedback/haptic_link.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/stereo/engine.hpp"
#include "glasses/stereo/error.hpp"
#include "run_config.hpp"

namespace glasses::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) {
  g_stop = true;
}

double now_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct RunArgs {
  std::string source, calib, engine = "fast", haptic = "none", audio = "none", log, video, config;
  int threads = 1;
  int max_frames = 0;
  bool realtime = false;
};

/// Writes the annotated video to a temporary file and moves it into place when complete.
class VideoOut {
 public:
  explicit VideoOut(std::string path) : path_(std::move(path)) {
    const std::filesystem::path p(path_);
    temp_ = (p.parent_path() / (p.stem().string() + ".partial" + p.extension().string())).string();
  }
  ~VideoOut() {
    if (writer_.isOpened()) {
      writer_.release();
      std::error_code ec;
      std::filesystem::remove(temp_, ec);
    }
  }
  void write(const cv::Mat& frame, double fps) {
    if (!writer_.isOpened()) {
      const std::string ext = std::filesystem::path(path_).extension().string();
      const int fourcc = ext == ".avi" ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                       : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
      if (!writer_.open(temp_, fourcc, fps, frame.size(), true)) {
        throw Error(fmt::format("--video '{}' cannot be written (try a .avi file)", path_));
      }
    }
    writer_.write(frame);
  }
  void finish() {
    if (!writer_.isOpened()) return;
    writer_.release();
    std::error_code ec;
    std::filesystem::rename(temp_, path_, ec);
    if (ec) throw Error(fmt::format("cannot move the video into '{}'", path_));
  }

 private:
  std::string path_, temp_;
  cv::VideoWriter writer_;
};

ground::CameraGeometry geometry_from(const calib::RectifiedGeometry& g) {
  ground::CameraGeometry c;
  c.focal_px = g.f;
  c.cx = g.cx;
  c.cy = g.cy;
  c.baseline_m = g.baseline_m;
  c.height_m = g.mount_height_m;
  c.tilt_rad = g.mount_tilt_deg * CV_PI / 180.0;
  c.width = g.width;
  c.height = g.height;
  return c;
}

int run_aid(const RunArgs& a) {
  RunConfig config;
  if (!a.config.empty()) load_run_config(a.config, config);
  if (a.threads < 1) throw Error(fmt::format("--threads must be >= 1, not {}", a.threads));
  const calib::StereoCalibration calibration = calib::load_calibration_or_rectify(a.calib);
  const calib::RectifiedGeometry rg = calibration.geometry();
  const ground::CameraGeometry geometry = geometry_from(rg);
  geometry.validate();

  std::unique_ptr<FrameSource> source = open_frame_source(a.source, config.fps);
  const cv::Size size = source->size();
  if (size.width != rg.width || size.height != rg.height) {
    throw Error(fmt::format("the source gives {}x{} frames but the calibration is for {}x{}",
                            size.width, size.height, rg.width, rg.height));
  }
  std::unique_ptr<stereo::Engine> engine;
  if (source->stereo()) {
    stereo::EngineOptions o;
    o.config = config.stereo;
    o.config.width = size.width;
    o.config.height = size.height;
    o.threads = a.threads;
    o.rect = std::make_shared<const stereo::RectTable>(calib::build_rect_table(calibration, 4));
    engine = stereo::make_engine(a.engine, o);
  }
  ground::GroundDetector detector(geometry, config.ground);
  feedback::Feedback feedback(config.feedback);
  std::unique_ptr<feedback::AudioOutput> audio =
      feedback::make_audio_output(a.audio, config.feedback.voice);
  std::unique_ptr<feedback::HapticLink> haptic = feedback::make_haptic_link(a.haptic);

  std::ofstream log;
  if (!a.log.empty()) {
    log.open(a.log, std::ios::trunc);
    if (!log) throw Error(fmt::format("--log '{}' cannot be written", a.log));
  }
  std::optional<VideoOut> video;
  if (!a.video.empty()) video.emplace(a.video);

  g_stop = false;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  FrameQueue<Frame> queue(static_cast<std::size_t>(config.queue_frames),
                          source->live() || a.realtime);
  std::thread producer([&] {
    const double start = now_ms();
    Frame f;
    int produced = 0;
    while (!g_stop && (a.max_frames == 0 || produced < a.max_frames) && source->next(f)) {
      if (a.realtime && !source->live()) {
        const double due = start + f.t_ms;
        const double wait = due - now_ms();
        if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(wait));
      }
      f.arrival_ms = now_ms();
      ++produced;
      if (!queue.push(std::move(f))) break;
    }
    queue.close();
  });

  ground::ObstacleMap map;
  cv::Mat disparity, picture, annotated;
  std::size_t bad_frames = 0;
  int processed = 0;
  std::vector<double> latencies;
  std::array<int, 3> motor_frames{};
  std::string failure;
  try {
    for (;;) {
      // Wake at least every 50 ms so the haptic link repeats its state (a packet at least every
      // 100 ms) even while the source gives no frames.
      bool timed_out = false;
      std::optional<Frame> item = queue.pop_for(std::chrono::milliseconds(50), timed_out);
      haptic->tick();
      if (timed_out) continue;
      if (!item) break;
      Frame& f = *item;
      if (!f.error.empty()) {
        ++bad_frames;
        std::fprintf(stderr, "glasses run: %s (skipped)\n", f.error.c_str());
        continue;
      }
      const cv::Mat* words = &f.disparity;
      if (engine) {
        engine->compute(f.left, f.right, disparity);
        words = &disparity;
      }
      const ground::GroundResult& g = detector.process(*words, map);
      const feedback::Decision d = feedback.update(map, f.t_ms);
      haptic->send(d.motors);
      if (d.speech) audio->say(*d.speech);
      const double latency = now_ms() - f.arrival_ms;
      latencies.push_back(latency);
      for (std::size_t i = 0; i < 3; ++i) motor_frames[i] += d.motors[i] ? 1 : 0;
      ++processed;
      if (log.is_open()) {
        nlohmann::ordered_json j;
        j["frame"] = f.index;
        j["t_ms"] = f.t_ms;
        j["ground"] = {{"found", g.found},
                       {"a", g.a},
                       {"b", g.b},
                       {"roll_deg", g.roll_deg},
                       {"source", ground::to_string(g.source)},
                       {"inliers", g.inlier_ratio}};
        j["motors"] = {{"left", d.motors[0]}, {"center", d.motors[1]}, {"right", d.motors[2]}};
        j["center_distance_m"] = d.center_distance_m ? nlohmann::ordered_json(*d.center_distance_m)
                                                     : nlohmann::ordered_json(nullptr);
        j["speech"] =
            d.speech ? nlohmann::ordered_json(*d.speech) : nlohmann::ordered_json(nullptr);
        j["latency_ms"] = latency;
        j["dropped"] = queue.dropped() + bad_frames;
        j["file"] = f.name;
        log << j.dump() << '\n';
        log.flush();
      }
      if (video) {
        if (engine) {
          picture = f.left;
        } else {
          picture = colorize_disparity(*words, config.stereo.disparities,
                                       std::nullopt)(cv::Rect(0, 0, words->cols, words->rows));
        }
        Annotation an;
        an.motors = d.motors;
        an.center_distance_m = d.center_distance_m;
        an.roll_deg = g.roll_deg;
        an.ground_source = ground::to_string(g.source);
        annotate_frame(picture, map, config.feedback, an, annotated);
        video->write(annotated, config.fps);
      }
    }
  } catch (const std::exception& e) {
    failure = e.what();
    g_stop = true;
    queue.cancel();
  }
  producer.join();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  // Motors off when the aid stops, and let the last message finish.
  haptic->send({false, false, false});
  audio->wait_idle(10000);
  if (!failure.empty()) throw Error(failure);
  if (video) video->finish();
  if (processed == 0) throw Error(fmt::format("no frame of '{}' could be processed", a.source));
  std::sort(latencies.begin(), latencies.end());
  std::fprintf(
      stderr,
      "glasses run: %d frames, %zu dropped, motors on (left/centre/right) %d/%d/%d frames, "
      "median latency %.2f ms, %d messages spoken\n",
      processed, queue.dropped() + bad_frames, motor_frames[0], motor_frames[1], motor_frames[2],
      latencies[latencies.size() / 2], audio->stats().played);
  if (!haptic->ok())
    std::fprintf(stderr, "glasses run: haptic link: %s\n", haptic->error().c_str());
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& parent, CommandRunner& run) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = parent.add_subcommand("run", "run the aid: ground, obstacles, motors and speech");
  cmd->add_option("--source", args->source, "disparity:DIR, stereo:DIR or camera:L[,R]")
      ->required();
  cmd->add_option("--calib", args->calib, "stereo calibration with the rig's mounting")->required();
  cmd->add_option("--engine", args->engine, "stereo engine for stereo sources")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "engine threads")->capture_default_str();
  cmd->add_option("--haptic", args->haptic, "serial PORT, emulator or none")->capture_default_str();
  cmd->add_option("--audio", args->audio, "alsa[:DEVICE], wav:DIR or none")->capture_default_str();
  cmd->add_option("--log", args->log, "one JSON line per frame");
  cmd->add_option("--video", args->video, "annotated video (.avi: MJPEG)");
  cmd->add_option("--config", args->config, "YAML configuration (docs/run.md)");
  cmd->add_option("--max-frames", args->max_frames, "stop after this many frames (0 = all)");
  cmd->add_flag(
      "--realtime", args->realtime,
      "replay recordings at their frame rate and drop frames when processing falls behind");
  cmd->callback([args, &run] { run = [args] { return run_aid(*args); }; });
}

}  // namespace glasses::app

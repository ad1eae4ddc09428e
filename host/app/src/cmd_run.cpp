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
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "aid.hpp"
#include "commands.hpp"
#include "frame_queue.hpp"
#include "frame_source.hpp"
#include "glasses/calib/calibration.hpp"
#include "glasses/calib/dev.hpp"
#include "glasses/feedback/audio.hpp"
#include "glasses/feedback/haptic_link.hpp"
#include "glasses/stereo/error.hpp"
#include "run_config.hpp"
#include "video_out.hpp"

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

int run_aid(const RunArgs& a) {
  RunConfig config;
  if (!a.config.empty()) load_run_config(a.config, config);
  if (a.threads < 1) throw Error(fmt::format("--threads must be >= 1, not {}", a.threads));
  std::optional<calib::StereoCalibration> calibration;
  if (!a.calib.empty()) calibration = calib::load_calibration_or_rectify(a.calib);
  std::unique_ptr<FrameSource> source = open_frame_source(a.source, config.fps);
  if (!calibration) {
    calibration = source->calibration();
    if (!calibration) {
      throw Error(
          fmt::format("--calib is required for --source '{}' (only sim: sources bring "
                      "their rig's calibration)",
                      a.source));
    }
  }
  const calib::RectifiedGeometry rg = calibration->geometry();
  geometry_from(rg).validate();
  const cv::Size size = source->size();
  if (size.width != rg.width || size.height != rg.height) {
    throw Error(fmt::format("the source gives {}x{} frames but the calibration is for {}x{}",
                            size.width, size.height, rg.width, rg.height));
  }
  AidOptions options;
  options.engine = a.engine;
  options.threads = a.threads;
  options.stereo = source->stereo();
  // A sim: source's own calibration describes pairs that are rendered rectified.
  options.rectified = a.calib.empty() && source->rectified();
  Aid aid(config, *calibration, options);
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

  const double fps = source->fps().value_or(config.fps);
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

  cv::Mat annotated;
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
      const AidStep& step = aid.has_engine() ? aid.process_stereo(f.left, f.right, f.t_ms)
                                             : aid.process_disparity(f.disparity, f.t_ms);
      const feedback::Decision& d = step.decision;
      haptic->send(d.motors);
      if (d.speech) audio->say(*d.speech);
      const double latency = now_ms() - f.arrival_ms;
      latencies.push_back(latency);
      for (std::size_t i = 0; i < 3; ++i) motor_frames[i] += d.motors[i] ? 1 : 0;
      ++processed;
      if (log.is_open()) {
        write_log_line(log, f.index, f.t_ms, step, latency, queue.dropped() + bad_frames, f.name);
      }
      if (video) {
        aid.annotate(f.left, annotated);
        video->write(annotated, fps);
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
  cmd->add_option("--source", args->source, "disparity:DIR, stereo:DIR, camera:L[,R] or sim:FILE")
      ->required();
  cmd->add_option("--calib", args->calib,
                  "stereo calibration with the rig's mounting (optional for sim: sources)");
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

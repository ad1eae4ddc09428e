// SPDX-License-Identifier: Apache-2.0
// `glasses run`: the device's main program. Frames come from a source (disparity or stereo folders,
// cameras, the glasses, recordings), pass a bounded queue, the stereo engine (stereo sources), the
// ground detector and the feedback stage, and drive the haptic link and the speech output; one JSON
// line per frame. Live sources are watched: waiting for the first frame, lost after three frame
// periods without a valid frame, back; each is felt (haptic pattern) and heard (once).
// Under systemd (docs/run.md, "Running as a service"): the configuration of /etc/glasses/ checked
// at the start (exit status 78 on a bad one), READY=1 / STATUS= / WATCHDOG=1 through sd_notify from
// the main loop, which turns at least every 50 ms with or without frames, log lines to the journal
// with priorities, a stop on SIGTERM within a second (speech dropped, motors off, transfers
// cancelled). A frame whose processing throws is counted and felt (fault pattern) and the loop goes
// on; kMaxConsecutiveFrameFaults in a row end the program with status 1 so that systemd restarts
// it.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "aid.hpp"
#include "commands.hpp"
#include "frame_queue.hpp"
#include "frame_source.hpp"
#include "glasses/calib/calibration.hpp"
#ifdef GLASSES_CALIB_DEV
#include "glasses/calib/dev.hpp"
#endif
#include "glasses/calib/rect_build.hpp"
#include "glasses/feedback/audio.hpp"
#include "glasses/feedback/haptic_link.hpp"
#include "glasses/feedback/source_watch.hpp"
#include "glasses/flash/image.hpp"
#include "glasses/flash/signing.hpp"
#include "glasses/haptic/controller.hpp"
#include "glasses/haptic/protocol.hpp"
#include "glasses/link/calibration_choice.hpp"
#include "glasses/link/flash_targets.hpp"
#include "glasses/stereo/error.hpp"
#include "glasses/stereo/rect_table.hpp"
#include "link_source.hpp"
#include "run_config.hpp"
#include "service.hpp"

namespace glasses::app {
namespace {

/// Frames in a row whose processing may fail before the program gives up (exit status 1, systemd
/// restarts it): a quarter of a second at 20 fps.
constexpr int kMaxConsecutiveFrameFaults = 5;
/// How long the stop waits for the source's thread (a device read in progress) before leaving it.
constexpr int kProducerStopMs = 400;
/// How long speech may finish at the end of a recording (a signal drops it at once).
constexpr int kSpeechDrainMs = 10000;
/// The configuration read when neither --config nor $GLASSES_CONFIG names one (if it exists).
constexpr const char* kDefaultConfigPath = "/etc/glasses/glasses.yaml";

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) {
  g_signal = sig;
  g_stop = true;
}

double now_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// SIGINT and SIGTERM set g_stop while it lives; the defaults come back after.
class StopSignals {
 public:
  StopSignals() {
    g_stop = false;
    g_signal = 0;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
  }
  ~StopSignals() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};

struct RunArgs {
  std::string source, calib, engine = "fast", haptic = "none", audio = "none", log, video, config;
  int threads = 1;
  int max_frames = 0;
  bool realtime = false;
};

struct RunTotals {
  std::size_t bad_frames = 0;
  int processed = 0;
  int frame_faults = 0;
  std::vector<double> latencies;
  std::array<int, 3> motor_frames{};
  int cannot_see_frames = 0;  ///< frames with the cannot-see cue in any region
};

void say_line(LogLevel level, const std::string& line) {
  log_line(level, line);
}

/// The event and frame log of --log. A write that fails (a full disk) is said once, the log is
/// closed and the aid goes on without it.
class EventLog {
 public:
  explicit EventLog(const std::string& path) : path_(path) {
    if (path.empty()) return;
    out_.open(path, std::ios::trunc);
    if (!out_) throw Error(fmt::format("--log '{}' cannot be written", path));
  }
  [[nodiscard]] bool is_open() const { return out_.is_open(); }
  std::ostream& stream() { return out_; }
  /// After each line: a failed write disables the log with one warning.
  void check() {
    if (!out_.is_open() || out_.good()) return;
    const int error = errno;
    out_.close();
    say_line(LogLevel::kWarning,
             fmt::format("glasses run: warning: the log '{}' cannot be written ({}); logging "
                         "stopped, the aid goes on",
                         path_, error != 0 ? std::strerror(error) : "write failed"));
  }
  void line(const nlohmann::ordered_json& j) {
    if (!out_.is_open()) return;
    out_ << j.dump() << '\n';
    out_.flush();
    check();
  }

 private:
  std::string path_;
  std::ofstream out_;
};

/// The safety cues of a live source: the watch's states become a haptic pattern, a spoken message,
/// a log line and an event line in the log, and the service's STATUS=.
class LiveCues {
 public:
  LiveCues(feedback::SourceWatch& watch, feedback::HapticLink& haptic, feedback::AudioOutput& audio,
           EventLog& log, ServiceNotifier& notifier)
      : watch_(watch), haptic_(haptic), audio_(audio), log_(log), notifier_(notifier) {}

  /// No valid frame this time round: the deadlines.
  void poll() { apply(watch_.poll()); }
  /// A valid frame is about to drive the motors.
  void on_frame() { apply(watch_.on_frame()); }
  /// How long the loop may wait for a frame before the next deadline, at most `limit_ms`.
  [[nodiscard]] double wait_ms(double limit_ms) const {
    return std::clamp(watch_.next_deadline_ms() - now_ms(), 0.0, limit_ms);
  }
  [[nodiscard]] int times_lost() const { return times_lost_; }

 private:
  void apply(const feedback::SourceWatchStep& step) {
    if (step.state != feedback::SourceState::kLive && step.changed) {
      haptic_.send({false, false, false}, watch_.pattern());
    }
    if (step.changed && step.state == feedback::SourceState::kLost) ++times_lost_;
    if (step.changed) notifier_.status(fmt::format("source {}", source_state_name(step.state)));
    if (step.changed || step.speech) report(step);
    if (step.speech) audio_.say(*step.speech);
  }

  void report(const feedback::SourceWatchStep& step) {
    const double t = now_ms();
    const double since_frame = t - watch_.last_frame_ms();
    if (step.changed) {
      say_line(step.state == feedback::SourceState::kLive ? LogLevel::kInfo : LogLevel::kWarning,
               fmt::format("glasses run: source {} ({:.0f} ms since the last frame)",
                           feedback::source_state_name(step.state), since_frame));
    }
    if (!log_.is_open()) return;
    nlohmann::ordered_json j;
    j["event"] = "source";
    j["state"] = feedback::source_state_name(step.state);
    j["changed"] = step.changed;
    j["t_ms"] = t;
    j["since_last_frame_ms"] = since_frame;
    j["speech"] = step.speech ? nlohmann::ordered_json(*step.speech) : nlohmann::ordered_json();
    log_.line(j);
  }

  feedback::SourceWatch& watch_;
  feedback::HapticLink& haptic_;
  feedback::AudioOutput& audio_;
  EventLog& log_;
  ServiceNotifier& notifier_;
  int times_lost_ = 0;
};

/// What the source's thread shares with the loop; owned jointly so that a thread left behind by a
/// bounded stop (blocked in a device read) never touches freed memory.
struct Producer {
  Producer(std::unique_ptr<FrameSource> s, std::size_t queue_frames, bool drop_oldest)
      : source(std::move(s)), queue(queue_frames, drop_oldest) {}
  std::unique_ptr<FrameSource> source;
  FrameQueue<Frame> queue;
  std::string error;  ///< the source's own failure (one line), set before the queue closes
};

/// Reads the source on its own thread into the queue until the end, a stop or --max-frames.
void produce_frames(Producer& p, int max_frames, bool realtime) {
  const double start = now_ms();
  Frame f;
  int produced = 0;
  try {
    while (!g_stop && (max_frames == 0 || produced < max_frames)) {
      const NextFrame got = p.source->next(f);
      if (got == NextFrame::kEnd) break;
      if (got == NextFrame::kNoFrame) continue;  // a live source reconnecting
      if (realtime && !p.source->live()) {
        const double wait = start + f.t_ms - now_ms();
        if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(wait));
      }
      f.arrival_ms = now_ms();
      ++produced;
      if (!p.queue.push(std::move(f))) break;
    }
  } catch (const std::exception& e) {
    p.error = e.what();
  }
  p.queue.close();
}

/// Why a frame cannot be processed (empty when it can): its own error, or a size other than the
/// calibration's (sources that learn their size from the stream).
std::string frame_problem(const Frame& f, const calib::RectifiedGeometry& rg) {
  if (!f.error.empty()) return f.error;
  const cv::Size size = f.disparity.empty() ? f.left.size() : f.disparity.size();
  if (size.width != rg.width || size.height != rg.height) {
    return fmt::format("{} is {}x{} but the calibration is for {}x{}", f.name, size.width,
                       size.height, rg.width, rg.height);
  }
  return {};
}

void check_source_size(const FrameSource& source, const calib::RectifiedGeometry& rg) {
  const std::optional<cv::Size> size = source.size();
  if (size && (size->width != rg.width || size->height != rg.height)) {
    throw Error(fmt::format("the source gives {}x{} frames but the calibration is for {}x{}",
                            size->width, size->height, rg.width, rg.height));
  }
}

void print_totals(const RunTotals& totals, std::size_t dropped, int spoken, int times_lost) {
  std::vector<double> latencies = totals.latencies;
  std::sort(latencies.begin(), latencies.end());
  std::string line = fmt::format(
      "glasses run: {} frames, {} dropped, motors on (left/centre/right) {}/{}/{} frames, "
      "cannot see {} frames, median latency {:.2f} ms, {} messages spoken",
      totals.processed, dropped + totals.bad_frames, totals.motor_frames[0], totals.motor_frames[1],
      totals.motor_frames[2], totals.cannot_see_frames, latencies[latencies.size() / 2], spoken);
  if (times_lost > 0) line += fmt::format(", source lost {} times", times_lost);
  if (totals.frame_faults > 0) line += fmt::format(", {} frames failed", totals.frame_faults);
  say_line(LogLevel::kInfo, line);
}

/// Where the packaged nominal calibrations are: $GLASSES_CALIB_DIR, else the build's own
/// host/calib/default (GLASSES_PACKAGED_CALIB_DIR) when the program runs where it was built,
/// else where the Debian package installs them (GLASSES_INSTALLED_CALIB_DIR), so that the
/// installed program finds them from a terminal as well as from its service.
std::string packaged_calibration_dir() {
  const char* env = std::getenv("GLASSES_CALIB_DIR");
  if (env != nullptr && *env != '\0') return std::string(env);
  std::error_code ec;
  if (std::filesystem::is_directory(GLASSES_PACKAGED_CALIB_DIR, ec)) {
    return std::string(GLASSES_PACKAGED_CALIB_DIR);
  }
  return std::string(GLASSES_INSTALLED_CALIB_DIR);
}

/// The glasses' calibration by the precedence of docs/protocol.md: --calib, else the one the
/// glasses carry, else the packaged nominal one for the glasses' 320x240 mode (`warning` then
/// says so; the run prints it once the glasses are open, and says it once).
calib::StereoCalibration glasses_calibration(const RunArgs& a, std::string& warning) {
  const link::WarningSink keep_warning = [&](std::string_view w) {
    if (!warning.empty()) warning += "; ";
    warning += std::string(w);
  };
  // The calibration area is read through the running image's flash controller on a connection of
  // its own, closed before the stream opens. No glasses yet (they are looked for once a second
  // afterwards): none, and the nominal warning says so.
  std::unique_ptr<flash::FlashTarget> target;
  if (a.calib.empty()) {
    try {
      target = link::open_link_flash_target(a.source);
    } catch (const std::exception&) {
      target.reset();
    }
  }
  link::GlassesCalibrationStore store =
      target
          ? link::GlassesCalibrationStore(*target, flash::load_trusted_keys(flash::kDefaultKeysDir),
                                          flash::glasses_board(), keep_warning)
          : link::GlassesCalibrationStore();
  const link::CalibrationChoice choice =
      link::choose_calibration(a.calib, &store, 320, 240, packaged_calibration_dir(), keep_warning);
  if (choice.origin == link::CalibrationOrigin::kGlasses) {
    say_line(LogLevel::kInfo, "glasses run: using the calibration the glasses carry");
  }
  return choice.calibration;
}

/// A calibration file of --calib (the development program also rectifies an unrectified one).
calib::StereoCalibration load_calibration_file(const std::string& path) {
#ifdef GLASSES_CALIB_DEV
  return calib::load_calibration_or_rectify(path);
#else
  return calib::load_calibration(path);
#endif
}

/// The source of --source; the glasses (usb) are started with the run's pipeline configuration
/// and the calibration's rectification table.
std::unique_ptr<FrameSource> open_source(const RunArgs& a, const RunConfig& config,
                                         const RunExtensions& ext,
                                         std::optional<calib::StereoCalibration>& calibration,
                                         std::optional<stereo::RectTable>& usb_rect,
                                         bool& nominal_calibration) {
  if (is_usb_spec(a.source)) {
    std::string warning;
    calibration = glasses_calibration(a, warning);
    const calib::RectifiedGeometry g = calibration->geometry();
    link::StreamStart start;
    start.config = config.stereo;
    start.config.width = g.width;
    start.config.height = g.height;
    start.binned_320x240 = g.width == 320 && g.height == 240;
    start.sensor_fps = config.fps;
    usb_rect = calib::build_rect_table(*calibration, 4);
    start.rect = &*usb_rect;
    std::unique_ptr<FrameSource> source = open_usb_source(a.source, start);
    if (!warning.empty()) {
      say_line(LogLevel::kWarning, fmt::format("glasses run: warning: {}", warning));
      nominal_calibration = true;
    }
    return source;
  }
  if (!a.calib.empty()) calibration = load_calibration_file(a.calib);
  return open_frame_source(a.source, config.fps, ext.open_source, ext.source_kinds);
}

/// The configuration: --config, else $GLASSES_CONFIG, else /etc/glasses/glasses.yaml when it
/// exists, else the built-in values. A bad file ends the program with kExitConfig.
RunConfig read_config(const std::string& option) {
  RunConfig config;
  std::string path = option;
  if (path.empty()) {
    const char* env = std::getenv("GLASSES_CONFIG");
    if (env != nullptr && *env != '\0') path = env;
  }
  if (path.empty()) {
    std::error_code ec;
    if (std::filesystem::exists(kDefaultConfigPath, ec)) path = kDefaultConfigPath;
  }
  if (path.empty()) return config;
  try {
    load_run_config(path, config);
  } catch (const Error& e) {
    throw ExitError(kExitConfig, e.what());
  }
  return config;
}

/// The controller's own test pattern (left, centre, right in turn), held for its three steps
/// while the haptic link repeats it and the service hears the loop is alive.
void motor_self_test(feedback::HapticLink& haptic, ServiceNotifier& notifier) {
  haptic.send({false, false, false}, haptic::Pattern::kTest);
  const double end = now_ms() + 3.0 * haptic::kTestStepMs;
  while (!g_stop && now_ms() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    haptic.tick();
    notifier.alive(now_ms());
  }
}

int run_aid(const RunArgs& a, const RunExtensions& ext) {
  const StopSignals signals;
  ServiceNotifier notifier;
  const RunConfig config = read_config(a.config);
  if (a.threads < 1) throw Error(fmt::format("--threads must be >= 1, not {}", a.threads));
  std::optional<calib::StereoCalibration> calibration;
  std::optional<stereo::RectTable> usb_rect;  // the glasses' table, outlives the source
  bool nominal_calibration = false;
  std::unique_ptr<FrameSource> source =
      open_source(a, config, ext, calibration, usb_rect, nominal_calibration);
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
  check_source_size(*source, rg);
  AidOptions options;
  options.engine = a.engine;
  options.threads = a.threads;
  options.stereo = source->stereo();
  // A sim: source's own calibration describes pairs that are rendered rectified.
  options.rectified = a.calib.empty() && source->rectified();
  Aid aid(config, *calibration, options);
  std::unique_ptr<feedback::AudioOutput> audio =
      feedback::make_audio_output(a.audio, config.feedback.voice);
  std::unique_ptr<feedback::HapticLink> haptic =
      ext.open_haptic ? ext.open_haptic(a.haptic) : feedback::make_haptic_link(a.haptic);

  EventLog log(a.log);
  std::unique_ptr<FrameSink> video;
  if (!a.video.empty() && ext.open_video) video = ext.open_video(a.video);

  const double fps = source->fps().value_or(config.fps);
  const bool live = source->live();
  // The program runs: the service is ready, camera or not.
  notifier.ready(live ? "waiting for the camera" : "replaying");
  if (config.self_test) motor_self_test(*haptic, notifier);
  if (!config.ready_phrase.empty()) audio->say(config.ready_phrase);
  if (nominal_calibration) audio->say(config.feedback.nominal_calibration_phrase);

  // Live sources are watched: waiting, lost and back cues. Recordings are exempt.
  std::optional<feedback::SourceWatch> watch;
  std::optional<LiveCues> cues;
  if (live) {
    feedback::SourceWatchConfig wc;
    wc.frame_period_ms = 1000.0 / fps;
    wc.waiting_phrase = config.feedback.waiting_phrase;
    wc.lost_phrase = config.feedback.camera_lost_phrase;
    wc.back_phrase = config.feedback.camera_back_phrase;
    watch.emplace(wc, now_ms);
    cues.emplace(*watch, *haptic, *audio, log, notifier);
  }

  auto producer = std::make_shared<Producer>(
      std::move(source), static_cast<std::size_t>(config.queue_frames), live || a.realtime);
  std::promise<void> producer_done;
  std::future<void> producer_finished = producer_done.get_future();
  std::thread producer_thread(
      [producer, done = std::move(producer_done), max = a.max_frames, rt = a.realtime]() mutable {
        produce_frames(*producer, max, rt);
        done.set_value();
      });
  FrameQueue<Frame>& queue = producer->queue;

  cv::Mat annotated;
  RunTotals totals;
  int consecutive_faults = 0;
  std::string failure;
  try {
    while (!g_stop) {
      notifier.alive(now_ms());
      // Wake at least every 50 ms (and at the watch's deadlines) so the haptic link repeats its
      // state (a packet at least every 100 ms), a stalled live source is noticed on time and the
      // service's watchdog hears from the loop with or without frames.
      bool timed_out = false;
      const double wait_ms = cues ? cues->wait_ms(50.0) : 50.0;
      std::optional<Frame> item =
          queue.pop_for(std::chrono::duration<double, std::milli>(wait_ms), timed_out);
      if (!timed_out && !item) break;
      std::string problem = item ? frame_problem(*item, rg) : std::string();
      if (!timed_out && !problem.empty()) {
        ++totals.bad_frames;
        say_line(LogLevel::kWarning, fmt::format("glasses run: {} (skipped)", problem));
      }
      if (timed_out || !problem.empty()) {
        if (cues) cues->poll();
        haptic->tick();
        continue;
      }
      if (cues) cues->on_frame();
      Frame& f = *item;
      const AidStep* processed = nullptr;
      try {
        processed = &(aid.has_engine() ? aid.process_stereo(f.left, f.right, f.t_ms)
                                       : aid.process_disparity(f.disparity, f.t_ms));
      } catch (const std::exception& e) {
        // One frame's failure is felt (fault pattern) and counted; the next frame may be fine.
        ++totals.frame_faults;
        ++consecutive_faults;
        haptic->send({false, false, false}, haptic::Pattern::kFault);
        say_line(LogLevel::kError,
                 fmt::format("glasses run: frame {} failed ({} in a row, {} stop the aid): {}",
                             f.index, consecutive_faults, kMaxConsecutiveFrameFaults, e.what()));
        nlohmann::ordered_json j;
        j["event"] = "fault";
        j["frame"] = f.index;
        j["t_ms"] = now_ms();
        j["consecutive"] = consecutive_faults;
        j["error"] = e.what();
        log.line(j);
        if (consecutive_faults >= kMaxConsecutiveFrameFaults) {
          failure =
              fmt::format("{} frames in a row failed, the last: {}", consecutive_faults, e.what());
          break;
        }
        continue;
      }
      consecutive_faults = 0;
      const AidStep& step = *processed;
      const feedback::Decision& d = step.decision;
      haptic->send(d.motors, haptic::Pattern::kNormal, d.cannot_see);
      if (d.speech) audio->say(*d.speech);
      const double latency = now_ms() - f.arrival_ms;
      totals.latencies.push_back(latency);
      for (std::size_t i = 0; i < 3; ++i) totals.motor_frames[i] += d.motors[i] ? 1 : 0;
      totals.cannot_see_frames += d.any_cannot_see() ? 1 : 0;
      ++totals.processed;
      if (log.is_open()) {
        write_log_line(log.stream(), f.index, f.t_ms, step, latency,
                       queue.dropped() + totals.bad_frames, f.name);
        log.check();
      }
      if (video) {
        aid.annotate(f.left, annotated);
        video->write(annotated, fps);
      }
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  const bool signalled = g_signal != 0;
  notifier.stopping();
  // A clean stop (end of a recording, Ctrl-C, SIGTERM) switches the motors off and disarms the
  // controller's watchdog, so it is silent; a failure leaves them to the fault pattern. Sent
  // before stopping the producer, which may still be blocked reading its device.
  haptic->send({false, false, false},
               failure.empty() ? haptic::Pattern::kOff : haptic::Pattern::kFault);
  g_stop = true;
  queue.cancel();
  if (producer_finished.wait_for(std::chrono::milliseconds(kProducerStopMs)) ==
      std::future_status::ready) {
    producer_thread.join();
  } else {
    // Blocked in a read of its device (a FIFO without writer): left behind with its share of
    // the producer, the process ends without it.
    say_line(LogLevel::kWarning,
             fmt::format("glasses run: the source did not stop within {} ms; not waiting for it",
                         kProducerStopMs));
    producer_thread.detach();
  }
  // A signal drops pending speech; the end of a recording lets the last message finish.
  if (!signalled) audio->wait_idle(kSpeechDrainMs);
  if (failure.empty() && !producer->error.empty()) failure = producer->error;
  if (!failure.empty()) throw ExitError(kExitFailure, fmt::format("run: {}", failure));
  if (video) video->finish();
  if (producer_finished.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    const std::string source_summary = producer->source->summary();
    if (!source_summary.empty())
      say_line(LogLevel::kInfo, fmt::format("glasses run: {}", source_summary));
  }
  if (totals.processed == 0 && !signalled)
    throw Error(fmt::format("no frame of '{}' could be processed", a.source));
  if (totals.processed > 0)
    print_totals(totals, queue.dropped(), audio->stats().played, cues ? cues->times_lost() : 0);
  if (!haptic->ok())
    say_line(LogLevel::kWarning, fmt::format("glasses run: haptic link: {}", haptic->error()));
  return kExitOk;
}

}  // namespace

void add_run_command(CLI::App& parent, CommandRunner& run, const RunExtensions& extensions) {
  auto args = std::make_shared<RunArgs>();
  auto ext = std::make_shared<RunExtensions>(extensions);
  CLI::App* cmd = parent.add_subcommand("run", "run the aid: ground, obstacles, motors and speech");
  const std::string kinds =
      extensions.source_kinds.empty() ? "" : fmt::format(" (and {})", extensions.source_kinds);
  cmd->add_option(
         "--source", args->source,
         "usb[:VID:PID] (the glasses), replay:FILE (a link recording) or disparity:DIR" + kinds)
      ->required();
  cmd->add_option("--calib", args->calib,
                  "stereo calibration with the rig's mounting (usb: the glasses' own by default)");
  cmd->add_option("--engine", args->engine, "stereo engine for stereo sources")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "engine threads")->capture_default_str();
  cmd->add_option("--haptic", args->haptic, "serial PORT, emulator or none")->capture_default_str();
  cmd->add_option("--audio", args->audio, "alsa[:DEVICE], wav:DIR or none")->capture_default_str();
  cmd->add_option("--log", args->log, "one JSON line per frame");
  if (extensions.open_video)
    cmd->add_option("--video", args->video, "annotated video (.avi: MJPEG)");
  cmd->add_option("--config", args->config,
                  fmt::format("YAML configuration (docs/run.md); default $GLASSES_CONFIG, else {} "
                              "when it exists",
                              kDefaultConfigPath));
  cmd->add_option("--max-frames", args->max_frames, "stop after this many frames (0 = all)");
  cmd->add_flag(
      "--realtime", args->realtime,
      "replay recordings at their frame rate and drop frames when processing falls behind");
  cmd->callback([args, ext, &run] { run = [args, ext] { return run_aid(*args, *ext); }; });
}

}  // namespace glasses::app

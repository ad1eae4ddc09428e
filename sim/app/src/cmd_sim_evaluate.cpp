// SPDX-License-Identifier: Apache-2.0
// `glasses sim evaluate`: renders each scenario (in a producer thread), runs the aid on every frame
// exactly as `glasses run` does (app::Aid: engine -> ground detector -> feedback) and scores it
// against the renderer's truth (glasses/eval/aid_eval.hpp, docs/simulator.md "Evaluation").
#include "cmd_sim_evaluate.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "aid.hpp"
#include "glasses/eval/aid_eval.hpp"
#include "glasses/eval/sweep.hpp"
#include "glasses/feedback/audio.hpp"
#include "glasses/feedback/config.hpp"
#include "glasses/sim/scenario.hpp"
#include "glasses/sim/scene.hpp"
#include "glasses/stereo/error.hpp"
#include "run_config.hpp"
#include "video_out.hpp"

namespace glasses::app {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The scenario with its truth regions set to the aid's (a scenario that names no truth regions is
/// scored on the rows the aid's motors look at: with feedback regions over the whole height, an
/// obstacle seen only in the far rows is then in range, not a false alarm).
std::shared_ptr<const sim::Scenario> with_aid_regions(
    std::shared_ptr<const sim::Scenario> s, const std::array<feedback::Region, 3>& regions) {
  auto copy = std::make_shared<sim::Scenario>(*s);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    copy->truth.regions[i] = {regions[i].x0, regions[i].y0, regions[i].x1, regions[i].y1};
  }
  return copy;
}

struct EvaluateArgs {
  std::vector<std::string> scenarios;
  std::string engine = "fast", config, json, log, video, audio = "none";
  std::string sweep, rig_calibration, size;
  int threads = 1;
  int max_frames = 0;
  bool fail_on_miss = false;
};

/// Renders frames 0..count-1 ahead of the consumer into a ring of slots (no allocation after
/// each slot's first frame). next() hands out the frames in order; the previous one is released.
class RenderAhead {
 public:
  RenderAhead(sim::Renderer& renderer, int count, int slots)
      : renderer_(renderer), count_(count), slots_(static_cast<std::size_t>(slots)) {
    thread_ = std::thread([this] { produce(); });
  }
  ~RenderAhead() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  RenderAhead(const RenderAhead&) = delete;
  RenderAhead& operator=(const RenderAhead&) = delete;

  /// The next frame, or nullptr after the last; throws glasses::Error when rendering failed.
  const sim::SimFrame* next() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (taken_ > 0) ++released_;  // the consumer is done with the previous frame
    changed_.notify_all();
    changed_.wait(lock,
                  [&] { return rendered_ > taken_ || !failure_.empty() || taken_ >= count_; });
    if (!failure_.empty()) throw Error(failure_);
    if (taken_ >= count_) return nullptr;
    return &slots_[static_cast<std::size_t>(taken_++) % slots_.size()];
  }
  [[nodiscard]] double render_seconds() const { return render_s_; }

 private:
  void produce() {
    for (int i = 0; i < count_; ++i) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock,
                      [&] { return stop_ || i - released_ < static_cast<int>(slots_.size()); });
        if (stop_) return;
      }
      const auto t0 = Clock::now();
      try {
        renderer_.render(i, slots_[static_cast<std::size_t>(i) % slots_.size()]);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        failure_ = fmt::format("rendering frame {} of '{}': {}", i, renderer_.name(), e.what());
        changed_.notify_all();
        return;
      }
      render_s_ += seconds_since(t0);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        rendered_ = i + 1;
      }
      changed_.notify_all();
    }
  }

  sim::Renderer& renderer_;
  int count_;
  std::vector<sim::SimFrame> slots_;
  std::mutex mutex_;
  std::condition_variable changed_;
  int rendered_ = 0, taken_ = 0, released_ = 0;
  bool stop_ = false;
  std::string failure_;
  double render_s_ = 0;  // written by the producer only; read after it finished
  std::thread thread_;
};

/// A text file written under a temporary name and renamed when complete.
class TextOut {
 public:
  explicit TextOut(std::string path, const char* option) : path_(std::move(path)) {
    temp_ = path_ + ".partial";
    out_.open(temp_, std::ios::trunc);
    if (!out_) throw Error(fmt::format("{} '{}' cannot be written", option, path_));
  }
  ~TextOut() {
    if (out_.is_open()) {
      out_.close();
      std::error_code ec;
      std::filesystem::remove(temp_, ec);
    }
  }
  TextOut(const TextOut&) = delete;
  TextOut& operator=(const TextOut&) = delete;
  std::ofstream& stream() { return out_; }
  void finish() {
    out_.close();
    std::error_code ec;
    std::filesystem::rename(temp_, path_, ec);
    if (ec) throw Error(fmt::format("cannot move the output into '{}'", path_));
  }

 private:
  std::string path_, temp_;
  std::ofstream out_;
};

eval::ScenarioResult evaluate_scenario(const EvaluateArgs& a, const RunConfig& config,
                                       std::shared_ptr<const sim::Scenario> scenario,
                                       std::ofstream* log, VideoOut* video,
                                       feedback::AudioOutput* audio) {
  const auto t_start = Clock::now();
  const std::string file = scenario->path.empty() ? scenario->name : scenario->path;
  const bool ground_not_visible = eval::ground_not_visible(*scenario);
  const double alarm_range_m = scenario->truth.alarm_range_m;
  sim::Renderer renderer(std::move(scenario));
  const bool truth_words = a.engine == "truth";
  AidOptions options;
  options.engine = a.engine;
  options.threads = a.threads;
  options.stereo = !truth_words;  // "truth": the renderer's exact disparity words, no engine
  options.rectified = true;       // the renderer draws rectified pairs
  Aid aid(config, renderer.calibration(), options);
  const cv::Size size = renderer.size();
  if (size != aid.size()) {
    throw Error(
        fmt::format("scenario '{}': the renderer gives {}x{} frames but its calibration "
                    "is for {}x{}",
                    file, size.width, size.height, aid.size().width, aid.size().height));
  }
  int count = renderer.frame_count();
  if (a.max_frames > 0) count = std::min(count, a.max_frames);
  eval::EvalOptions eval_options;
  eval_options.obstacle_tolerance_m = config.ground.obstacle.obstacle_tolerance_m;
  eval_options.ground_not_visible = ground_not_visible;
  eval_options.alarm_range_m = alarm_range_m;  // the renderer's truth and the size rule alike
  eval::ScenarioEvaluator evaluator(renderer.name(), aid.geometry(), renderer.fps(), count,
                                    config.feedback, config.stereo.disparities, eval_options);
  eval::ScenarioResult result;
  result.name = renderer.name();
  double aid_s = 0;
  cv::Mat annotated;
  {
    RenderAhead frames(renderer, count, 3);
    while (const sim::SimFrame* f = frames.next()) {
      const double t_ms = 1000.0 * f->truth.t_s;
      const auto t0 = Clock::now();
      const AidStep& step = truth_words ? aid.process_disparity(f->disparity_words, t_ms)
                                        : aid.process_stereo(f->left, f->right, t_ms);
      const double step_s = seconds_since(t0);
      aid_s += step_s;
      evaluator.add(*f, *step.words, *step.ground, aid.map(), aid.detector().region_top(),
                    step.decision, aid.feedback().counts());
      if (audio != nullptr && step.decision.speech) audio->say(*step.decision.speech);
      if (log != nullptr) {
        write_log_line(*log, f->truth.frame, t_ms, step, 1000.0 * step_s, 0,
                       fmt::format("{} frame {}", result.name, f->truth.frame));
      }
      if (video != nullptr) {
        aid.annotate(f->left, annotated);
        video->write(annotated, renderer.fps());
      }
    }
    result.render_s = frames.render_seconds();
  }
  result.counts = evaluator.finish();
  result.aid_s = aid_s;
  result.wall_s = seconds_since(t_start);
  return result;
}

int run_evaluate(const EvaluateArgs& a) {
  RunConfig config;
  if (!a.config.empty()) load_run_config(a.config, config);
  if (a.threads < 1) throw Error(fmt::format("--threads must be >= 1, not {}", a.threads));
  if (a.max_frames < 0) throw Error(fmt::format("--max-frames must be >= 0, not {}", a.max_frames));
  const bool per_frame_outputs = !a.log.empty() || !a.video.empty() || a.audio != "none";
  if (per_frame_outputs && (a.scenarios.size() != 1 || !a.sweep.empty())) {
    throw Error("--log, --video and --audio need exactly one --scenario and no --sweep");
  }
  // The walks: the scenario files, or with --sweep each of them over the grid.
  if (!a.size.empty() && !a.rig_calibration.empty()) {
    throw Error("--size and --rig-calibration exclude each other");
  }
  std::vector<std::shared_ptr<const sim::Scenario>> bases;
  for (const std::string& file : a.scenarios) {
    std::shared_ptr<const sim::Scenario> s = sim::load_scenario(file);
    if (!a.rig_calibration.empty()) {
      auto with_rig = std::make_shared<sim::Scenario>(*s);
      eval::use_rig_calibration(*with_rig, a.rig_calibration);
      s = std::move(with_rig);
    } else if (!a.size.empty()) {
      auto with_size = std::make_shared<sim::Scenario>(*s);
      sim::set_rig_size(with_size->rig, a.size, "--size");
      s = std::move(with_size);
    }
    if (!s->truth.regions_given) s = with_aid_regions(std::move(s), config.feedback.regions);
    // With the ground stage's far region on the map reaches its far limit (3.5 m): what stands
    // nearer is a correct warning, so the truth's range is at least that (docs/ground.md).
    const ground::GroundConfig& gc = config.ground;
    if (gc.map_top_fraction < gc.region_top_fraction &&
        gc.map_max_distance_m > s->truth.alarm_range_m) {
      auto farther = std::make_shared<sim::Scenario>(*s);
      farther->truth.alarm_range_m = gc.map_max_distance_m;
      s = std::move(farther);
    }
    bases.push_back(std::move(s));
  }
  std::vector<eval::SweepWalk> sweep;
  if (!a.sweep.empty()) sweep = eval::make_sweep(bases, eval::parse_sweep_grid(a.sweep));
  std::vector<std::shared_ptr<const sim::Scenario>> walks;
  if (sweep.empty()) {
    walks = bases;
  } else {
    for (const eval::SweepWalk& w : sweep) walks.push_back(w.scenario);
  }
  std::optional<TextOut> log;
  if (!a.log.empty()) log.emplace(a.log, "--log");
  std::optional<VideoOut> video;
  if (!a.video.empty()) video.emplace(a.video);
  std::unique_ptr<feedback::AudioOutput> audio;
  if (a.audio != "none") audio = feedback::make_audio_output(a.audio, config.feedback.voice);

  const auto t_start = Clock::now();
  std::vector<eval::ScenarioResult> results;
  eval::EvalCounts all;
  for (std::size_t i = 0; i < walks.size(); ++i) {
    results.push_back(evaluate_scenario(a, config, walks[i], log ? &log->stream() : nullptr,
                                        video ? &*video : nullptr, audio.get()));
    all += results.back().counts;
    if (!sweep.empty()) {
      std::fprintf(stderr, "sweep: %zu of %zu walks (%s), %.0f s\n", i + 1, walks.size(),
                   results.back().name.c_str(), seconds_since(t_start));
    }
  }
  const double wall_s = seconds_since(t_start);
  const double per_1200 = all.frames > 0 ? wall_s * 1200.0 / static_cast<double>(all.frames) : 0;
  const std::vector<eval::TargetResult> targets = eval::evaluate_targets(all, per_1200);
  if (sweep.empty()) {
    eval::print_summary(stdout, results, all, targets);
  } else {
    eval::print_sweep_table(stdout, sweep, results);
    eval::print_summary(stdout, {}, all, targets);
  }
  double render_s = 0, aid_s = 0;
  for (const auto& r : results) render_s += r.render_s, aid_s += r.aid_s;
  const double frames = std::max<double>(1.0, static_cast<double>(all.frames));
  std::printf(
      "timing: %ld frames in %.2f s = %.1f s per 1200 frames (engine %s, %d thread%s; render "
      "%.1f ms/frame in its own thread, aid %.1f ms/frame)\n",
      all.frames, wall_s, per_1200, a.engine.c_str(), a.threads, a.threads == 1 ? "" : "s",
      1000.0 * render_s / frames, 1000.0 * aid_s / frames);
  std::fflush(stdout);

  if (audio) {
    audio->wait_idle(60000);
    const feedback::AudioStats st = audio->stats();
    std::printf("speech: %d messages, %d written, %d replaced by a newer one, %d failed\n",
                st.queued, st.played, st.replaced, st.failed);
  }
  if (log) log->finish();
  if (video) video->finish();
  if (!a.json.empty()) {
    TextOut json(a.json, "--json");
    json.stream() << (sweep.empty() ? eval::summary_json(results, all, targets, a.engine)
                                    : eval::sweep_json(sweep, results, all, targets, a.engine));
    json.finish();
  }
  if (a.fail_on_miss) {
    for (const auto& t : targets)
      if (t.has_data && !t.pass) return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void add_sim_evaluate(CLI::App& sim, CommandRunner& run) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = sim.add_subcommand(
      "evaluate", "run the whole aid on rendered scenarios and score it against the truth");
  cmd->add_option("--scenario", args->scenarios, "scenario files (YAML, docs/simulator.md)")
      ->required();
  cmd->add_option("--engine", args->engine,
                  "stereo engine, or 'truth' for the renderer's exact disparity")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "engine threads (rendering has its own thread)")
      ->capture_default_str();
  cmd->add_option("--config", args->config, "YAML configuration of the aid (docs/run.md)");
  cmd->add_option("--json", args->json, "write the summary as JSON");
  cmd->add_option("--log", args->log, "one JSON line per frame, as `glasses run --log`");
  cmd->add_option("--video", args->video, "annotated video (.avi: MJPEG)");
  cmd->add_option("--audio", args->audio, "spoken messages: wav:DIR or none")
      ->capture_default_str();
  cmd->add_option("--max-frames", args->max_frames,
                  "evaluate at most this many frames of each scenario (0 = all)");
  cmd->add_option("--sweep", args->sweep,
                  "re-render every --scenario over the sweep grid: quick (3 points) or full "
                  "(docs/simulator.md, \"Sweep\")");
  cmd->add_option("--rig-calibration", args->rig_calibration,
                  "render every scenario with this rectified calibration's rig (e.g. "
                  "host/calib/default/glasses-752x480.yaml)");
  cmd->add_option("--size", args->size,
                  "render every scenario at this sensor size with its shipped nominal "
                  "calibration: 320x240 or 752x480 (native); the mounting stays the scenario's");
  cmd->add_flag("--fail-on-miss", args->fail_on_miss, "exit 1 when a target is missed");
  cmd->callback([args, &run] { run = [args] { return run_evaluate(*args); }; });
}

}  // namespace glasses::app

// SPDX-License-Identifier: Apache-2.0
// The host's cost per frame at the glasses' two sensor sizes (issue 13, item 4): everything after
// the stereo engine, on one core, as `glasses run` and `glasses sim evaluate` run it
// (app::Aid::process_disparity: roll, v-disparity and ground line, obstacle map, feedback), and
// its stages alone (GroundDetector::process = roll + ground + obstacle map; RollEstimator;
// ObstacleMapper::build; Feedback::update). The frames: simulator walks rendered at 320x240 and at
// 752x480 (the shipped native calibration, f = 493.55 px), their disparity computed once by the
// fast engine, then fed frame after frame (every second frame of the walk, the built-in defaults;
// host_far: the whole host with the ground stage's far region on, docs/ground.md "Far region").
//   courtyard:   boxes, a pole and a pedestrian on tiles (obstacles in most frames);
//   head_motion: the same kind of walk with fast head roll (rotated frames: the costliest path).
// One iteration is one frame (Time and CPU per frame). Counters: allocs_per_frame = malloc & co.
// and operator new calls per frame inside the timed calls (tests/common/alloc_counter.hpp; the
// target is 0), rotated = share of frames rotated by the roll stage, messages = spoken messages
// per frame (host, host_far).
#include <benchmark/benchmark.h>

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "aid.hpp"
#include "glasses/feedback/feedback.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/sim/scenario.hpp"
#include "glasses/sim/scene.hpp"
#include "glasses/stereo/engine.hpp"

// Last: it defines malloc & co., which the headers above must have declared first.
#include "../common/alloc_counter.hpp"

namespace {

using glasses::app::Aid;
using glasses::app::AidOptions;
using glasses::app::RunConfig;

constexpr int kFrames = 40;  // every second frame: 4 s of the walk at 20 fps

/// Disparity words of a walk at one size, computed once.
struct Walk {
  std::vector<cv::Mat> words;
  glasses::calib::StereoCalibration calibration;
  double fps = 20;
};

const Walk& walk(const std::string& name, const std::string& size) {
  static std::vector<std::pair<std::string, std::unique_ptr<Walk>>> cache;
  const std::string key = name + "@" + size;
  for (const auto& [k, w] : cache)
    if (k == key) return *w;
  auto scenario = std::make_shared<glasses::sim::Scenario>(*glasses::sim::load_scenario(
      std::string(GLASSES_SOURCE_DIR) + "/sim/scenarios/" + name + ".yaml"));
  glasses::sim::set_rig_size(scenario->rig, size);
  glasses::sim::Renderer renderer(scenario);
  auto w = std::make_unique<Walk>();
  w->calibration = renderer.calibration();
  w->fps = renderer.fps();
  glasses::stereo::EngineOptions o;
  o.config = RunConfig{}.stereo;
  o.config.width = renderer.size().width;
  o.config.height = renderer.size().height;
  const auto engine = glasses::stereo::make_engine("fast", o);
  glasses::sim::SimFrame frame;
  for (int i = 0; i < kFrames; ++i) {
    renderer.render(std::min(2 * i, renderer.frame_count() - 1), frame);
    cv::Mat d;
    engine->compute(frame.left, frame.right, d);
    w->words.push_back(d);
  }
  cache.emplace_back(key, std::move(w));
  return *cache.back().second;
}

/// One benchmark iteration = one frame: `step(i)` on the walk's frames in turn (so the reported
/// time is the time per frame), counting the allocations made inside the calls.
template <class Step>
void frames_loop(benchmark::State& state, std::size_t n, Step&& step) {
  long allocations = 0, frames = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    g_allocations = 0;
    g_counting = true;
    step(i);
    g_counting = false;
    allocations += g_allocations;
    ++frames;
    i = i + 1 == n ? 0 : i + 1;
  }
  state.counters["allocs_per_frame"] =
      frames > 0 ? static_cast<double>(allocations) / static_cast<double>(frames) : 0;
}

/// The built-in defaults with the ground stage's far region on (docs/ground.md, "Far region"):
/// the map from the top row (ground.map_top_fraction 0) and the three regions full height.
RunConfig far_region_config() {
  RunConfig c;
  c.ground.map_top_fraction = 0.0;
  for (glasses::feedback::Region& r : c.feedback.regions) r.y0 = 0.0;
  return c;
}

/// The whole host: Aid::process_disparity (roll, ground, obstacle map, feedback) with `config`.
void host_with(benchmark::State& state, const RunConfig& config, const char* name,
               const char* size) {
  const Walk& w = walk(name, size);
  AidOptions options;
  options.stereo = false;
  Aid aid(config, w.calibration, options);
  aid.process_disparity(w.words[0], 0);  // the first frame allocates the outputs
  long rotated = 0, steps = 0, messages = 0;
  double t_ms = 0;
  frames_loop(state, w.words.size(), [&](std::size_t i) {
    t_ms += 1000.0 / w.fps;
    const auto& step = aid.process_disparity(w.words[i], t_ms);
    rotated += step.ground->rotated ? 1 : 0;
    messages += step.decision.speech ? 1 : 0;
    ++steps;
  });
  state.counters["rotated"] = static_cast<double>(rotated) / static_cast<double>(steps);
  // Spoken messages per frame: each message's text is the one allocation a frame may make
  // (Decision::speech is a std::string longer than the small-string buffer).
  state.counters["messages"] = static_cast<double>(messages) / static_cast<double>(steps);
}

/// The whole host with the built-in defaults (far region off).
void host(benchmark::State& state, const char* name, const char* size) {
  host_with(state, RunConfig{}, name, size);
}

/// The whole host with the far region on (far_region_config).
void host_far(benchmark::State& state, const char* name, const char* size) {
  host_with(state, far_region_config(), name, size);
}

/// GroundDetector::process alone (roll, v-disparity, ground line, obstacle map).
void ground(benchmark::State& state, const char* name, const char* size) {
  const Walk& w = walk(name, size);
  const RunConfig config;
  glasses::ground::GroundDetector det(glasses::app::geometry_from(w.calibration.geometry()),
                                      config.ground);
  glasses::ground::ObstacleMap map;
  det.process(w.words[0], map);
  frames_loop(state, w.words.size(), [&](std::size_t i) { det.process(w.words[i], map); });
}

/// The roll stage alone (RollEstimator::estimate, no previous labels).
void roll(benchmark::State& state, const char* name, const char* size) {
  const Walk& w = walk(name, size);
  const RunConfig config;
  const glasses::ground::CameraGeometry g = glasses::app::geometry_from(w.calibration.geometry());
  glasses::ground::RollEstimator re(
      g.width, g.height, static_cast<int>(config.ground.max_disparity_px * 8) + 1, g.cx, g.cy);
  glasses::ground::RollResult rr;
  glasses::ground::Rng rng(1);
  re.estimate(w.words[0], cv::Mat(), 0, config.ground.roll, rng, rr);
  frames_loop(state, w.words.size(), [&](std::size_t i) {
    re.estimate(w.words[i], cv::Mat(), 0, config.ground.roll, rng, rr);
  });
}

/// The obstacle map alone (ObstacleMapper::build against the nominal line, with depth).
void obstacle_map(benchmark::State& state, const char* name, const char* size) {
  const Walk& w = walk(name, size);
  const RunConfig config;
  const glasses::ground::CameraGeometry g = glasses::app::geometry_from(w.calibration.geometry());
  glasses::ground::GroundDetector det(g, config.ground);  // for its region top
  glasses::ground::ObstacleMapper mapper(g,
                                         static_cast<int>(config.ground.max_disparity_px * 8) + 1);
  glasses::ground::ObstacleMap map;
  const glasses::ground::GroundLine line = glasses::ground::nominal_ground_line(g);
  mapper.build(w.words[0], det.region_top(), line, g.height_m, config.ground.obstacle, map);
  frames_loop(state, w.words.size(), [&](std::size_t i) {
    mapper.build(w.words[i], det.region_top(), line, g.height_m, config.ground.obstacle, map);
  });
}

/// Feedback::update alone, on the obstacle maps the ground stage made of the walk's frames.
void feedback(benchmark::State& state, const char* name, const char* size) {
  const Walk& w = walk(name, size);
  const RunConfig config;
  glasses::ground::GroundDetector det(glasses::app::geometry_from(w.calibration.geometry()),
                                      config.ground);
  std::vector<glasses::ground::ObstacleMap> maps(w.words.size());
  for (std::size_t i = 0; i < w.words.size(); ++i) det.process(w.words[i], maps[i]);
  glasses::feedback::Feedback fb(config.feedback);
  fb.update(maps[0], 0);
  double t_ms = 0;
  long decisions = 0;
  frames_loop(state, maps.size(), [&](std::size_t i) {
    t_ms += 1000.0 / w.fps;
    decisions += fb.update(maps[i], t_ms).motors[1] ? 1 : 0;
  });
  benchmark::DoNotOptimize(decisions);
}

}  // namespace

#define GLASSES_HOST_BENCH(stage)                                         \
  BENCHMARK_CAPTURE(stage, courtyard_320x240, "courtyard", "320x240")     \
      ->Unit(benchmark::kMicrosecond);                                    \
  BENCHMARK_CAPTURE(stage, courtyard_752x480, "courtyard", "752x480")     \
      ->Unit(benchmark::kMicrosecond);                                    \
  BENCHMARK_CAPTURE(stage, head_motion_320x240, "head_motion", "320x240") \
      ->Unit(benchmark::kMicrosecond);                                    \
  BENCHMARK_CAPTURE(stage, head_motion_752x480, "head_motion", "752x480") \
      ->Unit(benchmark::kMicrosecond)

GLASSES_HOST_BENCH(host);
GLASSES_HOST_BENCH(host_far);
GLASSES_HOST_BENCH(ground);
GLASSES_HOST_BENCH(roll);
GLASSES_HOST_BENCH(obstacle_map);
GLASSES_HOST_BENCH(feedback);

int main(int argc, char** argv) {
  glasses::stereo::register_builtin_engines();  // "fast", as the programs' main() does
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    benchmark::RunSpecifiedBenchmarks();
  } catch (const std::exception& e) {  // a bad built-in configuration or scenario: one line
    std::fprintf(stderr, "bench_host: %s\n", e.what());
    return 1;
  }
  benchmark::Shutdown();
  return 0;
}

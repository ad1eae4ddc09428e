// SPDX-License-Identifier: Apache-2.0
// The aid's real stream (issue 15, item 3): the frames of sim/scenarios/default_walk.yaml, rendered
// once into memory (320x240, and 752x480 with the glasses' native nominal calibration), then the
// whole aid of `glasses run` / `glasses sim evaluate` (app::Aid: fast engine -> ground detector ->
// feedback) frame after frame, in three arrangements:
//   one_thread    Aid with 1 engine thread: each frame's stereo, ground and feedback in turn;
//   split         Aid with 2 engine threads on each frame (the row wavefront: latency);
//   in_flight     a 2-thread FastEngine with two frames in flight (submit/collect: throughput) and
//                 the aid's ground and feedback stages on the main thread as each frame arrives.
// Counters: ms_per_frame = wall time of the stream / frames (throughput), latency_ms = median time
// from handing a frame to the aid to its motor decision, fps = frames per second.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "aid.hpp"
#include "glasses/sim/scenario.hpp"
#include "glasses/sim/scene.hpp"
#include "glasses/stereo/engine.hpp"
#include "glasses/stereo/fast_engine.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using glasses::app::Aid;
using glasses::app::AidOptions;
using glasses::app::RunConfig;

constexpr int kFrames = 60;  // 3 s of the walk at 20 fps

struct Stream {
  std::vector<cv::Mat> left, right;
  glasses::calib::StereoCalibration calibration;
  double fps = 20;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The walk's first kFrames frames (every second one, so that they differ), rendered once.
const Stream& stream(bool native) {
  static std::unique_ptr<Stream> streams[2];
  std::unique_ptr<Stream>& s = streams[native ? 1 : 0];
  if (s) return *s;
  const std::string root = GLASSES_SOURCE_DIR;
  const std::string path = root + "/sim/scenarios/default_walk.yaml";
  std::string text = read_text(path);
  if (native)
    text += "\nrig: {calibration: " + root + "/host/calib/default/glasses-752x480.yaml}\n";
  auto scenario =
      std::make_shared<const glasses::sim::Scenario>(glasses::sim::parse_scenario(text, path));
  glasses::sim::Renderer renderer(scenario);
  s = std::make_unique<Stream>();
  s->calibration = renderer.calibration();
  s->fps = renderer.fps();
  glasses::sim::SimFrame frame;
  for (int i = 0; i < kFrames; ++i) {
    renderer.render(std::min(2 * i, renderer.frame_count() - 1), frame);
    s->left.push_back(frame.left.clone());
    s->right.push_back(frame.right.clone());
  }
  return *s;
}

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

void report(benchmark::State& state, double wall_ms, std::vector<double>& latencies) {
  std::nth_element(latencies.begin(), latencies.begin() + latencies.size() / 2, latencies.end());
  const double frames = static_cast<double>(latencies.size());
  state.counters["ms_per_frame"] = wall_ms / frames;
  state.counters["fps"] = 1000.0 * frames / wall_ms;
  state.counters["latency_ms"] = latencies[latencies.size() / 2];
}

/// one_thread / split: the aid as `glasses run` runs it, compute() per frame.
void aid_compute(benchmark::State& state, bool native, int threads) {
  const Stream& s = stream(native);
  AidOptions options;
  options.threads = threads;
  options.rectified = true;  // the renderer draws rectified pairs
  Aid aid(RunConfig{}, s.calibration, options);
  aid.process_stereo(s.left[0], s.right[0], 0);  // the first frame allocates
  std::vector<double> latencies(s.left.size());
  double wall_ms = 0;
  int decisions = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    for (std::size_t i = 0; i < s.left.size(); ++i) {
      const auto t = Clock::now();
      const auto& step = aid.process_stereo(s.left[i], s.right[i], 1000.0 * i / s.fps);
      decisions += step.decision.motors[0] ? 1 : 0;
      latencies[i] = ms_since(t);
    }
    wall_ms = ms_since(t0);
  }
  benchmark::DoNotOptimize(decisions);
  report(state, wall_ms, latencies);
}

/// in_flight: two frames in the engine at once; ground and feedback on the main thread in order.
void aid_in_flight(benchmark::State& state, bool native) {
  const Stream& s = stream(native);
  const RunConfig config;
  AidOptions host_options;
  host_options.stereo = false;  // the host stages only: they get the engine's words
  Aid aid(config, s.calibration, host_options);
  glasses::stereo::EngineOptions engine_options;
  engine_options.config = config.stereo;
  engine_options.config.width = s.left[0].cols;
  engine_options.config.height = s.left[0].rows;
  engine_options.threads = 2;
  glasses::stereo::FastEngine engine(engine_options);
  cv::Mat words[2];
  engine.submit(s.left[0], s.right[0], words[0]);  // the first frames allocate
  engine.collect();
  engine.submit(s.left[0], s.right[0], words[1]);
  engine.collect();
  const std::size_t n = s.left.size();
  std::vector<Clock::time_point> handed(n);
  std::vector<double> latencies(n);
  double wall_ms = 0;
  int decisions = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    std::size_t next_done = 0;
    const auto finish_oldest = [&] {
      engine.collect();
      const auto& step = aid.process_disparity(words[next_done % 2], 1000.0 * next_done / s.fps);
      decisions += step.decision.motors[0] ? 1 : 0;
      latencies[next_done] = ms_since(handed[next_done]);
      ++next_done;
    };
    for (std::size_t i = 0; i < n; ++i) {
      if (engine.frames_in_flight() == 2) finish_oldest();
      handed[i] = Clock::now();
      engine.submit(s.left[i], s.right[i], words[i % 2]);
    }
    while (next_done < n) finish_oldest();
    wall_ms = ms_since(t0);
  }
  benchmark::DoNotOptimize(decisions);
  report(state, wall_ms, latencies);
}

}  // namespace

BENCHMARK_CAPTURE(aid_compute, one_thread_320x240, false, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(aid_compute, split_320x240, false, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(aid_in_flight, in_flight_320x240, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(aid_compute, one_thread_752x480, true, 1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(aid_compute, split_752x480, true, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(aid_in_flight, in_flight_752x480, true)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  glasses::stereo::register_builtin_engines();  // "fast", as the programs' main() does
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

// SPDX-License-Identifier: Apache-2.0
// ms per rendered frame of the standard scenarios (left + right image with all imaging effects,
// disparity, labels, object ids and the frame truth), one core. Target: <= 5 ms at 320x240.
#include <benchmark/benchmark.h>

#include <string>

#include "glasses/sim/scene.hpp"

namespace {

void render_scenario(benchmark::State& state, const std::string& name) {
  glasses::sim::Renderer renderer(
      glasses::sim::load_scenario(std::string(GLASSES_SCENARIO_DIR) + "/" + name + ".yaml"));
  glasses::sim::SimFrame frame;
  renderer.render(0, frame);  // the first frame allocates the buffers
  int index = 0;
  for (auto _ : state) {
    renderer.render(index, frame);
    benchmark::DoNotOptimize(frame.left.data);
    index = (index + 7) % renderer.frame_count();
  }
}

}  // namespace

BENCHMARK_CAPTURE(render_scenario, default_walk, std::string("default_walk"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_scenario, courtyard, std::string("courtyard"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_scenario, corridor, std::string("corridor"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_scenario, dropoffs, std::string("dropoffs"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(render_scenario, head_motion, std::string("head_motion"))
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

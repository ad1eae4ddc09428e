// SPDX-License-Identifier: Apache-2.0
// Verilator speed of the stereo_top speed builds (d64_9x7_fast at F = 1 and the folded
// d64_9x7_f4_fast at F = 4): simulated clocks and pixels per second of CPU time for one 640x480 D64
// frame on one core (glasses::rtl::run_frame: reset, the register writes, W*H input steps of F
// clocks, the LAT flush). Counters "cycles_per_s", "pixels_per_s".
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <string>

#include "glasses/rtl/dut.hpp"
#include "glasses/rtl/harness.hpp"

namespace {

void BM_RtlFrame640x480D64(benchmark::State& state, const std::string& build) {
  auto dut = glasses::rtl::make_dut(build);
  glasses::stereo::StereoConfig c;
  c.width = 640;
  c.height = 480;
  c.disparities = 64;
  cv::Mat left(480, 640, CV_8UC1), right(480, 640, CV_8UC1), disparity;
  cv::randu(left, 0, 256);
  cv::randu(right, 0, 256);
  dut->reset(2);
  std::uint64_t cycles = 0, pixels = 0;
  for (auto _ : state) {
    const std::uint64_t c0 = dut->cycles();
    glasses::rtl::run_frame(*dut, c, nullptr, false, left, right, disparity);
    cycles += dut->cycles() - c0;
    pixels += static_cast<std::uint64_t>(c.width) * static_cast<std::uint64_t>(c.height);
  }
  state.counters["cycles_per_s"] =
      benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
  state.counters["pixels_per_s"] =
      benchmark::Counter(static_cast<double>(pixels), benchmark::Counter::kIsRate);
  state.counters["cycles_per_frame"] =
      static_cast<double>(cycles) / static_cast<double>(state.iterations());
}

}  // namespace

int main(int argc, char** argv) {
  for (const glasses::rtl::BuildInfo& b : glasses::rtl::builds()) {
    if (!b.fast || b.disparities != 64) continue;
    benchmark::RegisterBenchmark(("BM_RtlFrame640x480D64/" + b.name).c_str(), BM_RtlFrame640x480D64,
                                 b.name)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(2);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

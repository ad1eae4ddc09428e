// SPDX-License-Identifier: Apache-2.0
// Per-frame cost of the ground stage on 320x240 synthetic frames (flat ground with boxes, generated
// from the glasses' CameraGeometry): v-disparity, ground RANSAC, roll, rotation, obstacle map and
// the whole GroundDetector::process.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>

#include "glasses/ground/detector.hpp"
#include "glasses/ground/synthetic.hpp"

namespace glasses::ground {
namespace {

cv::Mat frame(double roll_deg) {
  synthetic::Scene s;
  s.noise_px = 0.1;
  s.dropout = 0.02;
  s.roll_rad = roll_deg * std::numbers::pi / 180.0;
  s.boxes = {{-0.25, 0.25, 1.0, 1.3, 0.0, 0.5},
             {0.5, 0.8, 0.8, 1.0, 0.0, 1.0},
             {-0.9, -0.6, 1.2, 1.4, 0.5, 0.7}};
  s.invalid = {cv::Rect(20, 200, 30, 25)};
  cv::Mat d;
  synthetic::render(synthetic::glasses_geometry(), s, d);
  return d;
}

void BM_VDisparity(benchmark::State& state) {
  const CameraGeometry g = synthetic::glasses_geometry();
  const cv::Mat d = frame(0);
  GroundConfig cfg;
  VDisparity vd(g.height, static_cast<int>(cfg.max_disparity_px * 8) + 1, cfg.bin_shift);
  std::vector<WeightedPoint> pts;
  // The detector's extraction: smoothed counts over +-cell_radius_px, local maxima only.
  const int radius = static_cast<int>(std::lround(cfg.cell_radius_px * 8)) >> cfg.bin_shift;
  pts.reserve(VDisparity::max_points(g.height, g.width, vd.bins(), cfg.min_cell_count, radius));
  for (auto _ : state) {
    vd.compute(d, g.height / 2, g.height);
    vd.extract(cfg.min_cell_count, cfg.cell_fraction, radius, cfg.cell_peaks, pts);
    benchmark::DoNotOptimize(pts.data());
  }
  state.counters["points"] = static_cast<double>(pts.size());
}
BENCHMARK(BM_VDisparity);

void BM_GroundRansac(benchmark::State& state) {
  const CameraGeometry g = synthetic::glasses_geometry();
  GroundDetector det(g);
  ObstacleMap map;
  det.process(frame(0), map);
  const std::vector<WeightedPoint> pts = det.points();
  const GroundLine nom = nominal_ground_line(g);
  LineModel model;
  model.min_dx = det.config().min_row_gap;
  model.slope_min = det.config().slope_min_ratio * nom.a;
  model.slope_max = det.config().slope_max_ratio * nom.a;
  RansacConfig cfg = det.config().ransac;
  cfg.threshold = det.ground_threshold_px();
  RobustEstimator<LineModel> est;
  est.reserve(pts.size());
  RansacResult<LineModel::Params> r;
  Rng rng(1);
  double hyp = 0, evals = 0;
  for (auto _ : state) {
    est.estimate(model, pts, cfg, rng, r);
    hyp += r.stats.hypotheses;
    evals += static_cast<double>(r.stats.point_evaluations);
  }
  state.counters["points"] = static_cast<double>(pts.size());
  state.counters["hypotheses"] = benchmark::Counter(hyp, benchmark::Counter::kAvgIterations);
  state.counters["evaluations"] = benchmark::Counter(evals, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_GroundRansac);

void BM_Roll(benchmark::State& state) {
  const CameraGeometry g = synthetic::glasses_geometry();
  const cv::Mat d = frame(static_cast<double>(state.range(0)));
  GroundConfig cfg;
  RollEstimator re(g.width, g.height, static_cast<int>(cfg.max_disparity_px * 8) + 1, g.cx, g.cy);
  RollResult rr;
  Rng rng(1);
  for (auto _ : state) {
    re.estimate(d, cv::Mat(), 0, cfg.roll, rng, rr);
    benchmark::ClobberMemory();  // (DoNotOptimize on a double member miscompiles with 1.7.1)
  }
  state.counters["roll_deg"] = rr.roll_rad * 180 / std::numbers::pi;
  state.counters["found"] = rr.found;
  state.counters["columns"] = rr.columns;
}
BENCHMARK(BM_Roll)->Arg(0)->Arg(10);

void BM_Rotate(benchmark::State& state) {
  const CameraGeometry g = synthetic::glasses_geometry();
  const cv::Mat d = frame(10);
  cv::Mat out(d.size(), CV_16UC1);
  for (auto _ : state) {
    rotate_disparity(d, out, 10 * std::numbers::pi / 180, g.cx, g.cy);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_Rotate);

void BM_ObstacleMap(benchmark::State& state) {
  const CameraGeometry g = synthetic::glasses_geometry();
  const cv::Mat d = frame(0);
  GroundConfig cfg;
  ObstacleMapper mapper(g, static_cast<int>(cfg.max_disparity_px * 8) + 1);
  ObstacleMap map;
  cfg.obstacle.depth = state.range(0) != 0;
  // confidence:0 is the map before the per-pixel confidence (docs/ground.md, "Confidence").
  if (state.range(1) == 0) {
    cfg.obstacle.support_radius_px = 0;
    cfg.obstacle.invalid_ground_fraction = 0;
  }
  for (auto _ : state) {
    mapper.build(d, g.height / 2, nominal_ground_line(g), g.height_m, cfg.obstacle, map);
    benchmark::DoNotOptimize(map.labels.data);
  }
}
BENCHMARK(BM_ObstacleMap)->ArgNames({"depth", "confidence"})->ArgsProduct({{0, 1}, {0, 1}});

// The whole host cost per frame: roll, v-disparity, RANSAC, fallbacks, obstacle map (and depth).
void BM_Detector(benchmark::State& state) {
  const CameraGeometry g = synthetic::glasses_geometry();
  const cv::Mat d = frame(static_cast<double>(state.range(0)));
  GroundConfig cfg;
  // map_top:50: the obstacle map over the lower half only (the ground search region, the
  // default); map_top:0: with the far region (docs/ground.md, "Far region").
  cfg.map_top_fraction = static_cast<double>(state.range(1)) / 100.0;
  GroundDetector det(g, cfg);
  ObstacleMap map;
  det.process(d, map);  // first frame allocates the output
  double found = 0;
  for (auto _ : state) {
    found += det.process(d, map).found;
  }
  state.counters["found"] = benchmark::Counter(found, benchmark::Counter::kAvgIterations);
  state.counters["rotated"] = det.result().rotated;
  state.counters["hypotheses"] = det.result().ground_stats.hypotheses;
}
BENCHMARK(BM_Detector)->ArgNames({"roll_deg", "map_top"})->ArgsProduct({{0, 10}, {0, 50}});

}  // namespace
}  // namespace glasses::ground

BENCHMARK_MAIN();

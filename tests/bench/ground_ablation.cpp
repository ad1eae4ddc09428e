// SPDX-License-Identifier: Apache-2.0
// RANSAC ablation (docs/ground.md): the baseline is standard adaptive RANSAC with a least-squares
// refit of the inliers; each feature of the full estimator (degeneracy check, T(1,1), MSAC, early
// exit, weighted sampling) is added alone to the baseline and removed alone from the full
// estimator, all through RansacConfig's switches of the real estimator. On synthetic
// v-disparity-like lines with 30-70 % inliers and on the v-disparity points of the real scenes.
// Prints markdown tables of mean hypotheses, point evaluations and time per call, line error and
// success rate over many seeds, and a summary over the data sets.
//   bench_ground_ablation [--seeds N] [--data DIR] [--cell-fraction F (real scenes' point
//   selection)] [--source gt|model (real scenes' disparity: ground truth or the stereo model)]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "ablation.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/ground/synthetic.hpp"
#include "glasses/stereo/error.hpp"
#ifdef GLASSES_GROUND_REAL_DATA
#include "real_data.hpp"
#endif

namespace glasses::ground {
namespace {

struct Row {
  double hypotheses = 0, evaluations = 0, micros = 0, success = 0;
  std::vector<double> errors;
};

struct Problem {
  std::vector<WeightedPoint> points;
  LineModel model;
  double a = 0, b = 0;     // truth / reference
  int row0 = 0, rows = 0;  // rows over which the line error is measured
};

double line_error(const Problem& p, double a, double b) {
  double e = 0;
  for (int v : {p.row0, p.row0 + p.rows - 1})
    e = std::max(e, std::abs(a * v + b - (p.a * v + p.b)));
  return e;
}

/// One configuration of the ablation and what it is compared with (-1: nothing).
struct Variant {
  std::string name;
  RansacConfig config;
  int reference = -1;
};

/// The rows: the baseline (standard adaptive RANSAC with a least-squares refit), each feature added
/// alone to it, the full estimator, each feature removed alone from it (plus the refit and the
/// adaptive termination), and the former fixed-count "plain" baseline for comparison.
std::vector<Variant> variants(double threshold, double eps_min) {
  // One hypotheses cap for every row: the fixed count that reaches eta = 0.99 at eps_min with
  // T(1,1) (eps^3), so that no configuration is cut short by the cap before the full one is.
  const int cap = static_cast<int>(std::ceil(required_hypotheses(eps_min, 3, 0.99)));
  std::vector<Variant> v;
  v.push_back({"baseline: adaptive RANSAC + LS refit", testing::baseline(threshold, cap), -1});
  for (int f = 0; f < testing::kFeatures; ++f) {
    RansacConfig c = testing::baseline(threshold, cap);
    testing::set_feature(c, static_cast<testing::Feature>(f), true);
    v.push_back({std::string("baseline + ") + testing::kFeatureNames[f], c, 0});
  }
  const int full = static_cast<int>(v.size());
  v.push_back({"full (all features)", testing::full(threshold, cap), 0});
  for (int f = 0; f < testing::kFeatures; ++f) {
    RansacConfig c = testing::full(threshold, cap);
    testing::set_feature(c, static_cast<testing::Feature>(f), false);
    v.push_back({std::string("full - ") + testing::kFeatureNames[f], c, full});
  }
  RansacConfig no_refit = testing::full(threshold, cap);
  no_refit.refine = false;
  v.push_back({"full - LS refit", no_refit, full});
  RansacConfig fixed = testing::full(threshold, cap);
  fixed.adaptive = false;  // exactly `cap` hypotheses
  v.push_back({"full - adaptive (fixed count)", fixed, full});
  v.push_back({"former plain (fixed count, no refit)", testing::variant(0, threshold, eps_min), 0});
  return v;
}

struct Summary {
  std::string data;
  std::vector<double> evaluations, success, error;  // per variant: mean, %, mean px
};

template <class MakeProblem>
Summary run(const char* title, const char* data_name, int seeds, double threshold, double eps_min,
            double success_px, MakeProblem make) {
  const std::vector<Variant> rows = variants(threshold, eps_min);
  std::printf("\n### %s\n\n", title);
  std::printf(
      "threshold %.3f px, hypotheses cap %d (eta = 0.99 at eps_min = %.2f with T(1,1)), success: "
      "line error <= %.2f px, %d seeds; ratio: point evaluations of the reference row (the "
      "baseline for '+' rows, the full estimator for '-' rows) / this row's\n\n",
      threshold, rows[0].config.max_hypotheses, eps_min, success_px, seeds);
  std::printf(
      "| variant | hypotheses | point evaluations | time/call (us) | line error mean | "
      "median | success |\n|---|---:|---:|---:|---:|---:|---:|\n");
  RobustEstimator<LineModel> est;
  RansacResult<LineModel::Params> r;
  Summary summary;
  summary.data = data_name;
  for (const Variant& variant : rows) {
    Row row;
    for (int seed = 0; seed < seeds; ++seed) {
      const Problem& p = make(seed);
      Rng rng(seed + 1);
      const auto t0 = std::chrono::steady_clock::now();
      est.estimate(p.model, p.points, variant.config, rng, r);
      const auto t1 = std::chrono::steady_clock::now();
      row.micros += std::chrono::duration<double, std::micro>(t1 - t0).count();
      row.hypotheses += r.stats.hypotheses;
      row.evaluations += static_cast<double>(r.stats.point_evaluations);
      const double e = r.found ? line_error(p, r.params[0], r.params[1]) : 1e9;
      row.errors.push_back(e);
      row.success += e <= success_px;
    }
    std::vector<double> sorted = row.errors;
    std::sort(sorted.begin(), sorted.end());
    double mean = 0;
    for (double e : sorted) mean += std::min(e, 100.0);
    summary.evaluations.push_back(row.evaluations / seeds);
    summary.success.push_back(100.0 * row.success / seeds);
    summary.error.push_back(mean / seeds);
    char ratio[32] = "";
    if (variant.reference >= 0) {
      std::snprintf(ratio, sizeof ratio, " (%.2fx)",
                    summary.evaluations[static_cast<std::size_t>(variant.reference)] /
                        summary.evaluations.back());
    }
    std::printf("| %s | %.1f | %.0f%s | %.2f | %.4f | %.4f | %.1f %% |\n", variant.name.c_str(),
                row.hypotheses / seeds, row.evaluations / seeds, ratio, row.micros / seeds,
                mean / seeds, sorted[sorted.size() / 2], summary.success.back());
  }
  return summary;
}

/// Point evaluations, success and mean line error of every variant on every data set in one table.
void print_summary(const std::vector<Summary>& all) {
  if (all.empty()) return;
  const std::vector<Variant> rows = variants(1.0, 0.3);  // names and references only
  std::printf(
      "\n### Summary: point evaluations (ratio to the reference row), success, mean line "
      "error (px)\n\n| variant |");
  for (const Summary& s : all) std::printf(" %s |", s.data.c_str());
  std::printf("\n|---|");
  for (std::size_t i = 0; i < all.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (std::size_t v = 0; v < rows.size(); ++v) {
    std::printf("| %s |", rows[v].name.c_str());
    for (const Summary& s : all) {
      char ratio[32] = "";
      if (rows[v].reference >= 0) {
        std::snprintf(
            ratio, sizeof ratio, " (%.2fx)",
            s.evaluations[static_cast<std::size_t>(rows[v].reference)] / s.evaluations[v]);
      }
      std::printf(" %.0f%s, %.1f %%, %.3f |", s.evaluations[v], ratio, s.success[v], s.error[v]);
    }
    std::printf("\n");
  }
}

void synthetic_tables(int seeds, std::vector<Summary>& out) {
  for (double eps : {0.3, 0.5, 0.7, -1.0}) {
    Problem p;
    p.model.min_dx = 2;
    p.model.slope_min = 0.15;  // half / twice the true slope, as the detector's nominal bounds
    p.model.slope_max = 0.6;
    p.rows = 120;
    char title[128];
    if (eps > 0) {
      std::snprintf(title, sizeof title, "Synthetic line, %.0f %% inliers (200 points)", eps * 100);
    } else {
      std::snprintf(title, sizeof title, "Synthetic line, 30-70 %% inliers (200 points)");
    }
    char data_name[32];
    if (eps > 0) {
      std::snprintf(data_name, sizeof data_name, "synthetic %.0f %%", eps * 100);
    } else {
      std::snprintf(data_name, sizeof data_name, "synthetic 30-70 %%");
    }
    out.push_back(run(title, data_name, seeds, 0.5, 0.3, 1.0, [&](int seed) -> const Problem& {
      Rng data(1000003ULL * (seed + 1));
      const double e = eps > 0 ? eps : 0.3 + 0.4 * data.uniform();
      auto d = synthetic::make_line_data(200, e, 0.3, 2.0, 0.2, 120, 60.0, data);
      p.points = std::move(d.points);
      p.a = 0.3;
      p.b = 2.0;
      return p;
    }));
  }
}

#ifdef GLASSES_GROUND_REAL_DATA
void real_tables(int seeds, double cell_fraction, testing::Source source,
                 std::vector<Summary>& out) {
  for (const char* name : {"kitti", "eth3d"}) {
    auto scene = testing::load_real_scene(name, 0.5, source);
    if (!scene) {
      std::printf("\n(%s: data not found, skipped)\n", name);
      continue;
    }
    GroundConfig cfg;
    cfg.max_disparity_px = scene->max_disparity_px;
    if (cell_fraction > 0) cfg.cell_fraction = cell_fraction;
    GroundDetector det(scene->geometry, cfg);
    ObstacleMap map;
    det.process(scene->input, map);
    cv::Mat mask;
    const GroundLine ref = testing::reference_in_frame(*scene, map.roll_rad, mask);
    Problem p;
    p.points = det.points();
    const GroundLine nom = nominal_ground_line(scene->geometry);
    p.model.min_dx = cfg.min_row_gap;
    p.model.slope_min = cfg.slope_min_ratio * nom.a;
    p.model.slope_max = cfg.slope_max_ratio * nom.a;
    p.a = ref.a;
    p.b = ref.b;
    p.row0 = scene->region_top;
    p.rows = scene->geometry.height - scene->region_top;
    char title[160];
    std::snprintf(title, sizeof title,
                  "%s %s: %zu v-disparity points (roll %.2f deg compensated: %s)", name,
                  testing::to_string(source), p.points.size(), det.result().roll_deg,
                  det.result().rotated ? "yes" : "no");
    std::printf("\n%s: detector line d = %.5f v %+.4f, reference d = %.5f v %+.4f\n", name,
                det.result().a, det.result().b, ref.a, ref.b);
    const std::string data_name = std::string(name) + " " + testing::to_string(source);
    out.push_back(run(title, data_name.c_str(), seeds, det.ground_threshold_px(), 0.2, 0.5,
                      [&](int) -> const Problem& { return p; }));
  }
}
#endif

}  // namespace
}  // namespace glasses::ground

int main(int argc, char** argv) {
  int seeds = 1000;
  double cell_fraction = 0;  // 0: the GroundConfig default
  bool model = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seeds = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--cell-fraction") && i + 1 < argc) {
      cell_fraction = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--source") && i + 1 < argc) {
      const std::string src = argv[++i];
      if (src != "gt" && src != "model") {
        std::fprintf(stderr, "--source must be gt or model\n");
        return 2;
      }
      model = src == "model";
    } else if (!std::strcmp(argv[i], "--data") && i + 1 < argc) {
      setenv("GLASSES_DATA", argv[++i], 1);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--seeds N] [--data DIR] [--cell-fraction F] [--source gt|model]\n",
                   argv[0]);
      return 2;
    }
  }
  try {
    std::printf("## RANSAC ablation (means per call)\n");
    std::vector<glasses::ground::Summary> summaries;
    glasses::ground::synthetic_tables(seeds, summaries);
#ifdef GLASSES_GROUND_REAL_DATA
    glasses::ground::real_tables(seeds, cell_fraction,
                                 model ? glasses::ground::testing::Source::kModel
                                       : glasses::ground::testing::Source::kGroundTruth,
                                 summaries);
#else
    (void)cell_fraction;
    (void)model;
#endif
    glasses::ground::print_summary(summaries);
  } catch (const glasses::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

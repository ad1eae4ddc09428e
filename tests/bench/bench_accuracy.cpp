// SPDX-License-Identifier: Apache-2.0
// Accuracy of the engines on the shared real scenes, with the data README's metrics:
//   build/bin/bench_accuracy [--data DIR] [--engines model,fast,sgbm] [pipeline options] [--json F]
// Every pipeline option of `glasses stereo` is accepted, so each row of the README's table
// "Choosing the pipeline defaults" is one call, e.g. --engines model --uniqueness 5.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "glasses/eval/stereo_scenes.hpp"
#include "glasses/model/model.hpp"
#include "glasses/sgbm/sgbm_engine.hpp"
#include "glasses/stereo/engine.hpp"
#include "glasses/stereo/error.hpp"
#include "stereo_options.hpp"

namespace {

using glasses::eval::StereoScene;
using glasses::eval::StereoScore;

struct Run {
  StereoScore score;
  double ms = 0;
};

Run run_engine(const std::string& engine, const glasses::stereo::StereoConfig& base, int threads,
               const StereoScene& scene, int repeats) {
  glasses::stereo::EngineOptions o;
  o.config = base;
  o.config.width = scene.left.cols;
  o.config.height = scene.left.rows;
  o.config.disparities = scene.disparities;
  o.threads = threads;
  auto e = glasses::stereo::make_engine(engine, o);
  cv::Mat words;
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    e->compute(scene.left, scene.right, words);
    const auto t1 = std::chrono::steady_clock::now();
    times.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(times.begin(), times.end());
  return {glasses::eval::score(scene, words), times[times.size() / 2]};
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  glasses::stereo::register_builtin_engines();
  glasses::model::register_model_engine();
  glasses::sgbm::register_sgbm_engine();
  CLI::App app{"accuracy of the stereo engines on the shared real scenes"};
  std::string data, engines = "model,fast,sgbm", scenes_opt, json_path;
  int repeats = 3;
  glasses::app::StereoOptions pipeline;
  app.add_option(
      "--data", data,
      "folder of the shared stereo data (default: $GLASSES_DATA or ../shared/data/stereo)");
  app.add_option("--engines", engines, "comma-separated engines")->capture_default_str();
  app.add_option("--scenes", scenes_opt, "comma-separated scenes (default: all)");
  app.add_option("--repeats", repeats, "timed runs per engine and scene (median reported)")
      ->capture_default_str();
  app.add_option("--json", json_path, "also write the table as JSON");
  pipeline.add_to(app);
  CLI11_PARSE(app, argc, argv);
  try {
    const std::string dir = glasses::eval::find_data_dir(data);
    if (dir.empty()) throw glasses::Error("no stereo data folder: pass --data or set GLASSES_DATA");
    const auto names = scenes_opt.empty() ? glasses::eval::scene_names() : split(scenes_opt);
    std::vector<StereoScene> scenes;
    for (const auto& n : names) scenes.push_back(glasses::eval::load_scene(dir, n));
    const glasses::stereo::StereoConfig base = pipeline.config(0, 0);
    fmt::print("pipeline: {}   data: {}\n", describe(base), dir);
    fmt::print("{:<14} {:<7} {:>9} {:>9} {:>8} {:>8} {:>10}\n", "scene", "engine", "bad+miss%",
               "bad-est%", "dens%", "mae px", "ms");
    nlohmann::json table = nlohmann::json::array();
    std::map<std::string, double> sums;
    for (const auto& s : scenes) {
      for (const auto& e : split(engines)) {
        const Run r = run_engine(e, base, pipeline.threads, s,
                                 e == "model" || e == "reference" ? 1 : repeats);
        fmt::print("{:<14} {:<7} {:>9.2f} {:>9.2f} {:>8.2f} {:>8.3f} {:>10.1f}\n", s.name, e,
                   r.score.bad_or_missing_pct, r.score.bad_estimates_pct, r.score.density_pct,
                   r.score.mean_abs_error_px, r.ms);
        sums[e] += r.score.bad_or_missing_pct;
        table.push_back({{"scene", s.name},
                         {"engine", e},
                         {"bad_or_missing_pct", r.score.bad_or_missing_pct},
                         {"bad_estimates_pct", r.score.bad_estimates_pct},
                         {"density_pct", r.score.density_pct},
                         {"mean_abs_error_px", r.score.mean_abs_error_px},
                         {"ms", r.ms}});
      }
    }
    for (const auto& [e, sum] : sums) {
      fmt::print("mean bad-or-missing {:<7} {:.2f} %\n", e,
                 sum / static_cast<double>(scenes.size()));
    }
    if (!json_path.empty()) {
      std::ofstream out(json_path);
      out << table.dump(2) << "\n";
    }
  } catch (const glasses::Error& e) {
    std::fprintf(stderr, "bench_accuracy: %s\n", e.what());
    return 2;
  }
  return 0;
}

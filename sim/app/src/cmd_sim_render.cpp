// SPDX-License-Identifier: Apache-2.0
// `glasses sim render --scenario FILE --out DIR [--frames N]`: writes DIR/left/, DIR/right/ (8-bit
// PNG), DIR/gt/ (16-bit PNG words round(8 d), 0 = far), DIR/labels/ (8-bit PNG of TruthLabel),
// DIR/truth.jsonl (one FrameTruth per line) and DIR/calib.yaml. Everything is written into a
// temporary folder next to DIR and renamed at the end, so an error never leaves half an output.
#include "cmd_sim_render.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <system_error>

#include "glasses/calib/calibration.hpp"
#include "glasses/sim/scenario.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::app {

namespace fs = std::filesystem;

nlohmann::json truth_to_json(const sim::FrameTruth& t) {
  nlohmann::json j;
  j["frame"] = t.frame;
  j["t_s"] = t.t_s;
  j["x_m"] = t.x_m;
  j["z_m"] = t.z_m;
  j["heading_deg"] = t.heading_deg;
  j["yaw_deg"] = t.yaw_deg;
  j["roll_deg"] = t.roll_deg;
  j["pitch_deg"] = t.pitch_deg;
  j["camera_height_m"] = t.camera_height_m;
  j["ground_a"] = t.ground_a;
  j["ground_b"] = t.ground_b;
  j["region_hazard_fraction"] = t.region_hazard_fraction;
  j["region_alarm"] = t.region_alarm;
  j["centre_distance_m"] =
      t.centre_distance_m ? nlohmann::json(*t.centre_distance_m) : nlohmann::json(nullptr);
  nlohmann::json objects = nlohmann::json::array();
  for (const sim::ObjectTruth& o : t.objects) {
    objects.push_back({{"id", o.id},
                       {"name", o.name},
                       {"kind", o.kind},
                       {"hanging", o.hanging},
                       {"dropoff", o.dropoff},
                       {"height_m", o.height_m},
                       {"distance_m", o.distance_m},
                       {"pixels", o.pixels},
                       {"region_pixels", o.region_pixels},
                       {"in_range", o.in_range}});
  }
  j["objects"] = std::move(objects);
  return j;
}

namespace {

struct RenderArgs {
  std::string scenario;
  std::string out;
  std::optional<int> frames;  // empty: all
  std::string size;           // empty: the scenario's rig
};

/// Removes the temporary folder unless the render completed.
class TempDir {
 public:
  explicit TempDir(fs::path p) : path_(std::move(p)) {}
  ~TempDir() {
    if (!path_.empty()) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }
  void release() { path_.clear(); }

 private:
  fs::path path_;
};

void write_png(const fs::path& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw Error(fmt::format("cannot write '{}'", path.string()));
}

int run_render(const RenderArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  std::shared_ptr<const sim::Scenario> scenario = sim::load_scenario(a.scenario);
  if (!a.size.empty()) {
    auto with_size = std::make_shared<sim::Scenario>(*scenario);
    sim::set_rig_size(with_size->rig, a.size, "--size");
    scenario = std::move(with_size);
  }
  sim::Renderer renderer(std::move(scenario));
  const int total = renderer.frame_count();
  if (a.frames && (*a.frames < 1 || *a.frames > total)) {
    throw Error(
        fmt::format("--frames {} is outside 1..{} (the scenario's frame count)", *a.frames, total));
  }
  const int count = a.frames ? *a.frames : total;

  // Check the destination before rendering anything.
  const fs::path out = fs::absolute(fs::path(a.out)).lexically_normal();
  const fs::path target = out.filename().empty() ? out.parent_path() : out;
  std::error_code ec;
  if (fs::exists(target, ec)) {
    if (!fs::is_directory(target, ec)) {
      throw Error(fmt::format("--out '{}' exists and is not a folder", a.out));
    }
    if (!fs::is_empty(target, ec) && !fs::exists(target / "truth.jsonl", ec)) {
      throw Error(fmt::format(
          "--out '{}' is a folder that holds no truth.jsonl: not overwritten (remove it or "
          "choose another)",
          a.out));
    }
  }
  fs::create_directories(target.parent_path(), ec);
  if (ec) {
    throw Error(fmt::format("cannot create the folder '{}': {}", target.parent_path().string(),
                            ec.message()));
  }
  TempDir tmp(target.parent_path() /
              fmt::format(".{}.partial-{}", target.filename().string(), ::getpid()));
  fs::remove_all(tmp.path(), ec);
  for (const char* sub : {"left", "right", "gt", "labels"}) {
    fs::create_directories(tmp.path() / sub, ec);
    if (ec) {
      throw Error(fmt::format("cannot create '{}': {}", (tmp.path() / sub).string(), ec.message()));
    }
  }

  calib::write_calibration((tmp.path() / "calib.yaml").string(), renderer.calibration());
  std::ofstream truth(tmp.path() / "truth.jsonl");
  if (!truth) throw Error(fmt::format("cannot write '{}'", (tmp.path() / "truth.jsonl").string()));
  sim::SimFrame frame;
  for (int i = 0; i < count; ++i) {
    renderer.render(i, frame);
    const std::string file = fmt::format("{:06d}.png", i);
    write_png(tmp.path() / "left" / file, frame.left);
    write_png(tmp.path() / "right" / file, frame.right);
    write_png(tmp.path() / "gt" / file, frame.disparity_words);
    write_png(tmp.path() / "labels" / file, frame.labels);
    truth << truth_to_json(frame.truth).dump() << '\n';
    if (!truth) {
      throw Error(fmt::format("cannot write '{}'", (tmp.path() / "truth.jsonl").string()));
    }
  }
  truth.close();
  if (!truth) throw Error(fmt::format("cannot write '{}'", (tmp.path() / "truth.jsonl").string()));

  // Replace a previous render only now that the new one is complete.
  if (fs::exists(target, ec)) {
    const fs::path old =
        target.parent_path() / fmt::format(".{}.old-{}", target.filename().string(), ::getpid());
    fs::rename(target, old, ec);
    if (ec) throw Error(fmt::format("cannot replace '{}': {}", a.out, ec.message()));
    fs::rename(tmp.path(), target, ec);
    if (ec) {
      std::error_code ec2;
      fs::rename(old, target, ec2);
      throw Error(fmt::format("cannot move the render to '{}': {}", a.out, ec.message()));
    }
    fs::remove_all(old, ec);
  } else {
    fs::rename(tmp.path(), target, ec);
    if (ec) throw Error(fmt::format("cannot move the render to '{}': {}", a.out, ec.message()));
  }
  tmp.release();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("rendered %d frames of '%s' (%dx%d, %.0f fps) into %s in %.2f s\n", count,
              renderer.name().c_str(), renderer.size().width, renderer.size().height,
              renderer.fps(), a.out.c_str(), s);
  return kExitOk;
}

}  // namespace

void add_sim_render(CLI::App& sim, CommandRunner& run) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = sim.add_subcommand(
      "render", "render a scenario into a stereo folder with its truth (left, right, gt, labels)");
  cmd->add_option("--scenario", args->scenario, "scenario file (YAML, docs/simulator.md)")
      ->required();
  cmd->add_option("--out", args->out, "output folder (replaced when it holds a previous render)")
      ->required();
  cmd->add_option("--frames", args->frames, "render only the first N frames (default: all)");
  cmd->add_option("--size", args->size,
                  "sensor size with its shipped nominal calibration: 320x240 or 752x480 (native); "
                  "default: the scenario's rig");
  cmd->callback([args, &run] { run = [args] { return run_render(*args); }; });
}

}  // namespace glasses::app

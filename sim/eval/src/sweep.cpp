// SPDX-License-Identifier: Apache-2.0
#include "glasses/eval/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "glasses/calib/calibration.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double share(long part, long whole) {
  return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : kNaN;
}

std::string pct(double v, int decimals = 1) {
  return std::isnan(v) ? std::string("-") : fmt::format("{:.{}f}", 100.0 * v, decimals);
}

std::string rate(const Rate& r) {
  return r.total == 0 ? std::string("-") : fmt::format("{:.0f} ({})", 100.0 * r.value(), r.total);
}

std::string walk_name(const std::string& base, const SweepPoint& p, std::uint64_t seed) {
  return fmt::format("{}:{}:c{:g}:n{:g}:g{:g}o{:g}:b{:g}:a{:g}:s{}", base, texture_name(p.texture),
                     p.contrast, p.noise_sigma, p.right_gain, p.right_offset, p.blur_sigma,
                     p.albedo, seed);
}

/// What the table and the summary need of one walk.
struct WalkFigures {
  double worst_on = kNaN;       ///< the worst region's motor-on share of obstacle-free time
  double all_on = kNaN;         ///< all three motors on, share of obstacle-free time
  double false_per_min = kNaN;  ///< false turn-ons per minute in obstacle-free stretches
  double cannot_see = kNaN;     ///< time under the cue (any region), share of all frames
  std::vector<double> ratios;   ///< warning distance / visibility distance per object
  bool meets = false;  ///< in_target: the three targets; unseeable: the cue, never all three on
};

WalkFigures figures(const SweepPoint& p, const EvalCounts& c) {
  WalkFigures f;
  for (long m : c.free_motor_frames) {
    const double v = share(m, c.free_frames);
    if (!std::isnan(v)) f.worst_on = std::isnan(f.worst_on) ? v : std::max(f.worst_on, v);
  }
  f.all_on = share(c.free_all_motor_frames, c.free_frames);
  f.false_per_min = c.free_seconds > 0
                        ? static_cast<double>(c.false_alarms_free) / (c.free_seconds / 60.0)
                        : kNaN;
  f.cannot_see = share(c.cannot_see_frames, c.frames);
  for (const Warning& w : c.warnings)
    if (w.visibility_m > 0)
      f.ratios.push_back(w.signalled ? w.signal_distance_m / w.visibility_m : 0);
  if (p.unseeable()) {
    // The cue for at least half of the time, never all three motors on without cause.
    f.meets = !(f.cannot_see < 0.5 - 1e-12) && c.all_three_without_cause_frames == 0 &&
              c.free_all_motor_frames == 0;
  } else {
    f.meets = !(f.worst_on > 0.02 + 1e-12) && !(f.false_per_min > 1.0 + 1e-12) &&
              !(f.cannot_see > 0.05 + 1e-12);
  }
  return f;
}

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string ratio_text(const std::vector<double>& r) {
  if (r.empty()) return "-";
  return fmt::format("{:.2f} ({:.2f})", median(r), *std::min_element(r.begin(), r.end()));
}

}  // namespace

SweepGrid parse_sweep_grid(const std::string& text) {
  if (text == "quick") return SweepGrid::kQuick;
  if (text == "full") return SweepGrid::kFull;
  throw Error(fmt::format("--sweep must be quick or full, not '{}'", text));
}

bool SweepPoint::in_target() const {
  return contrast >= 0.4 - 1e-9 && noise_sigma <= 3 + 1e-9;
}

bool SweepPoint::unseeable() const {
  return texture == sim::GroundTexture::kPlain ||
         (contrast <= 0.3 + 1e-9 && noise_sigma >= 5 - 1e-9);
}

const char* texture_name(sim::GroundTexture texture) {
  switch (texture) {
    case sim::GroundTexture::kTiles:
      return "tiles";
    case sim::GroundTexture::kAsphalt:
      return "asphalt";
    case sim::GroundTexture::kGravel:
      return "gravel";
    case sim::GroundTexture::kPlain:
      return "plain";
  }
  return "tiles";
}

std::vector<SweepPoint> sweep_points(SweepGrid grid) {
  std::vector<SweepPoint> points;
  const SweepPoint centre{.texture = sim::GroundTexture::kTiles, .contrast = 0.6, .noise_sigma = 3};
  if (grid == SweepGrid::kQuick) {
    points.push_back({.texture = sim::GroundTexture::kTiles, .contrast = 1.0, .noise_sigma = 1});
    SweepPoint issue = centre;  // the issue's walk: the right camera 5 % darker with an offset
    issue.right_gain = 0.95, issue.right_offset = 6;
    points.push_back(issue);
    points.push_back({.texture = sim::GroundTexture::kPlain, .contrast = 0.3, .noise_sigma = 5});
  } else {
    for (sim::GroundTexture t : {sim::GroundTexture::kTiles, sim::GroundTexture::kAsphalt,
                                 sim::GroundTexture::kGravel, sim::GroundTexture::kPlain})
      for (double c : {0.3, 0.4, 0.6, 1.0})
        for (double n : {1.0, 3.0, 5.0})
          points.push_back({.texture = t, .contrast = c, .noise_sigma = n});
    for (const auto& [gain, offset] : {std::pair{1.0, 0.0}, {0.95, 6.0}, {1.10, -10.0}}) {
      SweepPoint p = centre;
      p.right_gain = gain, p.right_offset = offset;
      points.push_back(p);
    }
    for (double blur : {0.0, 1.2, 2.0}) {
      SweepPoint p = centre;
      p.blur_sigma = blur;
      points.push_back(p);
    }
    for (double albedo : {0.25, 0.80}) {
      SweepPoint p = centre;
      p.albedo = albedo;
      points.push_back(p);
    }
  }
  // Fixed seeds: each point its own (its index); two more seeds of the centre point.
  for (std::size_t i = 0; i < points.size(); ++i) points[i].seed_offset = i + 1;
  if (grid == SweepGrid::kFull) {
    for (std::uint64_t s : {1001u, 1002u}) {
      SweepPoint p = centre;
      p.seed_offset = s;
      points.push_back(p);
    }
  }
  return points;
}

std::vector<SweepWalk> make_sweep(const std::vector<std::shared_ptr<const sim::Scenario>>& bases,
                                  SweepGrid grid) {
  const std::vector<SweepPoint> points = sweep_points(grid);
  std::vector<SweepWalk> walks;
  walks.reserve(bases.size() * points.size());
  for (const auto& base : bases) {
    for (const SweepPoint& p : points) {
      auto s = std::make_shared<sim::Scenario>(*base);
      s->ground.texture = p.texture;
      s->ground.contrast = p.contrast;
      s->ground.albedo = p.albedo;
      s->imaging.noise_sigma = p.noise_sigma;
      s->imaging.right_gain = p.right_gain;
      s->imaging.right_offset = p.right_offset;
      s->imaging.blur_sigma = p.blur_sigma;
      s->seed = base->seed + p.seed_offset;
      s->name = walk_name(base->name, p, s->seed);
      walks.push_back({base->name, p, std::move(s)});
    }
  }
  return walks;
}

void use_rig_calibration(sim::Scenario& scenario, const std::string& path) {
  calib::StereoCalibration c;
  try {
    c = calib::load_calibration(path);
  } catch (const Error& e) {
    throw Error(fmt::format("--rig-calibration '{}' cannot be used: {}", path, e.what()));
  }
  scenario.rig.calibration = path;
  sim::set_rig_geometry(scenario.rig, c.geometry());
}

void print_sweep_table(std::FILE* out, const std::vector<SweepWalk>& walks,
                       const std::vector<ScenarioResult>& results) {
  fmt::print(
      out,
      "| walk | texture | contrast | noise | gain/offset | blur | albedo | frames | motor on "
      "% of free time L/C/R | all three % | false turn-ons /min | cannot see % | >= 0.20 m "
      "at 1-3 m % | 0.10-0.20 m % | poles % | warning / visibility median (worst) | "
      "targets |\n");
  fmt::print(out, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  struct Group {
    std::string name;
    int walks = 0, meet = 0;
    double worst_on = 0, worst_fa = 0, worst_cs = 0, best_cs = 1;
    EvalCounts merged;
  };
  std::array<Group, 3> groups;
  groups[0].name =
      "contrast >= 0.4, noise <= 3 (targets: motor on <= 2 %, <= 1 false turn-on/min, cannot see "
      "<= 5 %)";
  groups[1].name =
      "ground not visible: plain floor, or contrast 0.3 with noise 5 (target: the cannot-see "
      "cue >= 50 % of the time, never all three motors on)";
  groups[2].name = "the rest (noise 5 or contrast 0.3 on a textured ground)";
  const std::size_t n = std::min(walks.size(), results.size());
  for (std::size_t i = 0; i < n; ++i) {
    const SweepPoint& p = walks[i].point;
    const EvalCounts& c = results[i].counts;
    const WalkFigures f = figures(p, c);
    const auto on = [&](std::size_t r) {
      return pct(share(c.free_motor_frames[r], c.free_frames));
    };
    fmt::print(
        out,
        "| {} | {} | {:g} | {:g} | {:g}/{:g} | {:g} | {:g} | {} | {}/{}/{} | {} | {} | {} | "
        "{} | {} | {} | {} | {} |\n",
        walks[i].base, texture_name(p.texture), p.contrast, p.noise_sigma, p.right_gain,
        p.right_offset, p.blur_sigma, p.albedo, c.frames, on(0), on(1), on(2), pct(f.all_on),
        std::isnan(f.false_per_min) ? std::string("-") : fmt::format("{:.1f}", f.false_per_min),
        pct(f.cannot_see), rate(c.standing_020_1to3), rate(c.standing_010_1to3), rate(c.pole_1to3),
        ratio_text(f.ratios),
        p.unseeable()
            ? (f.meets ? "cue, no all-three"
                       : (c.all_three_without_cause_frames > 0 || f.all_on > 0 ? "ALL THREE ON"
                                                                               : "NO CUE"))
            : (p.in_target() ? (f.meets ? "pass" : "MISS") : "-"));
    Group& g = groups[p.unseeable() ? 1 : (p.in_target() ? 0 : 2)];
    ++g.walks;
    g.meet += f.meets ? 1 : 0;
    if (!std::isnan(f.worst_on)) g.worst_on = std::max(g.worst_on, f.worst_on);
    if (!std::isnan(f.false_per_min)) g.worst_fa = std::max(g.worst_fa, f.false_per_min);
    if (!std::isnan(f.cannot_see)) {
      g.worst_cs = std::max(g.worst_cs, f.cannot_see);
      g.best_cs = std::min(g.best_cs, f.cannot_see);
    }
    g.merged += c;
  }
  fmt::print(out, "\n");
  for (const Group& g : groups) {
    if (g.walks == 0) continue;
    const EvalCounts& m = g.merged;
    fmt::print(
        out,
        "{}: {} walks, {} meet the target(s); worst region motor on {} % of free time "
        "(merged: L {} / C {} / R {} %), all three on {} % of free time, worst {:.1f} false "
        "turn-ons/min, cannot see {}-{} % of the time; >= 0.20 m at 1-3 m {}, 0.10-0.20 m "
        "{}, poles {} %\n",
        g.name, g.walks, g.meet, pct(g.worst_on), pct(share(m.free_motor_frames[0], m.free_frames)),
        pct(share(m.free_motor_frames[1], m.free_frames)),
        pct(share(m.free_motor_frames[2], m.free_frames)),
        pct(share(m.free_all_motor_frames, m.free_frames)), g.worst_fa, pct(g.best_cs),
        pct(g.worst_cs), rate(m.standing_020_1to3), rate(m.standing_010_1to3), rate(m.pole_1to3));
  }
}

std::string sweep_json(const std::vector<SweepWalk>& walks,
                       const std::vector<ScenarioResult>& results, const EvalCounts& all,
                       const std::vector<TargetResult>& targets, const std::string& engine) {
  nlohmann::ordered_json j =
      nlohmann::ordered_json::parse(summary_json(results, all, targets, engine));
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  const std::size_t n = std::min(walks.size(), results.size());
  for (std::size_t i = 0; i < n; ++i) {
    const SweepPoint& p = walks[i].point;
    const WalkFigures f = figures(p, results[i].counts);
    list.push_back({{"name", results[i].name},
                    {"base", walks[i].base},
                    {"texture", texture_name(p.texture)},
                    {"contrast", p.contrast},
                    {"noise_sigma", p.noise_sigma},
                    {"right_gain", p.right_gain},
                    {"right_offset", p.right_offset},
                    {"blur_sigma", p.blur_sigma},
                    {"albedo", p.albedo},
                    {"seed", walks[i].scenario->seed},
                    {"in_target", p.in_target()},
                    {"unseeable", p.unseeable()},
                    {"meets_targets", f.meets}});
  }
  j["sweep"] = list;
  return j.dump(2) + "\n";
}

}  // namespace glasses::eval

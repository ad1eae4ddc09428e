// SPDX-License-Identifier: Apache-2.0
// The evaluation sweep (docs/simulator.md, "Sweep"): base walks (scenario files) re-rendered over a
// fixed grid of ground texture, texture contrast, sensor noise, the right camera's gain and offset,
// blur, albedo and seed, generated in code; and the table of what a wearer feels on each walk.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "glasses/eval/aid_eval.hpp"
#include "glasses/sim/scenario.hpp"

namespace glasses::eval {

/// quick: three points (the `make test` subset); full: the whole grid (`make eval-sweep`).
enum class SweepGrid { kQuick, kFull };

/// "quick" or "full"; throws glasses::Error with one line otherwise.
SweepGrid parse_sweep_grid(const std::string& text);

/// One point of the grid: what is set on a base walk (everything else stays as in the file).
struct SweepPoint {
  sim::GroundTexture texture = sim::GroundTexture::kTiles;
  double contrast = 1.0;
  double noise_sigma = 2.0;
  double right_gain = 1.04;
  double right_offset = -3.0;
  double blur_sigma = 0.6;
  double albedo = 0.55;
  std::uint64_t seed_offset = 0;  ///< added to the base walk's seed
  /// The false-alarm targets apply: contrast >= 0.4 and noise <= 3.
  [[nodiscard]] bool in_target() const;
  /// Where the ground cannot be seen: contrast 0.3 with noise 5, or the plain floor.
  [[nodiscard]] bool unseeable() const;
};

/// The grid, in a fixed order: every texture x contrast {0.3, 0.4, 0.6, 1.0} x noise {1, 3, 5}
/// with the default imaging, then one factor at a time around tiles / contrast 0.6 / noise 3
/// (gain/offset, blur, albedo, seed). quick: three points of it.
std::vector<SweepPoint> sweep_points(SweepGrid grid);

const char* texture_name(sim::GroundTexture texture);

/// One walk of the sweep: the base walk with the point applied; its name is
/// "<base>:<texture>:c<contrast>:n<noise>:g<gain>o<offset>:b<blur>:a<albedo>:s<seed>".
struct SweepWalk {
  std::string base;
  SweepPoint point;
  std::shared_ptr<const sim::Scenario> scenario;
};

/// Every base walk at every point (bases outer, points inner).
std::vector<SweepWalk> make_sweep(const std::vector<std::shared_ptr<const sim::Scenario>>& bases,
                                  SweepGrid grid);

/// Replaces the scenario's rig by the rectified calibration in `path` (size, focal length,
/// principal point, baseline, mounting height and tilt), as `rig: {calibration: ...}` does.
/// Throws glasses::Error with one line.
void use_rig_calibration(sim::Scenario& scenario, const std::string& path);

/// One markdown row per walk (results in the order of `walks`), then the summary per group.
void print_sweep_table(std::FILE* out, const std::vector<SweepWalk>& walks,
                       const std::vector<ScenarioResult>& results);

/// summary_json plus a "sweep" array (one entry per walk: base, the point's values, in_target).
std::string sweep_json(const std::vector<SweepWalk>& walks,
                       const std::vector<ScenarioResult>& results, const EvalCounts& all,
                       const std::vector<TargetResult>& targets, const std::string& engine);

}  // namespace glasses::eval

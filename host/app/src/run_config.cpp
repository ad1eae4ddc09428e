// SPDX-License-Identifier: Apache-2.0
#include "run_config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

#include "glasses/stereo/error.hpp"

namespace glasses::app {
namespace {

using Setter = std::function<std::string(RunConfig&, const std::string&)>;

bool parse_double(const std::string& s, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size() && std::isfinite(out);
  } catch (const std::exception&) {
    return false;
  }
}

bool parse_int(const std::string& s, int& out) {
  const auto* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, out);
  return r.ec == std::errc() && r.ptr == end;
}

bool parse_bool(const std::string& s, bool& out) {
  if (s == "true" || s == "on" || s == "1" || s == "yes") {
    out = true;
    return true;
  }
  if (s == "false" || s == "off" || s == "0" || s == "no") {
    out = false;
    return true;
  }
  return false;
}

template <typename Member>
Setter number(Member member) {
  return [member](RunConfig& c, const std::string& v) -> std::string {
    auto& field = std::invoke(member, c);
    using T = std::remove_reference_t<decltype(field)>;
    if constexpr (std::is_same_v<T, bool>) {
      return parse_bool(v, field) ? "" : "must be true or false";
    } else if constexpr (std::is_same_v<T, int>) {
      return parse_int(v, field) ? "" : "must be a whole number";
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      int x = 0;
      if (!parse_int(v, x) || x < 0) return "must be a whole number >= 0";
      field = static_cast<std::uint64_t>(x);
      return "";
    } else {
      return parse_double(v, field) ? "" : "must be a number";
    }
  };
}

// Member accessors as lambdas, so nested structs need no pointer-to-member chains.
#define GLASSES_FIELD(expr) number([](RunConfig & c) -> auto& { return c.expr; })

void add_ransac(std::map<std::string, Setter>& m, const std::string& prefix,
                ground::RansacConfig& (*get)(RunConfig&)) {
  m[fmt::format("{}threshold", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).threshold; });
  m[fmt::format("{}degeneracy_check", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).degeneracy_check; });
  m[fmt::format("{}pretest", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).pretest; });
  m[fmt::format("{}pretest_points", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).pretest_points; });
  m[fmt::format("{}msac", prefix)] = number([get](RunConfig & c) -> auto& { return get(c).msac; });
  m[fmt::format("{}adaptive", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).adaptive; });
  m[fmt::format("{}confidence", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).confidence; });
  m[fmt::format("{}max_hypotheses", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).max_hypotheses; });
  m[fmt::format("{}early_exit", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).early_exit; });
  m[fmt::format("{}refine", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).refine; });
  m[fmt::format("{}weighted_sampling", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).weighted_sampling; });
  m[fmt::format("{}refine_iterations", prefix)] =
      number([get](RunConfig & c) -> auto& { return get(c).refine_iterations; });
}

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table = [] {
    std::map<std::string, Setter> m;
    // stereo
    m["stereo.disparities"] = GLASSES_FIELD(stereo.disparities);
    m["stereo.census"] = [](RunConfig& c, const std::string& v) -> std::string {
      return stereo::parse_census_window(v, c.stereo.census) ? "" : "must be 5x5, 7x7 or 9x7";
    };
    m["stereo.fit"] = [](RunConfig& c, const std::string& v) -> std::string {
      return stereo::parse_subpixel_fit(v, c.stereo.fit) ? "" : "must be equiangular or parabola";
    };
    m["stereo.p1"] = GLASSES_FIELD(stereo.p1);
    m["stereo.p2"] = GLASSES_FIELD(stereo.p2);
    m["stereo.edge_threshold"] = GLASSES_FIELD(stereo.edge_threshold);
    m["stereo.uniqueness"] = GLASSES_FIELD(stereo.uniqueness);
    m["stereo.lr_tolerance"] = GLASSES_FIELD(stereo.lr_tolerance);
    m["stereo.median"] = GLASSES_FIELD(stereo.median);
    // ground
    m["ground.region_top_fraction"] = GLASSES_FIELD(ground.region_top_fraction);
    m["ground.map_top_fraction"] = GLASSES_FIELD(ground.map_top_fraction);
    m["ground.map_max_distance_m"] = GLASSES_FIELD(ground.map_max_distance_m);
    m["ground.map_min_disparity_px"] = GLASSES_FIELD(ground.map_min_disparity_px);
    m["ground.bin_shift"] = GLASSES_FIELD(ground.bin_shift);
    m["ground.max_disparity_px"] = GLASSES_FIELD(ground.max_disparity_px);
    m["ground.min_cell_count"] = GLASSES_FIELD(ground.min_cell_count);
    m["ground.cell_fraction"] = GLASSES_FIELD(ground.cell_fraction);
    m["ground.cell_radius_px"] = GLASSES_FIELD(ground.cell_radius_px);
    m["ground.cell_peaks"] = GLASSES_FIELD(ground.cell_peaks);
    m["ground.threshold_rows"] = GLASSES_FIELD(ground.threshold_rows);
    m["ground.min_row_gap"] = GLASSES_FIELD(ground.min_row_gap);
    m["ground.slope_min_ratio"] = GLASSES_FIELD(ground.slope_min_ratio);
    m["ground.slope_max_ratio"] = GLASSES_FIELD(ground.slope_max_ratio);
    m["ground.min_inlier_row_fraction"] = GLASSES_FIELD(ground.min_inlier_row_fraction);
    m["ground.min_inliers"] = GLASSES_FIELD(ground.min_inliers);
    m["ground.min_height_m"] = GLASSES_FIELD(ground.min_height_m);
    m["ground.max_height_m"] = GLASSES_FIELD(ground.max_height_m);
    m["ground.max_previous_frames"] = GLASSES_FIELD(ground.max_previous_frames);
    m["ground.seed"] = GLASSES_FIELD(ground.seed);
    add_ransac(m, "ground.ransac.",
               [](RunConfig& c) -> ground::RansacConfig& { return c.ground.ransac; });
    m["ground.roll.enabled"] = GLASSES_FIELD(ground.roll.enabled);
    m["ground.roll.threshold_px"] = GLASSES_FIELD(ground.roll.threshold_px);
    m["ground.roll.max_deg"] = GLASSES_FIELD(ground.roll.max_deg);
    m["ground.roll.scan_top_fraction"] = GLASSES_FIELD(ground.roll.scan_top_fraction);
    m["ground.roll.mode_top_fraction"] = GLASSES_FIELD(ground.roll.mode_top_fraction);
    m["ground.roll.mode_bottom_fraction"] = GLASSES_FIELD(ground.roll.mode_bottom_fraction);
    m["ground.roll.mode_areas"] = GLASSES_FIELD(ground.roll.mode_areas);
    m["ground.roll.min_mode_pixels"] = GLASSES_FIELD(ground.roll.min_mode_pixels);
    m["ground.roll.band_px"] = GLASSES_FIELD(ground.roll.band_px);
    m["ground.roll.band_rows"] = GLASSES_FIELD(ground.roll.band_rows);
    m["ground.roll.min_column_count"] = GLASSES_FIELD(ground.roll.min_column_count);
    m["ground.roll.min_columns"] = GLASSES_FIELD(ground.roll.min_columns);
    m["ground.roll.min_dx"] = GLASSES_FIELD(ground.roll.min_dx);
    add_ransac(m, "ground.roll.ransac.",
               [](RunConfig& c) -> ground::RansacConfig& { return c.ground.roll.ransac; });
    m["ground.obstacle.obstacle_tolerance_m"] = GLASSES_FIELD(ground.obstacle.obstacle_tolerance_m);
    m["ground.obstacle.dropoff_tolerance_m"] = GLASSES_FIELD(ground.obstacle.dropoff_tolerance_m);
    m["ground.obstacle.min_margin_px"] = GLASSES_FIELD(ground.obstacle.min_margin_px);
    m["ground.obstacle.far_margin_px"] = GLASSES_FIELD(ground.obstacle.far_margin_px);
    m["ground.obstacle.line_slope_error"] = GLASSES_FIELD(ground.obstacle.line_slope_error);
    m["ground.obstacle.near_field_m"] = GLASSES_FIELD(ground.obstacle.near_field_m);
    m["ground.obstacle.invalid_block_px"] = GLASSES_FIELD(ground.obstacle.invalid_block_px);
    m["ground.obstacle.invalid_block_fraction"] =
        GLASSES_FIELD(ground.obstacle.invalid_block_fraction);
    m["ground.obstacle.left_border_margin_px"] =
        GLASSES_FIELD(ground.obstacle.left_border_margin_px);
    m["ground.obstacle.speckle_radius_px"] = GLASSES_FIELD(ground.obstacle.speckle_radius_px);
    m["ground.obstacle.min_obstacle_size_m"] = GLASSES_FIELD(ground.obstacle.min_obstacle_size_m);
    m["ground.obstacle.min_dropoff_size_m"] = GLASSES_FIELD(ground.obstacle.min_dropoff_size_m);
    m["ground.obstacle.support_radius_px"] = GLASSES_FIELD(ground.obstacle.support_radius_px);
    m["ground.obstacle.support_step_px"] = GLASSES_FIELD(ground.obstacle.support_step_px);
    m["ground.obstacle.support_tolerance_px"] = GLASSES_FIELD(ground.obstacle.support_tolerance_px);
    m["ground.obstacle.min_support"] = GLASSES_FIELD(ground.obstacle.min_support);
    m["ground.obstacle.invalid_ground_fraction"] =
        GLASSES_FIELD(ground.obstacle.invalid_ground_fraction);
    // feedback: its own key table
    for (std::string_view k : feedback::FeedbackConfig::keys()) {
      const std::string key(k);
      m[fmt::format("feedback.{}", key)] = [key](RunConfig& c,
                                                 const std::string& v) -> std::string {
        std::string e = c.feedback.set(key, v);
        // FeedbackConfig's message already names its key; keep only the reason here.
        const auto colon = e.find(": ");
        return e.empty() || colon == std::string::npos ? e : e.substr(colon + 2);
      };
    }
    // run
    m["run.queue_frames"] = GLASSES_FIELD(queue_frames);
    m["run.fps"] = GLASSES_FIELD(fps);
    m["run.self_test"] = GLASSES_FIELD(self_test);
    m["run.ready_phrase"] = [](RunConfig& c, const std::string& v) -> std::string {
      c.ready_phrase = v;
      return "";
    };
    return m;
  }();
  return table;
}

#undef GLASSES_FIELD

void flatten(const YAML::Node& node, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      flatten(kv.second, prefix.empty() ? key : fmt::format("{}.{}", prefix, key), out);
    }
  } else if (node.IsScalar()) {
    out.emplace_back(prefix, node.as<std::string>());
  } else if (node.IsSequence()) {
    std::string joined;
    for (const auto& item : node) {
      if (!item.IsScalar()) throw Error(fmt::format("key '{}' holds a nested list", prefix));
      joined = joined.empty() ? item.as<std::string>()
                              : fmt::format("{},{}", joined, item.as<std::string>());
    }
    out.emplace_back(prefix, joined);
  } else if (!node.IsNull()) {
    throw Error(fmt::format("key '{}' has no value", prefix));
  }
}

}  // namespace

std::string RunConfig::set(const std::string& key, const std::string& value) {
  const auto& table = setters();
  auto it = table.find(key);
  if (it == table.end()) return fmt::format("unknown key '{}'", key);
  const std::string problem = it->second(*this, value);
  return problem.empty() ? "" : fmt::format("{} {} (got '{}')", key, problem, value);
}

std::string RunConfig::validate() const {
  std::string e = stereo.validate_parameters();
  if (!e.empty()) return fmt::format("stereo: {}", e);
  if (auto issue = ground.validate())
    return fmt::format("ground.{} must be in {}", issue->key, issue->allowed);
  e = feedback.validate();
  if (!e.empty()) return fmt::format("feedback: {}", e);
  if (queue_frames < 1 || queue_frames > 64)
    return fmt::format("run.queue_frames must be in 1..64, not {}", queue_frames);
  if (!(fps > 0 && fps <= 1000)) return fmt::format("run.fps must be in (0, 1000], not {}", fps);
  return {};
}

std::vector<std::string> RunConfig::keys() {
  std::vector<std::string> k;
  for (const auto& [key, setter] : setters()) k.push_back(key);
  return k;
}

void load_run_config(const std::string& path, RunConfig& config) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(fmt::format("config file '{}' does not exist", path));
  std::vector<std::pair<std::string, std::string>> entries;
  try {
    flatten(YAML::LoadFile(path), "", entries);
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("config {}: not valid YAML (line {})", path, e.mark.line + 1));
  } catch (const Error& e) {
    throw Error(fmt::format("config {}: {}", path, e.what()));
  }
  for (const auto& [key, value] : entries) {
    const std::string problem = config.set(key, value);
    if (!problem.empty()) throw Error(fmt::format("config {}: {}", path, problem));
  }
  const std::string problem = config.validate();
  if (!problem.empty()) throw Error(fmt::format("config {}: {}", path, problem));
}

}  // namespace glasses::app

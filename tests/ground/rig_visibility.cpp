// SPDX-License-Identifier: Apache-2.0
// What the rig can see (docs/rig-geometry.md): for each calibration, tilt and focal scale, the
// ground range and the farthest distance of each hanging clearance, in the whole image and in the
// ground stage's analysed region, and per distance the lowest and highest visible height. Computed
// from the geometry (glasses::ground::visible_distances / visible_heights), printed as markdown.
//   rig_visibility [--calib FILE]... [--tilt DEG]... [--focal-scale S]... [--region-top F]
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "glasses/calib/calibration.hpp"
#include "glasses/ground/detector.hpp"
#include "glasses/ground/geometry.hpp"
#include "glasses/stereo/error.hpp"

namespace {

using glasses::ground::CameraGeometry;

struct Rig {
  std::string label;
  CameraGeometry geometry;
  int region_top = 0;
};

std::string metres(double m) {
  if (std::isinf(m)) return "inf";
  char s[32];
  std::snprintf(s, sizeof s, "%.2f", m);
  return s;
}

std::string range_text(const glasses::ground::DistanceRange& r) {
  if (r.empty()) return "never";
  return metres(r.near_m) + "-" + metres(r.far_m);
}

std::string band_text(const glasses::ground::HeightBand& b) {
  if (!b.visible) return "-";
  return metres(b.lowest_m) + "-" + metres(b.highest_m);
}

void print_summary(const std::vector<Rig>& rigs, const std::vector<double>& clearances) {
  std::printf(
      "\n### Ground range and hanging clearances (forward distance from the camera, m)\n\n"
      "Whole image / analysed region (rows >= region top). A clearance is the height of an "
      "object's underside; it is seen at the distances given.\n\n| rig | vertical field | ground "
      "seen |");
  for (double c : clearances) std::printf(" %.2f m seen |", c);
  std::printf("\n|---|---:|---|");
  for (std::size_t i = 0; i < clearances.size(); ++i) std::printf("---|");
  std::printf("\n");
  for (const Rig& r : rigs) {
    const CameraGeometry& g = r.geometry;
    const double top = 0, bottom = g.height - 1, mid = r.region_top;
    const double field_deg =
        (std::atan((bottom - g.cy) / g.focal_px) - std::atan((top - g.cy) / g.focal_px)) * 180.0 /
        std::numbers::pi;
    std::printf("| %s | %.1f deg | %s / %s |", r.label.c_str(), field_deg,
                range_text(visible_distances(g, 0, top, bottom)).c_str(),
                range_text(visible_distances(g, 0, mid, bottom)).c_str());
    for (double c : clearances) {
      std::printf(" %s / %s |", range_text(visible_distances(g, c, top, bottom)).c_str(),
                  range_text(visible_distances(g, c, mid, bottom)).c_str());
    }
    std::printf("\n");
  }
}

void print_bands(const Rig& r, const std::vector<double>& distances) {
  const CameraGeometry& g = r.geometry;
  std::printf(
      "\n### %s: visible heights above the ground by forward distance (lowest-highest, m; '-': "
      "not seen)\n\n| distance | whole image | analysed region |\n|---:|---|---|\n",
      r.label.c_str());
  for (double x : distances) {
    std::printf("| %.2f m | %s | %s |\n", x,
                band_text(visible_heights(g, x, 0, g.height - 1)).c_str(),
                band_text(visible_heights(g, x, r.region_top, g.height - 1)).c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"visibility of the rig: ground range, hanging clearances, visible heights"};
  std::vector<std::string> calibs{GLASSES_SOURCE_DIR "/host/calib/default/glasses-320x240.yaml",
                                  GLASSES_SOURCE_DIR "/host/calib/default/glasses-752x480.yaml"};
  std::vector<double> tilts;  // empty: each calibration's own tilt
  std::vector<double> focal_scales{1.0};
  std::vector<double> clearances{1.0, 1.25, 1.5, 1.8};
  std::vector<double> distances{0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0};
  double region_top_fraction = glasses::ground::GroundConfig{}.map_top_fraction;
  bool bands = true;
  app.add_option("--calib", calibs, "calibration files (default: the shipped ones)");
  app.add_option("--tilt", tilts, "tilts in degrees down (default: each calibration's)");
  app.add_option("--focal-scale", focal_scales,
                 "focal length factors (< 1: a wider field of view, same image size)");
  app.add_option("--clearance", clearances, "hanging clearances (m)");
  app.add_option("--distance", distances, "forward distances of the height table (m)");
  app.add_option(
         "--region-top", region_top_fraction,
         "analysed region: rows >= this fraction of the height (ground.map_top_fraction) and "
         "within the far limits (ground.map_max_distance_m, map_min_disparity_px)")
      ->check(CLI::Range(0.0, 0.95));
  app.add_flag("!--no-bands", bands, "only the summary table");
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<Rig> rigs;
    for (const std::string& file : calibs) {
      const glasses::calib::RectifiedGeometry rg =
          glasses::calib::load_calibration(file).geometry();
      std::vector<double> rig_tilts =
          tilts.empty() ? std::vector<double>{rg.mount_tilt_deg} : tilts;
      for (double tilt : rig_tilts) {
        for (double scale : focal_scales) {
          if (!(scale > 0)) throw glasses::Error("--focal-scale must be > 0");
          Rig r;
          CameraGeometry& g = r.geometry;
          g.width = rg.width;
          g.height = rg.height;
          g.focal_px = rg.f * scale;
          g.cx = rg.cx;
          g.cy = rg.cy;
          g.baseline_m = rg.baseline_m;
          g.height_m = rg.mount_height_m;
          g.tilt_rad = tilt * std::numbers::pi / 180.0;
          g.validate();
          // The obstacle map's rows (docs/ground.md, "Far region").
          glasses::ground::GroundConfig cfg;
          cfg.region_top_fraction = std::max(cfg.region_top_fraction, region_top_fraction);
          cfg.map_top_fraction = region_top_fraction;
          r.region_top = glasses::ground::GroundDetector(g, cfg).map_top();
          char label[160];
          std::snprintf(label, sizeof label, "%dx%d f %.1f px, tilt %.0f deg, h %.2f m", g.width,
                        g.height, g.focal_px, tilt, g.height_m);
          r.label = label;
          rigs.push_back(r);
        }
      }
    }
    std::printf(
        "## Rig visibility (forward distances; without roll a point's image row does not depend on "
        "its lateral offset)\n");
    print_summary(rigs, clearances);
    if (bands) {
      for (const Rig& r : rigs) print_bands(r, distances);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

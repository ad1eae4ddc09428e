// SPDX-License-Identifier: Apache-2.0
// Scenario files (docs/simulator.md): strict YAML reading, every error one line naming the key.
#include "glasses/sim/scenario.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <set>
#include <sstream>
#include <string_view>

#include "glasses/calib/calibration.hpp"
#include "glasses/sim/scene.hpp"
#include "glasses/stereo/error.hpp"

namespace glasses::sim {

const char* kind_name(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kBox:
      return "box";
    case ObjectKind::kBar:
      return "bar";
    case ObjectKind::kPole:
      return "pole";
    case ObjectKind::kWall:
      return "wall";
    case ObjectKind::kPedestrian:
      return "pedestrian";
    case ObjectKind::kCurb:
      return "curb";
    case ObjectKind::kStairs:
      return "stairs";
    case ObjectKind::kHole:
      return "hole";
  }
  return "?";
}

namespace {

constexpr double kBig = 1e6;

// A YAML map being read: knows its key path for messages and refuses unknown keys.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, const std::string& origin)
      : node_(node), path_(std::move(path)), origin_(origin) {
    if (!node_.IsMap()) fail("", "must be a map of keys");
  }

  [[noreturn]] void fail(std::string_view key, std::string_view problem) const {
    const std::string where = key.empty() ? path_ : full(key);
    throw Error(
        fmt::format("{}: '{}' {}", origin_, where.empty() ? "(top level)" : where, problem));
  }

  std::string full(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
  }

  /// Throws on a key that is not in `allowed`.
  void allow(std::initializer_list<std::string_view> allowed) const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      bool ok = false;
      for (std::string_view a : allowed) ok = ok || a == key;
      if (!ok) fail(key, "is not a known key here");
    }
  }

  bool has(std::string_view key) const { return static_cast<bool>(node_[std::string(key)]); }
  YAML::Node get(std::string_view key) const { return node_[std::string(key)]; }

  double number(std::string_view key, double def, double lo, double hi) const {
    const YAML::Node n = get(key);
    if (!n) return def;
    const double v = scalar_number(n, key);
    if (!(v >= lo && v <= hi)) fail(key, fmt::format("= {} is out of range [{}, {}]", v, lo, hi));
    return v;
  }

  int integer(std::string_view key, int def, int lo, int hi) const {
    const YAML::Node n = get(key);
    if (!n) return def;
    if (!n.IsScalar()) fail(key, "must be an integer");
    long long v = 0;
    try {
      v = n.as<long long>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("= '{}' is not an integer", n.Scalar()));
    }
    if (v < lo || v > hi) fail(key, fmt::format("= {} is out of range [{}, {}]", v, lo, hi));
    return static_cast<int>(v);
  }

  std::string text(std::string_view key, const std::string& def) const {
    const YAML::Node n = get(key);
    if (!n) return def;
    if (!n.IsScalar()) fail(key, "must be a string");
    return n.Scalar();
  }

  /// A list of exactly `count` numbers.
  std::vector<double> numbers(std::string_view key, std::size_t count, double lo, double hi) const {
    const YAML::Node n = get(key);
    if (!n.IsSequence() || n.size() != count) {
      fail(key, fmt::format("must be a list of {} numbers", count));
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i) {
      const double v = scalar_number(n[i], key);
      if (!(v >= lo && v <= hi)) {
        fail(key, fmt::format("element {} = {} is out of range [{}, {}]", i, v, lo, hi));
      }
      out.push_back(v);
    }
    return out;
  }

  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }

 private:
  double scalar_number(const YAML::Node& n, std::string_view key) const {
    if (!n.IsScalar()) fail(key, "must be a number");
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, fmt::format("= '{}' is not a number", n.Scalar()));
    }
    if (!std::isfinite(v)) fail(key, "must be finite");
    return v;
  }

  YAML::Node node_;
  std::string path_;
  const std::string& origin_;
};

void read_rig(const MapReader& r, const std::string& origin, RigSpec& rig) {
  r.allow({"size", "calibration", "width", "height", "focal_px", "cx", "cy", "baseline_m",
           "height_m", "tilt_deg"});
  if (r.has("size")) {
    if (r.has("calibration")) r.fail("size", "and 'calibration' exclude each other");
    try {
      set_rig_size(rig, r.text("size", ""), fmt::format("'{}'", r.full("size")));
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}", origin, e.what()));
    }
  }
  rig.calibration = r.text("calibration", "");
  if (!rig.calibration.empty()) {
    std::filesystem::path p(rig.calibration);
    if (p.is_relative() && !origin.empty()) {
      p = std::filesystem::path(origin).parent_path() / p;
    }
    rig.calibration = p.string();
    calib::StereoCalibration c;
    try {
      c = calib::load_calibration(rig.calibration);
    } catch (const Error& e) {
      r.fail("calibration", fmt::format("cannot be used: {}", e.what()));
    }
    set_rig_geometry(rig, c.geometry());
  }
  rig.width = r.integer("width", rig.width, 16, 4096);
  rig.height = r.integer("height", rig.height, 16, 4096);
  rig.focal_px = r.number("focal_px", rig.focal_px, 1, 100000);
  rig.cx = r.number("cx", rig.cx, 0, rig.width);
  rig.cy = r.number("cy", rig.cy, 0, rig.height);
  rig.baseline_m = r.number("baseline_m", rig.baseline_m, 0.001, 10);
  rig.height_m = r.number("height_m", rig.height_m, 0.1, 10);
  rig.tilt_deg = r.number("tilt_deg", rig.tilt_deg, -30, 90);
}

void read_motion(const MapReader& r, MotionSpec& m) {
  r.allow({"start", "heading_deg", "path", "speed_mps", "step_hz", "sway_m", "bob_m", "pitch_deg",
           "pitch_amplitude_deg", "pitch_hz", "roll_deg", "roll_amplitude_deg", "roll_hz",
           "yaw_amplitude_deg", "yaw_hz"});
  if (r.has("start")) {
    const auto s = r.numbers("start", 2, -kBig, kBig);
    m.start_x = s[0];
    m.start_z = s[1];
  }
  m.heading_deg = r.number("heading_deg", m.heading_deg, -360, 360);
  if (r.has("path")) {
    const YAML::Node p = r.get("path");
    if (!p.IsSequence()) r.fail("path", "must be a list of [x, z] points");
    for (std::size_t i = 0; i < p.size(); ++i) {
      const YAML::Node q = p[i];
      bool ok = q.IsSequence() && q.size() == 2 && q[0].IsScalar() && q[1].IsScalar();
      Waypoint w;
      if (ok) {
        try {
          w.x = q[0].as<double>();
          w.z = q[1].as<double>();
        } catch (const YAML::Exception&) {
          ok = false;
        }
      }
      if (!ok || !std::isfinite(w.x) || !std::isfinite(w.z)) {
        r.fail(fmt::format("path[{}]", i), "must be a point [x, z] of two numbers");
      }
      m.path.push_back(w);
    }
  }
  m.speed_mps = r.number("speed_mps", m.speed_mps, 0, 10);
  m.step_hz = r.number("step_hz", m.step_hz, 0, 10);
  m.sway_m = r.number("sway_m", m.sway_m, 0, 0.5);
  m.bob_m = r.number("bob_m", m.bob_m, 0, 0.5);
  m.pitch_deg = r.number("pitch_deg", m.pitch_deg, -45, 45);
  m.pitch_amplitude_deg = r.number("pitch_amplitude_deg", m.pitch_amplitude_deg, 0, 45);
  m.pitch_hz = r.number("pitch_hz", m.pitch_hz, 0, 20);
  m.roll_deg = r.number("roll_deg", m.roll_deg, -45, 45);
  m.roll_amplitude_deg = r.number("roll_amplitude_deg", m.roll_amplitude_deg, 0, 45);
  m.roll_hz = r.number("roll_hz", m.roll_hz, 0, 20);
  m.yaw_amplitude_deg = r.number("yaw_amplitude_deg", m.yaw_amplitude_deg, 0, 90);
  m.yaw_hz = r.number("yaw_hz", m.yaw_hz, 0, 20);
}

void read_ground(const MapReader& r, GroundSpec& g) {
  r.allow({"texture", "tile_size_m", "grout_m", "albedo", "contrast"});
  const std::string t = r.text("texture", "tiles");
  if (t == "tiles") {
    g.texture = GroundTexture::kTiles;
  } else if (t == "asphalt") {
    g.texture = GroundTexture::kAsphalt;
  } else if (t == "gravel") {
    g.texture = GroundTexture::kGravel;
  } else if (t == "plain") {
    g.texture = GroundTexture::kPlain;
  } else {
    r.fail("texture", fmt::format("= '{}' must be tiles, asphalt, gravel or plain", t));
  }
  g.tile_size_m = r.number("tile_size_m", g.tile_size_m, 0.02, 10);
  g.grout_m = r.number("grout_m", g.grout_m, 0, g.tile_size_m / 2);
  g.albedo = r.number("albedo", g.albedo, 0, 1);
  g.contrast = r.number("contrast", g.contrast, 0, 4);
}

void read_imaging(const MapReader& r, ImagingSpec& im) {
  r.allow({"noise_sigma", "right_gain", "right_offset", "vignetting", "blur_sigma",
           "light_direction", "ambient", "sky", "exposure"});
  im.noise_sigma = r.number("noise_sigma", im.noise_sigma, 0, 50);
  im.right_gain = r.number("right_gain", im.right_gain, 0.5, 2);
  im.right_offset = r.number("right_offset", im.right_offset, -100, 100);
  im.vignetting = r.number("vignetting", im.vignetting, 0, 0.9);
  im.blur_sigma = r.number("blur_sigma", im.blur_sigma, 0, 5);
  if (r.has("light_direction")) {
    const auto l = r.numbers("light_direction", 3, -kBig, kBig);
    if (std::hypot(l[0], l[1], l[2]) < 1e-9) r.fail("light_direction", "must not be zero");
    im.light_direction = {l[0], l[1], l[2]};
  }
  im.ambient = r.number("ambient", im.ambient, 0, 1);
  im.sky = r.number("sky", im.sky, 0, 1);
  im.exposure = r.number("exposure", im.exposure, 0.05, 4);
}

void read_truth(const MapReader& r, TruthSpec& t) {
  r.allow({"alarm_range_m", "obstacle_tolerance_m", "dropoff_tolerance_m", "head_clearance_m",
           "alarm_fraction", "far_limit_m", "regions"});
  t.alarm_range_m = r.number("alarm_range_m", t.alarm_range_m, 0, 100);
  t.obstacle_tolerance_m = r.number("obstacle_tolerance_m", t.obstacle_tolerance_m, 0, 5);
  t.dropoff_tolerance_m = r.number("dropoff_tolerance_m", t.dropoff_tolerance_m, 0, 5);
  t.head_clearance_m = r.number("head_clearance_m", t.head_clearance_m, 0, 10);
  t.alarm_fraction = r.number("alarm_fraction", t.alarm_fraction, 0, 1);
  t.far_limit_m = r.number("far_limit_m", t.far_limit_m, 1, 1000);
  if (r.has("regions")) {
    const YAML::Node n = r.get("regions");
    if (!n.IsSequence() || n.size() != 3) r.fail("regions", "must be a list of 3 regions");
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string key = fmt::format("regions[{}]", i);
      const YAML::Node q = n[i];
      std::array<double, 4> v{};
      bool ok = q.IsSequence() && q.size() == 4;
      for (std::size_t k = 0; ok && k < 4; ++k) {
        try {
          ok = q[k].IsScalar();
          if (ok) v[k] = q[k].as<double>();
        } catch (const YAML::Exception&) {
          ok = false;
        }
        ok = ok && v[k] >= 0 && v[k] <= 1;
      }
      if (!ok) r.fail(key, "must be [x0, y0, x1, y1] of fractions in [0, 1]");
      if (!(v[0] < v[2] && v[1] < v[3])) r.fail(key, "needs x0 < x1 and y0 < y1");
      t.regions[i] = v;
    }
    t.regions_given = true;
  }
}

ObjectSpec read_object(const MapReader& r, int index) {
  ObjectSpec o;
  const std::string kind = r.text("kind", "");
  static const std::pair<const char*, ObjectKind> kinds[] = {
      {"box", ObjectKind::kBox},
      {"bar", ObjectKind::kBar},
      {"pole", ObjectKind::kPole},
      {"wall", ObjectKind::kWall},
      {"pedestrian", ObjectKind::kPedestrian},
      {"curb", ObjectKind::kCurb},
      {"stairs", ObjectKind::kStairs},
      {"hole", ObjectKind::kHole}};
  bool found = false;
  for (const auto& [n, k] : kinds) {
    if (kind == n) {
      o.kind = k;
      found = true;
    }
  }
  if (!found) {
    r.fail("kind", fmt::format("= '{}' must be one of box, bar, pole, wall, pedestrian, curb, "
                               "stairs, hole",
                               kind));
  }
  o.name = r.text("name", fmt::format("{}{}", kind, index));
  o.albedo = r.number("albedo", 0.5, 0, 1);
  o.yaw_deg = r.number("yaw_deg", 0, -360, 360);
  auto position = [&] {
    const auto p = r.numbers("position", 2, -kBig, kBig);
    o.x = p[0];
    o.z = p[1];
  };
  auto require = [&](std::string_view key) {
    if (!r.has(key)) r.fail(key, fmt::format("is required for a {}", kind));
  };
  switch (o.kind) {
    case ObjectKind::kBox: {
      r.allow({"kind", "name", "albedo", "position", "size", "yaw_deg", "bottom_m"});
      require("position");
      require("size");
      position();
      const auto s = r.numbers("size", 3, 0.005, 1000);
      o.width_m = s[0];
      o.depth_m = s[1];
      o.height_m = s[2];
      o.bottom_m = r.number("bottom_m", 0, 0, 100);
      break;
    }
    case ObjectKind::kBar: {
      r.allow(
          {"kind", "name", "albedo", "position", "length_m", "thickness_m", "yaw_deg", "bottom_m"});
      require("position");
      require("bottom_m");
      position();
      o.width_m = r.number("length_m", 1.0, 0.01, 1000);
      o.depth_m = o.height_m = r.number("thickness_m", 0.05, 0.005, 10);
      o.bottom_m = r.number("bottom_m", 1.0, 0.01, 100);
      break;
    }
    case ObjectKind::kPole: {
      r.allow({"kind", "name", "albedo", "position", "radius_m", "height_m"});
      require("position");
      position();
      o.radius_m = r.number("radius_m", 0.05, 0.005, 10);
      o.height_m = r.number("height_m", 2.5, 0.005, 1000);
      o.width_m = o.depth_m = 2 * o.radius_m;
      break;
    }
    case ObjectKind::kWall: {
      r.allow({"kind", "name", "albedo", "from", "to", "height_m", "thickness_m"});
      require("from");
      require("to");
      const auto a = r.numbers("from", 2, -kBig, kBig);
      const auto b = r.numbers("to", 2, -kBig, kBig);
      const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
      if (len < 0.01) r.fail("to", "must be at least 1 cm from 'from'");
      o.x = 0.5 * (a[0] + b[0]);
      o.z = 0.5 * (a[1] + b[1]);
      // The wall's local x axis runs from `from` to `to`: (cos yaw, -sin yaw) = direction.
      o.yaw_deg = std::atan2(-(b[1] - a[1]), b[0] - a[0]) * 180.0 / M_PI;
      o.width_m = len;
      o.depth_m = r.number("thickness_m", 0.1, 0.005, 100);
      o.height_m = r.number("height_m", 2.5, 0.01, 1000);
      break;
    }
    case ObjectKind::kPedestrian: {
      r.allow({"kind", "name", "albedo", "position", "velocity", "size", "yaw_deg"});
      require("position");
      position();
      if (r.has("velocity")) {
        const auto v = r.numbers("velocity", 2, -20, 20);
        o.vx = v[0];
        o.vz = v[1];
      }
      o.width_m = 0.5;
      o.depth_m = 0.3;
      o.height_m = 1.75;
      if (r.has("size")) {
        const auto s = r.numbers("size", 3, 0.01, 10);
        o.width_m = s[0];
        o.depth_m = s[1];
        o.height_m = s[2];
      }
      break;
    }
    case ObjectKind::kCurb: {
      r.allow({"kind", "name", "albedo", "position", "yaw_deg", "width_m", "length_m", "step_m"});
      require("position");
      require("step_m");
      position();
      o.width_m = r.number("width_m", 20, 0.05, 1000);
      o.depth_m = r.number("length_m", 20, 0.05, 1000);
      o.step_m = r.number("step_m", 0.15, -5, 5);
      if (std::abs(o.step_m) < 0.005) r.fail("step_m", "must be at least 5 mm up or down");
      break;
    }
    case ObjectKind::kStairs: {
      r.allow({"kind", "name", "albedo", "position", "yaw_deg", "width_m", "steps", "rise_m",
               "run_m", "landing_m"});
      require("position");
      position();
      o.width_m = r.number("width_m", 2.0, 0.05, 1000);
      o.steps = r.integer("steps", 3, 1, 100);
      o.rise_m = r.number("rise_m", 0.17, 0.01, 2);
      o.run_m = r.number("run_m", 0.30, 0.05, 10);
      const double landing = r.number("landing_m", 3.0, 0.05, 1000);
      o.depth_m = (o.steps - 1) * o.run_m + landing;  // total length along local z
      break;
    }
    case ObjectKind::kHole: {
      r.allow({"kind", "name", "albedo", "position", "size", "depth_m", "yaw_deg"});
      require("position");
      require("size");
      position();
      const auto s = r.numbers("size", 2, 0.02, 1000);
      o.width_m = s[0];
      o.depth_m = s[1];
      o.drop_m = r.number("depth_m", 0.3, 0.01, 100);
      break;
    }
  }
  return o;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("{}: not valid YAML (line {}): {}", origin, e.mark.line + 1, e.msg));
  }
  if (!root || root.IsNull()) throw Error(fmt::format("{}: the file is empty", origin));
  const MapReader r(root, "", origin);
  r.allow({"name", "seed", "fps", "duration_s", "frames", "rig", "motion", "ground", "imaging",
           "truth", "objects"});
  Scenario s;
  s.path = origin;
  s.name = r.text("name", std::filesystem::path(origin).stem().string());
  if (r.has("seed")) {
    const YAML::Node n = r.get("seed");
    try {
      if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
      s.seed = n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      r.fail("seed", "must be a non-negative integer");
    }
  }
  s.fps = r.number("fps", 20, 1, 1000);
  if (r.has("frames") && r.has("duration_s"))
    r.fail("frames", "and 'duration_s' exclude each other");
  if (r.has("frames")) {
    s.frames = r.integer("frames", 1, 1, 10000000);
  } else {
    const double d = r.number("duration_s", 20, 0.001, 1e6);
    s.frames = std::max(1, static_cast<int>(std::lround(d * s.fps)));
  }
  if (r.has("rig")) read_rig(MapReader(r.get("rig"), "rig", origin), origin, s.rig);
  if (r.has("motion")) read_motion(MapReader(r.get("motion"), "motion", origin), s.motion);
  if (r.has("ground")) read_ground(MapReader(r.get("ground"), "ground", origin), s.ground);
  if (r.has("imaging")) read_imaging(MapReader(r.get("imaging"), "imaging", origin), s.imaging);
  if (r.has("truth")) read_truth(MapReader(r.get("truth"), "truth", origin), s.truth);
  if (r.has("objects")) {
    const YAML::Node objs = r.get("objects");
    if (!objs.IsSequence()) r.fail("objects", "must be a list of objects");
    if (objs.size() > 60000) r.fail("objects", "has too many objects (at most 60000)");
    std::set<std::string> names;
    for (std::size_t i = 0; i < objs.size(); ++i) {
      const MapReader o(objs[i], fmt::format("objects[{}]", i), origin);
      s.objects.push_back(read_object(o, static_cast<int>(i)));
      if (!names.insert(s.objects.back().name).second) {
        o.fail("name", fmt::format("= '{}' is used twice", s.objects.back().name));
      }
    }
  }
  return s;
}

std::shared_ptr<const Scenario> load_scenario(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open the scenario file", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(fmt::format("{}: cannot read the scenario file", path));
  return std::make_shared<const Scenario>(parse_scenario(ss.str(), path));
}

void set_rig_size(RigSpec& rig, std::string_view size, std::string_view what) {
  // The rectified intrinsics of host/calib/default/glasses-WxH.yaml (P1, and the baseline
  // -P2[0][3] / f), as glasses::calib::make_default_calibration gives them; test_sim_rig_size
  // checks them against the shipped files.
  if (size == "320x240") {
    rig.width = 320;
    rig.height = 240;
    rig.focal_px = 246.81018796669852;
    rig.cx = 157.87049102783203;
    rig.cy = 119.59973049163818;
  } else if (size == "752x480" || size == "native") {
    rig.width = 752;
    rig.height = 480;
    rig.focal_px = 493.55424406188843;
    rig.cx = 371.72006225585938;
    rig.cy = 239.70313453674316;
  } else {
    throw Error(
        fmt::format("{} = '{}' must be 320x240 or 752x480 (native): the glasses' two "
                    "sensor modes",
                    what, size));
  }
  rig.baseline_m = 0.06020340521930632;
  rig.calibration.clear();
}

void set_rig_geometry(RigSpec& rig, const calib::RectifiedGeometry& geometry) {
  rig.width = geometry.width;
  rig.height = geometry.height;
  rig.focal_px = geometry.f;
  rig.cx = geometry.cx;
  rig.cy = geometry.cy;
  rig.baseline_m = geometry.baseline_m;
  rig.height_m = geometry.mount_height_m;
  rig.tilt_deg = geometry.mount_tilt_deg;
}

}  // namespace glasses::sim

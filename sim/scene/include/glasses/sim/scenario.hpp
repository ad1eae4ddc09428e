// SPDX-License-Identifier: Apache-2.0
// A parsed scenario file of the simulator (format: docs/simulator.md). World frame: x right, y up,
// z forward (the wearer's initial direction), the walkable ground is y = 0; lengths in metres,
// angles in degrees, times in seconds. Headings and yaws turn from +z towards +x.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace glasses::calib {
struct RectifiedGeometry;
}

namespace glasses::sim {

struct RigSpec {
  std::string calibration;  ///< calibration file read with glasses::calib (empty: the values below)
  int width = 320;
  int height = 240;
  double focal_px = 246.81018796669852;  ///< defaults: host/calib/default/glasses-320x240.yaml
  double cx = 157.87049102783203;
  double cy = 119.59973049163818;
  double baseline_m = 0.06020340521930632;
  double height_m = 1.6;  ///< camera height above the ground
  double tilt_deg = 45;   ///< downward tilt of the optical axes
};

struct Waypoint {
  double x = 0, z = 0;
};

struct MotionSpec {
  double start_x = 0, start_z = 0;
  double heading_deg = 0;      ///< initial heading when `path` is empty
  std::vector<Waypoint> path;  ///< walked in order from the start at speed_mps, then stand
  double speed_mps = 1.0;
  double step_hz = 1.8;  ///< step frequency: bob at step_hz, sway at step_hz / 2
  double sway_m = 0.02;  ///< lateral head sway amplitude
  double bob_m = 0.015;  ///< vertical head bob amplitude
  double pitch_deg = 0;  ///< constant head pitch added to the tilt (+ = more down)
  double pitch_amplitude_deg = 1.0;
  double pitch_hz = 1.8;
  double roll_deg = 0;  ///< constant head roll (iso-disparity lines v = tan(roll) u + c)
  double roll_amplitude_deg = 1.0;
  double roll_hz = 0.9;
  double yaw_amplitude_deg = 0;  ///< head turning left/right
  double yaw_hz = 0.3;
};

enum class GroundTexture { kTiles, kAsphalt, kGravel, kPlain };

struct GroundSpec {
  GroundTexture texture = GroundTexture::kTiles;
  double tile_size_m = 0.30;
  double grout_m = 0.012;
  double albedo = 0.55;   ///< mean reflectance (0..1)
  double contrast = 1.0;  ///< scales the texture's variation
};

struct ImagingSpec {
  double noise_sigma = 2.0;  ///< Gaussian sensor noise, grey levels
  double right_gain = 1.04;  ///< right camera = gain * value + offset (before noise)
  double right_offset = -3.0;
  double vignetting = 0.25;  ///< relative darkening at the image corners
  double blur_sigma = 0.6;   ///< Gaussian optical blur, pixels (0 = none)
  std::array<double, 3> light_direction{-0.4, 1.0, -0.5};  ///< towards the light (world)
  double ambient = 0.35;  ///< share of light that does not depend on the normal
  double sky = 0.8;       ///< brightness where nothing is hit
  double exposure = 1.0;  ///< scales every value (255 * exposure * albedo * shade)
};

struct TruthSpec {
  double alarm_range_m = 3.0;  ///< horizontal distance from the camera's ground point
  double obstacle_tolerance_m = 0.10;
  double dropoff_tolerance_m = 0.15;
  double head_clearance_m = 2.0;  ///< hanging objects with a higher bottom are no hazard
  double alarm_fraction = 0.05;
  double far_limit_m = 50.0;  ///< along the ray
  /// Regions as fractions x0, y0, x1, y1 (glasses::feedback::Region rules), left, centre, right.
  std::array<std::array<double, 4>, 3> regions{
      {{0.0, 0.5, 1.0 / 3.0, 1.0}, {1.0 / 3.0, 0.5, 2.0 / 3.0, 1.0}, {2.0 / 3.0, 0.5, 1.0, 1.0}}};
  /// The scenario file set `regions`. If not, `glasses sim evaluate` scores against the aid's own
  /// regions (feedback.region of its --config), so that truth and aid look at the same rows.
  bool regions_given = false;
};

enum class ObjectKind { kBox, kBar, kPole, kWall, kPedestrian, kCurb, kStairs, kHole };

/// One scene object. Which fields are used depends on the kind (docs/simulator.md).
struct ObjectSpec {
  ObjectKind kind = ObjectKind::kBox;
  std::string name;
  double x = 0, z = 0;  ///< box/bar/pole/pedestrian/hole: footprint centre; curb/stairs: edge
                        ///< centre (the object extends along its local +z)
  double yaw_deg = 0;
  double width_m = 0.4;    ///< extent along the local x axis
  double depth_m = 0.4;    ///< extent along the local z axis
  double height_m = 0.4;   ///< vertical extent (box, bar, wall, pole, pedestrian)
  double bottom_m = 0;     ///< > 0: hanging (box, bar)
  double radius_m = 0.05;  ///< pole
  double vx = 0, vz = 0;   ///< pedestrian velocity (m/s)
  double step_m = 0.15;    ///< curb: + up, - down
  int steps = 3;           ///< stairs
  double rise_m = 0.17, run_m = 0.30;
  double drop_m = 0.3;  ///< hole depth
  double albedo = 0.5;
};

struct Scenario {
  std::string path;  ///< the file it was read from
  std::string name;
  std::uint64_t seed = 1;
  double fps = 20;
  int frames = 400;
  RigSpec rig;
  MotionSpec motion;
  GroundSpec ground;
  ImagingSpec imaging;
  TruthSpec truth;
  std::vector<ObjectSpec> objects;
};

/// Kind names as in scenario files ("box", "bar", ...).
const char* kind_name(ObjectKind kind);

/// Parses scenario text (YAML); `origin` names the source in error messages and is the base of a
/// relative rig.calibration path. Throws glasses::Error.
Scenario parse_scenario(const std::string& text, const std::string& origin);

/// The rig's image size, intrinsics, baseline and mounting (height, tilt) from a rectified
/// calibration; rig.calibration is left as it is.
void set_rig_geometry(RigSpec& rig, const calib::RectifiedGeometry& geometry);

/// The glasses' two sensor modes, each with its shipped nominal calibration
/// (host/calib/default/glasses-WxH.yaml): "320x240" (2x2 binning of the sensor's central 640x480
/// window, the default rig) and "752x480" (the sensor's native size, f = 493.55 px; "native" names
/// the same). Sets the rig's image size, focal length, principal point and baseline and clears
/// rig.calibration; the mounting (height, tilt) stays. Throws glasses::Error with one line naming
/// the two sizes for any other text, beginning with `what` (the option or key).
void set_rig_size(RigSpec& rig, std::string_view size, std::string_view what = "rig size");

}  // namespace glasses::sim

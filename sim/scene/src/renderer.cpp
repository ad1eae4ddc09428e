// SPDX-License-Identifier: Apache-2.0
// The scene renderer: exact ray casting of analytic primitives (ground plane, oriented boxes,
// vertical cylinders, stepped pits for drop-offs) into the rectified pair, then the imaging
// effects, and the per-frame truth (docs/simulator.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "glasses/sim/scenario.hpp"
#include "glasses/sim/scene.hpp"
#include "glasses/stereo/error.hpp"
#include "texture.hpp"

namespace glasses::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator*(double s, Vec3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
inline double dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// A pose of one camera: centre and axes (x right, y down, z forward) in world coordinates.
struct CameraPose {
  Vec3 centre, x_axis, y_axis, z_axis;
};

/// Local frame of an object on the ground: origin (px, pz), yaw. World = origin + R (lx, lz) with
/// the local x axis (c, -s) and the local z axis (s, c).
struct Frame2 {
  double px = 0, pz = 0, c = 1, s = 0;
  [[nodiscard]] double lx(double dx, double dz) const { return c * dx - s * dz; }
  [[nodiscard]] double lz(double dx, double dz) const { return s * dx + c * dz; }
  [[nodiscard]] Vec3 to_local(Vec3 p) const {
    return {lx(p.x - px, p.z - pz), p.y, lz(p.x - px, p.z - pz)};
  }
  [[nodiscard]] Vec3 dir_to_local(Vec3 d) const { return {lx(d.x, d.z), d.y, lz(d.x, d.z)}; }
  [[nodiscard]] Vec3 dir_to_world(Vec3 d) const {
    return {c * d.x + s * d.z, d.y, -s * d.x + c * d.z};
  }
};

enum class Shape : std::uint8_t { kBox, kCylinder, kPit };

/// One primitive of one object in the current frame.
struct Prim {
  int object = 0;
  Shape shape = Shape::kBox;
  Frame2 frame;
  // Box: local extents. Cylinder: radius x1 around the local origin. Pit: x in [x0, x1], z in
  // [z0, z1], `steps` steps of `rise` down, each `run` long from z0 (the last one to z1).
  double x0 = 0, x1 = 0, z0 = 0, z1 = 0, y0 = 0, y1 = 0;
  int steps = 1;
  double rise = 0, run = 0;
  bool hanging = false;
  bool hazard_if_high = true;  // hanging objects above the head clearance are no hazard
  float albedo = 0.5f;
  float tex_s = 0, tex_t = 0;  // texture offsets of the object
  float face_shade[6]{};       // box faces -x, +x, -y, +y, -z, +z
  // Per camera: screen rectangle (inclusive) and local ray origin; per row: local ray direction.
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;
  int row_u0 = 0, row_u1 = -1;  // columns of the current row whose rays may meet the box
  Vec3 origin, row_dir, col_step;
};

struct Hit {
  double t = kInf;
  int prim = -1;  // -1: ground plane
  Vec3 normal{0, 1, 0};
  int face = 3;  // box face or pit face index (for texture axes)
};

// Slab test of the ray o + t d against [x0,x1]x[y0,y1]x[z0,z1]: the entry t (>0) and its face.
inline bool hit_box(const Prim& p, const Vec3& o, const Vec3& d, double& t_best, int& face) {
  double t0 = 1e-6, t1 = t_best;
  int f = -1;
  const double lo[3] = {p.x0, p.y0, p.z0}, hi[3] = {p.x1, p.y1, p.z1};
  const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
  for (int k = 0; k < 3; ++k) {
    if (dd[k] == 0) {
      if (oo[k] < lo[k] || oo[k] > hi[k]) return false;
      continue;
    }
    const double inv = 1.0 / dd[k];
    double a = (lo[k] - oo[k]) * inv, b = (hi[k] - oo[k]) * inv;
    int fa = 2 * k;  // entering through the low face
    if (a > b) {
      std::swap(a, b);
      fa = 2 * k + 1;
    }
    if (a > t0) {
      t0 = a;
      f = fa;
    }
    t1 = std::min(t1, b);
    if (t0 > t1) return false;
  }
  if (f < 0) return false;  // origin inside the box
  t_best = t0;
  face = f;
  return true;
}

// Vertical cylinder of radius x1 around the local origin, y in [y0, y1].
inline bool hit_cylinder(const Prim& p, const Vec3& o, const Vec3& d, double& t_best, Vec3& n,
                         int& face) {
  const double r = p.x1;
  const double a = d.x * d.x + d.z * d.z;
  bool hit = false;
  if (a > 0) {
    const double b = o.x * d.x + o.z * d.z;
    const double c = o.x * o.x + o.z * o.z - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      const double y = o.y + t * d.y;
      if (t > 1e-6 && t < t_best && y >= p.y0 && y <= p.y1) {
        t_best = t;
        n = {(o.x + t * d.x) / r, 0, (o.z + t * d.z) / r};
        face = 0;
        hit = true;
      }
    }
  }
  if (d.y != 0) {
    const double cap = d.y < 0 ? p.y1 : p.y0;
    const double t = (cap - o.y) / d.y;
    const double x = o.x + t * d.x, z = o.z + t * d.z;
    if (t > 1e-6 && t < t_best && x * x + z * z <= r * r) {
      t_best = t;
      n = {0, d.y < 0 ? 1.0 : -1.0, 0};
      face = d.y < 0 ? 3 : 2;
      hit = true;
    }
  }
  return hit;
}

// The ray enters the pit's opening at y = 0 at parameter t_entry; finds where it leaves the union
// of the step boxes B_k = [x0,x1] x [-(k+1) rise, 0] x [z0 + k run, z1].
inline void trace_pit(const Prim& p, const Vec3& o, const Vec3& d, double t_entry, double& t_out,
                      Vec3& n, int& face) {
  const double lz_entry = o.z + t_entry * d.z;
  int k = std::clamp(static_cast<int>((lz_entry - p.z0) / p.run), 0, p.steps - 1);
  for (int guard = 0; guard < 2 * p.steps + 2; ++guard) {
    const double zk = p.z0 + k * p.run;
    const double tx = d.x > 0 ? (p.x1 - o.x) / d.x : d.x < 0 ? (p.x0 - o.x) / d.x : kInf;
    const double ty = (-(k + 1) * p.rise - o.y) / d.y;  // d.y < 0
    const double tz = d.z > 0 ? (p.z1 - o.z) / d.z : d.z < 0 ? (zk - o.z) / d.z : kInf;
    if (ty <= tx && ty <= tz) {
      const double z = o.z + ty * d.z;
      if (k + 1 < p.steps && z >= p.z0 + (k + 1) * p.run) {
        ++k;
        continue;
      }
      t_out = ty;
      n = {0, 1, 0};
      face = 3;
      return;
    }
    if (tz < tx) {
      const double y = o.y + tz * d.y;
      if (d.z < 0 && k > 0 && y > -k * p.rise) {
        --k;
        continue;
      }
      t_out = tz;
      n = {0, 0, d.z > 0 ? -1.0 : 1.0};
      face = d.z > 0 ? 4 : 5;
      return;
    }
    t_out = tx;
    n = {d.x > 0 ? -1.0 : 1.0, 0, 0};
    face = d.x > 0 ? 0 : 1;
    return;
  }
  t_out = t_entry;
}

inline bool inside_footprint(const Prim& p, double lx, double lz) {
  return lx >= p.x0 && lx <= p.x1 && lz >= p.z0 && lz <= p.z1;
}

// Horizontal distance from a point to the prim's footprint.
double footprint_distance(const Prim& p, double wx, double wz) {
  const double lx = p.frame.lx(wx - p.frame.px, wz - p.frame.pz);
  const double lz = p.frame.lz(wx - p.frame.px, wz - p.frame.pz);
  if (p.shape == Shape::kCylinder) return std::max(0.0, std::hypot(lx, lz) - p.x1);
  const double dx = std::max({p.x0 - lx, 0.0, lx - p.x1});
  const double dz = std::max({p.z0 - lz, 0.0, lz - p.z1});
  return std::hypot(dx, dz);
}

// floor(x) for |x| < 2^31 without a libm call.
inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}

/// Quantiles of the standard normal distribution at (i + 0.5) / kNormalTableSize, rescaled to
/// unit variance: indexed by 12 random bits they give Gaussian sensor noise (|z| <= 3.7).
constexpr int kNormalBits = 12;
constexpr int kNormalTableSize = 1 << kNormalBits;
const std::array<float, kNormalTableSize>& normal_table() {
  static const std::array<float, kNormalTableSize> table = [] {
    std::array<double, kNormalTableSize> z{};
    double sum2 = 0;
    for (int i = 0; i < kNormalTableSize; ++i) {
      const double p = (i + 0.5) / kNormalTableSize;
      double lo = -8, hi = 8;  // Phi(z) = erfc(-z / sqrt 2) / 2 is increasing: bisection
      for (int it = 0; it < 50; ++it) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::numbers::sqrt2) < p ? lo : hi) = mid;
      }
      z[static_cast<std::size_t>(i)] = 0.5 * (lo + hi);
      sum2 += z[static_cast<std::size_t>(i)] * z[static_cast<std::size_t>(i)];
    }
    const double norm = 1.0 / std::sqrt(sum2 / kNormalTableSize);
    std::array<float, kNormalTableSize> t{};
    for (int i = 0; i < kNormalTableSize; ++i) {
      t[static_cast<std::size_t>(i)] = static_cast<float>(z[static_cast<std::size_t>(i)] * norm);
    }
    return t;
  }();
  return table;
}

float shade_of(const Vec3& n, const Vec3& light, double ambient) {
  return static_cast<float>(ambient + (1 - ambient) * std::max(0.0, dot(n, light)));
}

}  // namespace

struct Renderer::Impl {
  std::shared_ptr<const Scenario> sc;
  int width = 0, height = 0;
  double f = 0, cx = 0, cy = 0, baseline = 0;
  detail::Texture fine, coarse, gravel;
  std::uint32_t tile_seed = 0;
  Vec3 light;
  std::vector<Prim> prims;
  std::vector<int> row_prims, row_pits;        // active in the current row (indices)
  std::vector<std::pair<int, int>> row_spans;  // their column spans in the current row
  std::vector<int> obj_pixels;
  std::vector<std::array<int, 3>> obj_region, obj_region_in_range;
  std::vector<double> obj_distance;
  std::array<cv::Rect, 3> regions;
  cv::Mat radiance[2], blurred[2], vignette, hazard;
  std::vector<float> blur_kernel;  // 2 r + 1 weights (cv::getGaussianKernel's size and weights)
  std::vector<float> row_sum, row_noise;
  // Ground pass of one row (columns no prim can reach): hit point, footprint, far flag.
  std::vector<double> ground_x, ground_y, ground_z, ground_t;
  std::vector<float> ground_footprint;
  std::vector<std::uint8_t> ground_far;

  explicit Impl(std::shared_ptr<const Scenario> s) : sc(std::move(s)) {
    if (!sc) throw Error("sim::Renderer: no scenario");
    const RigSpec& rig = sc->rig;
    width = rig.width;
    height = rig.height;
    f = rig.focal_px;
    cx = rig.cx;
    cy = rig.cy;
    baseline = rig.baseline_m;
    fine = detail::Texture::value_noise(1024, 0.004, detail::mix64(sc->seed * 3 + 1));
    coarse = detail::Texture::value_noise(256, 0.05, detail::mix64(sc->seed * 3 + 2));
    gravel = detail::Texture::gravel(1024, 0.004, detail::mix64(sc->seed * 3 + 3));
    {
      const GroundSpec& g = sc->ground;
      gc.albedo = static_cast<float>(g.albedo);
      gc.tile_size = static_cast<float>(g.tile_size_m);
      gc.inv_tile = 1.0 / g.tile_size_m;
      gc.tile_contrast = static_cast<float>(0.35 * g.contrast);
      gc.joint = static_cast<float>(0.5 * g.grout_m);
      gc.grout = static_cast<float>(1.0 - 0.55 * std::min(1.0, g.contrast));
      const double grain = g.texture == GroundTexture::kTiles     ? 0.45
                           : g.texture == GroundTexture::kAsphalt ? 0.9
                           : g.texture == GroundTexture::kGravel  ? 1.2
                                                                  : 0.02;
      gc.grain = static_cast<float>(grain * g.contrast);
      gc.coarse = static_cast<float>(0.05 * g.contrast);
    }
    tile_seed = static_cast<std::uint32_t>(detail::mix64(sc->seed + 77));
    const auto& l = sc->imaging.light_direction;
    const double ln = std::hypot(l[0], l[1], l[2]);
    light = {l[0] / ln, l[1] / ln, l[2] / ln};
    build_prims();
    const std::size_t n = sc->objects.size();
    obj_pixels.assign(n, 0);
    obj_region.assign(n, {});
    obj_region_in_range.assign(n, {});
    obj_distance.assign(n, kInf);
    row_prims.reserve(prims.size());
    row_pits.reserve(prims.size());
    row_spans.reserve(prims.size());
    for (int r = 0; r < 3; ++r) {
      const auto& g = sc->truth.regions[r];
      const int c0 = static_cast<int>(std::floor(g[0] * width));
      const int r0 = static_cast<int>(std::floor(g[1] * height));
      const int c1 = static_cast<int>(std::floor(g[2] * width));
      const int r1 = static_cast<int>(std::floor(g[3] * height));
      regions[r] = cv::Rect(c0, r0, std::max(0, c1 - c0), std::max(0, r1 - r0));
    }
    vignette.create(height, width, CV_32F);
    const double hx = 0.5 * width, hy = 0.5 * height;
    const double rmax2 = hx * hx + hy * hy;
    for (int v = 0; v < height; ++v) {
      auto* row = vignette.ptr<float>(v);
      for (int u = 0; u < width; ++u) {
        const double dx = u + 0.5 - hx, dy = v + 0.5 - hy;
        row[u] = static_cast<float>(1.0 - sc->imaging.vignetting * (dx * dx + dy * dy) / rmax2);
      }
    }
    for (int c = 0; c < 2; ++c) {
      radiance[c].create(height, width, CV_32F);
      blurred[c].create(height, width, CV_32F);
    }
    // Gaussian kernel as OpenCV builds it for float images: size round(8 sigma + 1) | 1.
    const double sigma = sc->imaging.blur_sigma;
    const int radius =
        sigma > 0 ? std::min((static_cast<int>(std::lround(sigma * 8 + 1)) | 1) / 2, width - 1) : 0;
    std::vector<double> weights(static_cast<std::size_t>(2 * radius + 1), 1.0);
    double weight_sum = 0;
    for (int k = -radius; k <= radius; ++k) {
      if (sigma > 0)
        weights[static_cast<std::size_t>(k + radius)] = std::exp(-k * k / (2 * sigma * sigma));
      weight_sum += weights[static_cast<std::size_t>(k + radius)];
    }
    for (double w : weights) blur_kernel.push_back(static_cast<float>(w / weight_sum));
    row_sum.assign(static_cast<std::size_t>(width), 0.0f);
    row_noise.assign(static_cast<std::size_t>(width), 0.0f);
    for (auto* buffer : {&ground_x, &ground_y, &ground_z, &ground_t})
      buffer->assign(static_cast<std::size_t>(width), 0.0);
    ground_footprint.assign(static_cast<std::size_t>(width), 0.0f);
    ground_far.assign(static_cast<std::size_t>(width), 0);
    (void)normal_table();
    hazard.create(height, width, CV_8U);
  }

  // One primitive per object (fixed count), placed per frame by place_prims.
  void build_prims() {
    prims.resize(sc->objects.size());
    for (std::size_t i = 0; i < sc->objects.size(); ++i) {
      const ObjectSpec& o = sc->objects[i];
      Prim& p = prims[i];
      p.object = static_cast<int>(i);
      p.albedo = static_cast<float>(o.albedo);
      const std::uint64_t h = detail::mix64(sc->seed * 1000003 + i);
      p.tex_s = static_cast<float>(detail::unit_of(h) * 4.096);
      p.tex_t = static_cast<float>(detail::unit_of(detail::mix64(h)) * 4.096);
      p.frame = {o.x, o.z, std::cos(o.yaw_deg * kDeg), std::sin(o.yaw_deg * kDeg)};
      switch (o.kind) {
        case ObjectKind::kBox:
        case ObjectKind::kBar:
        case ObjectKind::kWall:
        case ObjectKind::kPedestrian:
          p.shape = Shape::kBox;
          p.x0 = -0.5 * o.width_m;
          p.x1 = 0.5 * o.width_m;
          p.z0 = -0.5 * o.depth_m;
          p.z1 = 0.5 * o.depth_m;
          p.y0 = o.bottom_m;
          p.y1 = o.bottom_m + o.height_m;
          p.hanging = o.bottom_m > 0;
          p.hazard_if_high = !p.hanging || o.bottom_m < sc->truth.head_clearance_m;
          break;
        case ObjectKind::kPole:
          p.shape = Shape::kCylinder;
          p.x0 = -o.radius_m;
          p.x1 = o.radius_m;
          p.z0 = -o.radius_m;
          p.z1 = o.radius_m;
          p.y0 = 0;
          p.y1 = o.height_m;
          break;
        case ObjectKind::kCurb:
          p.x0 = -0.5 * o.width_m;
          p.x1 = 0.5 * o.width_m;
          p.z0 = 0;
          p.z1 = o.depth_m;
          if (o.step_m > 0) {
            p.shape = Shape::kBox;
            p.y0 = 0;
            p.y1 = o.step_m;
          } else {
            p.shape = Shape::kPit;
            p.steps = 1;
            p.rise = -o.step_m;
            p.run = o.depth_m;
            p.y0 = o.step_m;
            p.y1 = 0;
          }
          break;
        case ObjectKind::kStairs:
          p.shape = Shape::kPit;
          p.x0 = -0.5 * o.width_m;
          p.x1 = 0.5 * o.width_m;
          p.z0 = 0;
          p.z1 = o.depth_m;
          p.steps = o.steps;
          p.rise = o.rise_m;
          p.run = o.run_m;
          p.y0 = -o.steps * o.rise_m;
          p.y1 = 0;
          break;
        case ObjectKind::kHole:
          p.shape = Shape::kPit;
          p.x0 = -0.5 * o.width_m;
          p.x1 = 0.5 * o.width_m;
          p.z0 = -0.5 * o.depth_m;
          p.z1 = 0.5 * o.depth_m;
          p.steps = 1;
          p.rise = o.drop_m;
          p.run = o.depth_m;
          p.y0 = -o.drop_m;
          p.y1 = 0;
          break;
      }
    }
  }

  void place_prims(double t) {
    for (std::size_t i = 0; i < prims.size(); ++i) {
      const ObjectSpec& o = sc->objects[i];
      Prim& p = prims[i];
      if (o.kind == ObjectKind::kPedestrian) {
        p.frame.px = o.x + o.vx * t;
        p.frame.pz = o.z + o.vz * t;
      }
      static constexpr Vec3 kFaceNormals[6] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                               {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
      for (int k = 0; k < 6; ++k) {
        p.face_shade[k] =
            shade_of(p.frame.dir_to_world(kFaceNormals[k]), light, sc->imaging.ambient);
      }
    }
  }

  // Screen rectangle of each prim for one camera: a conservative bound from the projections of the
  // 8 corners in front of the camera and of the points where the box edges cross the near plane
  // (camera depth kNearDepth, below the smallest hit distance of a ray, whose depth is its t).
  // A box entirely behind the camera gets an empty rectangle.
  void bound_prims(const CameraPose& cam) {
    for (Prim& p : prims) {
      p.origin = p.frame.to_local(cam.centre);
      Vec3 rel[8];
      double depth[8];
      for (int k = 0; k < 8; ++k) {
        const Vec3 local{(k & 1) ? p.x1 : p.x0, (k & 2) ? p.y1 : p.y0, (k & 4) ? p.z1 : p.z0};
        const Vec3 w{p.frame.px + p.frame.c * local.x + p.frame.s * local.z, local.y,
                     p.frame.pz - p.frame.s * local.x + p.frame.c * local.z};
        const Vec3 r = w - cam.centre;
        rel[k] = {dot(r, cam.x_axis), dot(r, cam.y_axis), dot(r, cam.z_axis)};
        depth[k] = rel[k].z;
      }
      double umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
      auto include = [&](const Vec3& c) {
        const double u = cx + f * c.x / c.z, v = cy + f * c.y / c.z;
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
      };
      for (int k = 0; k < 8; ++k) {
        if (depth[k] >= kNearDepth) include(rel[k]);
        for (int bit = 1; bit < 8; bit <<= 1) {  // the 12 edges (k, k | bit) with bit not in k
          if (k & bit) continue;
          const int j = k | bit;
          if ((depth[k] < kNearDepth) == (depth[j] < kNearDepth)) continue;
          const double a = (kNearDepth - depth[k]) / (depth[j] - depth[k]);
          include(rel[k] + a * (rel[j] - rel[k]));
        }
      }
      if (umin > umax) {  // entirely behind the camera
        p.u0 = 0;
        p.u1 = -1;
        p.v0 = 0;
        p.v1 = -1;
        continue;
      }
      p.u0 = static_cast<int>(std::clamp(std::floor(umin) - 1, -1.0, width + 1.0));
      p.u1 = static_cast<int>(std::clamp(std::ceil(umax) + 1, -2.0, width + 1.0));
      p.v0 = static_cast<int>(std::clamp(std::floor(vmin) - 1, -1.0, height + 1.0));
      p.v1 = static_cast<int>(std::clamp(std::ceil(vmax) + 1, -2.0, height + 1.0));
    }
  }

  // Columns of the current row whose rays may meet the prim's box: the rays
  // o + t (row_dir + u col_step), t = camera depth, span a plane through o that cuts the box in a
  // convex polygon whose vertices lie on the 12 box edges. Clipped to t >= kNearDepth (below the
  // smallest hit distance) the polygon's u = s / t range (w = t row_dir + s col_step) is attained
  // at its vertices: those in front and the crossings of t = kNearDepth by segments between two
  // vertices. Plus a pixel either side, within the screen rectangle; false if the row misses it.
  static constexpr double kNearDepth = 1e-7;
  bool row_span(Prim& p) const {
    const Vec3 n = cross(p.row_dir, p.col_step);
    const double n2 = dot(n, n);
    if (!(n2 > 0)) return true;
    const double inv_n2 = 1.0 / n2;
    double side[8];
    Vec3 corner[8];
    for (int k = 0; k < 8; ++k) {
      corner[k] =
          Vec3{(k & 1) ? p.x1 : p.x0, (k & 2) ? p.y1 : p.y0, (k & 4) ? p.z1 : p.z0} - p.origin;
      side[k] = dot(corner[k], n);
    }
    double vt[12], vs[12];
    int count = 0;
    for (int k = 0; k < 8; ++k) {
      for (int bit = 1; bit < 8; bit <<= 1) {
        if (k & bit) continue;
        const int j = k | bit;
        if ((side[k] > 0 && side[j] > 0) || (side[k] < 0 && side[j] < 0)) continue;
        const double denom = side[k] - side[j];
        const double a = denom != 0 ? side[k] / denom : 0.0;
        const Vec3 w = corner[k] + a * (corner[j] - corner[k]);
        // w x col_step = t n, row_dir x w = s n.
        vt[count] = dot(cross(w, p.col_step), n) * inv_n2;
        vs[count] = dot(cross(p.row_dir, w), n) * inv_n2;
        ++count;
      }
    }
    double umin = kInf, umax = -kInf;
    for (int i = 0; i < count; ++i) {
      if (vt[i] >= kNearDepth) {
        umin = std::min(umin, vs[i] / vt[i]);
        umax = std::max(umax, vs[i] / vt[i]);
      }
      for (int j = i + 1; j < count; ++j) {
        if ((vt[i] >= kNearDepth) == (vt[j] >= kNearDepth)) continue;
        const double s_near = vs[i] + (kNearDepth - vt[i]) / (vt[j] - vt[i]) * (vs[j] - vs[i]);
        umin = std::min(umin, s_near / kNearDepth);
        umax = std::max(umax, s_near / kNearDepth);
      }
    }
    if (umin > umax) return false;
    p.row_u0 =
        std::max(p.u0, static_cast<int>(std::clamp(std::floor(umin) - 1, -2.0, width + 1.0)));
    p.row_u1 = std::min(p.u1, static_cast<int>(std::clamp(std::ceil(umax) + 1, -2.0, width + 1.0)));
    return p.row_u0 <= p.row_u1;
  }

  /// Ground albedo constants (float) of the scenario's texture.
  struct GroundConstants {
    float albedo = 0, tile_size = 1, tile_contrast = 0, grain = 0, coarse = 0;
    float joint = 0, grout = 0;
    double inv_tile = 1;
  } gc;

  template <GroundTexture kTexture>
  [[gnu::always_inline]] float ground_albedo(double x, double z, float footprint) const {
    if constexpr (kTexture == GroundTexture::kTiles) {
      const double X = x * gc.inv_tile, Z = z * gc.inv_tile;
      int ix = static_cast<int>(X), iz = static_cast<int>(Z);
      ix -= X < ix;
      iz -= Z < iz;
      const float ts = gc.tile_size;
      const float fx = static_cast<float>(X - ix) * ts, fz = static_cast<float>(Z - iz) * ts;
      const float edge = std::min(std::min(fx, ts - fx), std::min(fz, ts - fz));
      std::uint32_t h = static_cast<std::uint32_t>(ix) * 0x9E3779B1u ^
                        static_cast<std::uint32_t>(iz) * 0x85EBCA77u ^ tile_seed;
      h ^= h >> 15;
      h *= 0x2C1B3C6Du;
      h ^= h >> 12;
      const float tile = 1.0f + gc.tile_contrast * (static_cast<float>(h >> 8) * 0x1.0p-24f - 0.5f);
      float value = tile + gc.grain * (fine.sample(x, z, footprint) - 0.5f);
      // Grout: dark, faded out when the pixel is much wider than the joint (no aliasing);
      // w = 0 outside the joint band.
      const float inv_fp = 1.0f / std::max(footprint, 1e-9f);
      const float cover = std::min(1.0f, 4 * gc.joint * inv_fp);
      const float w = std::clamp((gc.joint + 0.5f * footprint - edge) * inv_fp, 0.0f, 1.0f);
      value += (gc.grout - value) * w * cover;
      return gc.albedo * value;
    } else if constexpr (kTexture == GroundTexture::kAsphalt) {
      return gc.albedo * (1.0f + gc.grain * (fine.sample(x, z, footprint) - 0.5f));
    } else if constexpr (kTexture == GroundTexture::kGravel) {
      return gc.albedo * (1.0f + gc.grain * (gravel.sample(x, z, footprint) - 0.5f));
    } else {
      return gc.albedo * (1.0f + gc.coarse * (coarse.sample(x, z, footprint) - 0.5f) +
                          gc.grain * (fine.sample(x, z, footprint) - 0.5f));
    }
  }

  // Texture coordinates of a local hit point on a face (0,1: x faces; 2,3: y; 4,5: z).
  static void face_coords(int face, const Vec3& l, double& s, double& t) {
    switch (face >> 1) {
      case 0:
        s = l.z;
        t = l.y;
        break;
      case 1:
        s = l.x;
        t = l.z;
        break;
      default:
        s = l.x;
        t = l.y;
        break;
    }
  }

  CameraPose pose_at(double t, FrameTruth& truth) const {
    const MotionSpec& m = sc->motion;
    double x = m.start_x, z = m.start_z, heading = m.heading_deg * kDeg;
    double s = m.speed_mps * t;
    if (m.path.empty()) {
      x += s * std::sin(heading);
      z += s * std::cos(heading);
    } else {
      double px = m.start_x, pz = m.start_z;
      for (const Waypoint& w : m.path) {
        const double len = std::hypot(w.x - px, w.z - pz);
        if (len > 1e-9) heading = std::atan2(w.x - px, w.z - pz);
        if (s <= len) {
          const double a = len > 1e-9 ? s / len : 0;
          x = px + a * (w.x - px);
          z = pz + a * (w.z - pz);
          s = -1;
          break;
        }
        s -= len;
        px = w.x;
        pz = w.z;
        x = px;
        z = pz;
      }
    }
    const double two_pi = 2 * std::numbers::pi;
    const double sway = m.sway_m * std::sin(two_pi * 0.5 * m.step_hz * t);
    const double bob = m.bob_m * std::sin(two_pi * m.step_hz * t);
    const double pitch = m.pitch_deg + m.pitch_amplitude_deg * std::sin(two_pi * m.pitch_hz * t);
    const double roll = m.roll_deg + m.roll_amplitude_deg * std::sin(two_pi * m.roll_hz * t);
    const double yaw = m.yaw_amplitude_deg * std::sin(two_pi * m.yaw_hz * t);
    truth.t_s = t;
    truth.x_m = x;
    truth.z_m = z;
    truth.heading_deg = heading / kDeg;
    truth.yaw_deg = yaw;
    truth.roll_deg = roll;
    truth.pitch_deg = pitch;

    const double psi = heading + yaw * kDeg;
    const double theta = (sc->rig.tilt_deg + pitch) * kDeg;
    const double phi = roll * kDeg;
    const Vec3 x0{std::cos(psi), 0, -std::sin(psi)}, y0{0, -1, 0},
        z0{std::sin(psi), 0, std::cos(psi)};
    const Vec3 z1 = std::cos(theta) * z0 + std::sin(theta) * y0;
    const Vec3 y1 = std::cos(theta) * y0 - std::sin(theta) * z0;
    CameraPose cam;
    cam.x_axis = std::cos(phi) * x0 - std::sin(phi) * y1;
    cam.y_axis = std::sin(phi) * x0 + std::cos(phi) * y1;
    cam.z_axis = z1;
    cam.centre = Vec3{x, sc->rig.height_m + bob, z} + sway * x0;
    truth.camera_height_m = cam.centre.y;
    // Ground line in the roll-compensated frame: d = (B / h) (n_xy (v - cy) + n_z f) with n the
    // world down direction in camera coordinates.
    const Vec3 down{0, -1, 0};
    const double nx = dot(down, cam.x_axis), ny = dot(down, cam.y_axis), nz = dot(down, cam.z_axis);
    const double hc = cam.centre.y;
    truth.ground_a = baseline * std::hypot(nx, ny) / hc;
    truth.ground_b = baseline * nz * f / hc - truth.ground_a * cy;
    return cam;
  }

  // Ray-casts one camera into radiance[cam_index]; the left camera also writes the truth maps.
  template <bool kTruth>
  void cast(const CameraPose& cam, int cam_index, SimFrame& out) {
    switch (sc->ground.texture) {
      case GroundTexture::kTiles:
        return cast<kTruth, GroundTexture::kTiles>(cam, cam_index, out);
      case GroundTexture::kAsphalt:
        return cast<kTruth, GroundTexture::kAsphalt>(cam, cam_index, out);
      case GroundTexture::kGravel:
        return cast<kTruth, GroundTexture::kGravel>(cam, cam_index, out);
      case GroundTexture::kPlain:
        return cast<kTruth, GroundTexture::kPlain>(cam, cam_index, out);
    }
  }

  // Columns [u_begin, u_end) of one row that only the ground (or the sky) can be seen in: the
  // per-pixel ground branch of cast, in passes over contiguous arrays (same arithmetic).
  template <bool kTruth, GroundTexture kTexture>
  void ground_row(const CameraPose& cam, const Vec3& row0, const Vec3& du, int u_begin, int u_end,
                  float* rad, float* disp, std::uint16_t* words, std::uint8_t* labels,
                  std::uint16_t* ids, std::uint8_t* haz) {
    if (u_begin >= u_end) return;
    const ImagingSpec& im = sc->imaging;
    const TruthSpec& tr = sc->truth;
    const float ground_shade = shade_of({0, 1, 0}, light, im.ambient);
    const double far2 = tr.far_limit_m * tr.far_limit_m;
    const float scale = static_cast<float>(255.0 * im.exposure);
    const float sky = static_cast<float>(255.0 * im.exposure * im.sky);
    const float inv_f_float = static_cast<float>(1.0 / f);
    const double cam_x = cam.centre.x, cam_y = cam.centre.y, cam_z = cam.centre.z;
    double* gx = ground_x.data();
    double* gy = ground_y.data();
    double* gz = ground_z.data();
    double* gt = ground_t.data();
    float* gf = ground_footprint.data();
    std::uint8_t* far = ground_far.data();
    for (int u = u_begin; u < u_end; ++u) {
      const double uu = static_cast<double>(u);
      const double dx = row0.x + uu * du.x, dy = row0.y + uu * du.y, dz = row0.z + uu * du.z;
      const bool below = dy < 0;
      const double t = below ? -cam_y / dy : 1.0;
      const double len2 = dx * dx + dy * dy + dz * dz;
      const bool is_far = !below || t * t * len2 > far2;
      const float len = std::sqrt(static_cast<float>(len2));
      const float footprint = static_cast<float>(t) * len * inv_f_float;
      const float incidence = std::max(0.25f * len, static_cast<float>(-dy));
      far[u] = is_far ? 1 : 0;
      gt[u] = t;
      gx[u] = is_far ? 0.0 : cam_x + t * dx;
      gy[u] = cam_y + t * dy;
      gz[u] = is_far ? 0.0 : cam_z + t * dz;
      gf[u] = is_far ? 1.0f : footprint * len / incidence;
    }
    for (int u = u_begin; u < u_end; ++u) {
      if (far[u]) {
        rad[u] = sky;
        continue;
      }
      rad[u] = scale * (ground_albedo<kTexture>(gx[u], gz[u], gf[u]) * ground_shade);
    }
    if constexpr (kTruth) {
      const double fb = f * baseline;
      const double range2 = tr.alarm_range_m * tr.alarm_range_m;
      for (int u = u_begin; u < u_end; ++u) {
        if (far[u]) {
          disp[u] = 0;
          words[u] = 0;
          labels[u] = static_cast<std::uint8_t>(TruthLabel::kFar);
          ids[u] = 0;
          haz[u] = 0;
          continue;
        }
        const double dv = fb / gt[u];
        disp[u] = static_cast<float>(dv);
        words[u] = static_cast<std::uint16_t>(
            std::max(1, static_cast<int>(std::min(8 * dv + 0.5, 65535.0))));
        ids[u] = 0;
        const double y = gy[u];
        TruthLabel label = TruthLabel::kGround;
        bool is_hazard = false;
        if (y > tr.obstacle_tolerance_m) {
          label = TruthLabel::kObstacle;
          is_hazard = true;
        } else if (y < -tr.dropoff_tolerance_m) {
          label = TruthLabel::kDropOff;
          is_hazard = true;
        }
        labels[u] = static_cast<std::uint8_t>(label);
        const double hx = gx[u] - cam_x, hz = gz[u] - cam_z;
        const bool in_range = hx * hx + hz * hz <= range2;
        haz[u] = static_cast<std::uint8_t>((is_hazard ? 1 : 0) | (is_hazard && in_range ? 2 : 0));
      }
    }
  }

  template <bool kTruth, GroundTexture kTexture>
  void cast(const CameraPose& cam, int cam_index, SimFrame& out) {
    bound_prims(cam);
    const ImagingSpec& im = sc->imaging;
    const TruthSpec& tr = sc->truth;
    const float ground_shade = shade_of({0, 1, 0}, light, im.ambient);
    const double far2 = tr.far_limit_m * tr.far_limit_m;
    const double fb = f * baseline;
    const float scale = static_cast<float>(255.0 * im.exposure);
    const float sky = static_cast<float>(255.0 * im.exposure * im.sky);
    const double inv_f = 1.0 / f;
    const float inv_f_float = static_cast<float>(inv_f);
    const double range2 = tr.alarm_range_m * tr.alarm_range_m;
    const Vec3 du = inv_f * cam.x_axis;
    for (int v = 0; v < height; ++v) {
      const Vec3 row0 = cam.z_axis + ((v - cy) * inv_f) * cam.y_axis - (cx * inv_f) * cam.x_axis;
      row_prims.clear();
      row_pits.clear();
      for (int i = 0; i < static_cast<int>(prims.size()); ++i) {
        Prim& p = prims[i];
        if (v < p.v0 || v > p.v1 || p.u1 < 0 || p.u0 >= width) continue;
        p.row_dir = p.frame.dir_to_local(row0);
        p.col_step = p.frame.dir_to_local(du);
        p.row_u0 = p.u0;
        p.row_u1 = p.u1;
        if (!row_span(p)) continue;
        (p.shape == Shape::kPit ? row_pits : row_prims).push_back(i);
      }
      float* rad = radiance[cam_index].ptr<float>(v);
      float* disp = kTruth ? out.disparity.ptr<float>(v) : nullptr;
      std::uint16_t* words = kTruth ? out.disparity_words.ptr<std::uint16_t>(v) : nullptr;
      std::uint8_t* labels = kTruth ? out.labels.ptr<std::uint8_t>(v) : nullptr;
      std::uint16_t* ids = kTruth ? out.object_ids.ptr<std::uint16_t>(v) : nullptr;
      std::uint8_t* haz = kTruth ? hazard.ptr<std::uint8_t>(v) : nullptr;
      // Merged column intervals that may meet a prim; the columns between them see only the
      // ground (or the sky).
      row_spans.clear();
      for (int i : row_prims) row_spans.emplace_back(prims[i].row_u0, prims[i].row_u1);
      for (int i : row_pits) row_spans.emplace_back(prims[i].row_u0, prims[i].row_u1);
      std::sort(row_spans.begin(), row_spans.end());
      int next_u = 0;  // first column not cast yet
      for (std::size_t k = 0; k < row_spans.size();) {
        const int span0 = std::max(row_spans[k].first, next_u);
        int span1 = row_spans[k].second;
        for (++k; k < row_spans.size() && row_spans[k].first <= span1 + 1; ++k)
          span1 = std::max(span1, row_spans[k].second);
        span1 = std::min(span1, width - 1);
        if (span0 > span1) continue;
        ground_row<kTruth, kTexture>(cam, row0, du, next_u, span0, rad, disp, words, labels, ids,
                                     haz);
        next_u = span1 + 1;
        for (int u = span0; u <= span1; ++u) {
          const Vec3 d = row0 + static_cast<double>(u) * du;
          Hit hit;
          if (d.y < 0) hit.t = -cam.centre.y / d.y;
          // Drop-offs: the ground hit falls into a pit's opening.
          if (hit.t < kInf) {
            for (int i : row_pits) {
              const Prim& p = prims[i];
              if (u < p.row_u0 || u > p.row_u1) continue;
              const Vec3 ld = p.row_dir + static_cast<double>(u) * p.col_step;
              const double lx = p.origin.x + hit.t * ld.x, lz = p.origin.z + hit.t * ld.z;
              if (!inside_footprint(p, lx, lz)) continue;
              trace_pit(p, p.origin, ld, hit.t, hit.t, hit.normal, hit.face);
              hit.prim = i;
              break;
            }
          }
          for (int i : row_prims) {
            const Prim& p = prims[i];
            if (u < p.row_u0 || u > p.row_u1) continue;
            const Vec3 ld = p.row_dir + static_cast<double>(u) * p.col_step;
            if (p.shape == Shape::kBox) {
              if (hit_box(p, p.origin, ld, hit.t, hit.face)) hit.prim = i;
            } else if (hit_cylinder(p, p.origin, ld, hit.t, hit.normal, hit.face)) {
              hit.prim = i;
            }
          }
          const double len2 = dot(d, d);
          if (hit.t == kInf || hit.t * hit.t * len2 > far2) {
            rad[u] = sky;
            if constexpr (kTruth) {
              disp[u] = 0;
              words[u] = 0;
              labels[u] = static_cast<std::uint8_t>(TruthLabel::kFar);
              ids[u] = 0;
              haz[u] = 0;
            }
            continue;
          }
          const float len = std::sqrt(static_cast<float>(len2));
          const float footprint = static_cast<float>(hit.t) * len * inv_f_float;
          const Vec3 pw = cam.centre + hit.t * d;
          float value;
          if (hit.prim < 0) {
            // Footprint on the ground: widened by the incidence (at most 4x).
            const float incidence = std::max(0.25f * len, static_cast<float>(-d.y));
            value = ground_albedo<kTexture>(pw.x, pw.z, footprint * len / incidence) * ground_shade;
          } else {
            const Prim& p = prims[hit.prim];
            const Vec3 ld = p.row_dir + static_cast<double>(u) * p.col_step;
            const Vec3 lp = p.origin + hit.t * ld;
            double s = 0, t = 0;
            float shade;
            if (p.shape == Shape::kBox) {
              face_coords(hit.face, lp, s, t);
              shade = p.face_shade[hit.face];
            } else if (p.shape == Shape::kCylinder) {
              if (hit.face == 0) {
                s = std::atan2(lp.x, lp.z) * p.x1;
                t = lp.y;
              } else {
                s = lp.x;
                t = lp.z;
              }
              shade = shade_of(p.frame.dir_to_world(hit.normal), light, im.ambient);
            } else {
              face_coords(hit.face, lp, s, t);
              shade = shade_of(p.frame.dir_to_world(hit.normal), light, im.ambient);
            }
            const float grain = fine.sample(s + p.tex_s, t + p.tex_t, footprint);
            value = p.albedo * (0.55f + 0.9f * grain) * shade;
          }
          rad[u] = scale * value;
          if constexpr (kTruth) {
            const double dv = fb / hit.t;
            disp[u] = static_cast<float>(dv);
            words[u] = static_cast<std::uint16_t>(
                std::max(1, static_cast<int>(std::min(8 * dv + 0.5, 65535.0))));
            const Prim* p = hit.prim >= 0 ? &prims[hit.prim] : nullptr;
            ids[u] = p ? static_cast<std::uint16_t>(p->object + 1) : 0;
            const double y = pw.y;
            TruthLabel label = TruthLabel::kGround;
            bool is_hazard = false;
            if (y > tr.obstacle_tolerance_m) {
              label = (p && p->hanging) ? TruthLabel::kHanging : TruthLabel::kObstacle;
              is_hazard = !p || p->hazard_if_high;
            } else if (y < -tr.dropoff_tolerance_m) {
              label = TruthLabel::kDropOff;
              is_hazard = true;
            }
            labels[u] = static_cast<std::uint8_t>(label);
            const double hx = pw.x - cam.centre.x, hz = pw.z - cam.centre.z;
            const bool in_range = hx * hx + hz * hz <= range2;
            haz[u] =
                static_cast<std::uint8_t>((is_hazard ? 1 : 0) | (is_hazard && in_range ? 2 : 0));
            if (p) ++obj_pixels[p->object];
          }
        }
      }
      ground_row<kTruth, kTexture>(cam, row0, du, next_u, width, rad, disp, words, labels, ids,
                                   haz);
    }
  }

  // Regions are evaluated in the roll-compensated frame, as the ground stage does: a compensated
  // pixel takes the truth of the raw pixel it comes from (nearest, rotate_disparity's mapping).
  // The centre distance is horizontal: from the point on the ground below the left camera (the
  // wearer's feet as the aid sees them) to the hazard point, along the ground.
  void region_truth(double roll_rad, const CameraPose& cam, SimFrame& out) {
    FrameTruth& truth = out.truth;
    const double c = std::cos(roll_rad), s = std::sin(roll_rad);
    const double fb = f * baseline;
    const double inv_f = 1.0 / f;
    for (int r = 0; r < 3; ++r) {
      const cv::Rect& rect = regions[r];
      int analysed = 0, hazards = 0;
      double nearest = kInf;
      for (int v = rect.y; v < rect.y + rect.height; ++v) {
        for (int u = rect.x; u < rect.x + rect.width; ++u) {
          const int su = floor_int(cx + c * (u - cx) - s * (v - cy) + 0.5);
          const int sv = floor_int(cy + s * (u - cx) + c * (v - cy) + 0.5);
          if (static_cast<unsigned>(su) >= static_cast<unsigned>(width) ||
              static_cast<unsigned>(sv) >= static_cast<unsigned>(height))
            continue;
          ++analysed;
          const std::uint8_t h = hazard.ptr<std::uint8_t>(sv)[su];
          if (h == 0) continue;
          const int id = out.object_ids.ptr<std::uint16_t>(sv)[su];
          if (id > 0) ++obj_region[id - 1][r];
          if (h & 2) {
            ++hazards;
            if (id > 0) ++obj_region_in_range[id - 1][r];
            if (r == 1) {
              const double depth = fb / out.disparity.ptr<float>(sv)[su];
              const Vec3 ray =
                  cam.z_axis + ((sv - cy) * inv_f) * cam.y_axis + ((su - cx) * inv_f) * cam.x_axis;
              nearest = std::min(nearest, depth * std::hypot(ray.x, ray.z));
            }
          }
        }
      }
      const double frac = analysed > 0 ? static_cast<double>(hazards) / analysed : 0.0;
      truth.region_hazard_fraction[r] = frac;
      truth.region_alarm[r] = analysed > 0 && frac >= sc->truth.alarm_fraction;
      region_analysed[r] = analysed;
      if (r == 1) {
        truth.centre_distance_m =
            nearest < kInf ? std::optional<double>(nearest) : std::optional<double>();
      }
    }
  }

  std::array<int, 3> region_analysed{};

  void object_truth(const FrameTruth& pose_truth, FrameTruth& truth) {
    int visible = 0;
    for (std::size_t i = 0; i < prims.size(); ++i) visible += obj_pixels[i] > 0;
    truth.objects.resize(static_cast<std::size_t>(visible));
    int k = 0;
    for (std::size_t i = 0; i < prims.size(); ++i) {
      if (obj_pixels[i] == 0) continue;
      const ObjectSpec& o = sc->objects[i];
      const Prim& p = prims[i];
      ObjectTruth& ot = truth.objects[static_cast<std::size_t>(k++)];
      ot.id = static_cast<int>(i);
      ot.name = o.name;
      ot.kind = kind_name(o.kind);
      ot.hanging = p.hanging;
      ot.dropoff = p.shape == Shape::kPit;
      ot.height_m = p.hanging ? p.y0 : ot.dropoff ? -p.y0 : p.y1;
      ot.distance_m = footprint_distance(p, pose_truth.x_m, pose_truth.z_m);
      ot.pixels = obj_pixels[i];
      ot.region_pixels = obj_region[i];
      ot.in_range = false;
      for (int r = 0; r < 3; ++r) {
        if (region_analysed[r] > 0 &&
            static_cast<double>(obj_region_in_range[i][r]) / region_analysed[r] >=
                sc->truth.alarm_fraction &&
            obj_region_in_range[i][r] > 0) {
          ot.in_range = true;
        }
      }
    }
  }

  // Blur (separable, replicated border), vignetting, right gain/offset, sensor noise, 8 bits.
  void finish_image(int cam_index, int frame_index, cv::Mat& image) {
    const ImagingSpec& im = sc->imaging;
    const cv::Mat& src = radiance[cam_index];
    cv::Mat& horizontal = blurred[cam_index];
    const int r = static_cast<int>(blur_kernel.size()) / 2;
    const float* w = blur_kernel.data();
    for (int v = 0; v < height; ++v) {
      const float* in = src.ptr<float>(v);
      float* out = horizontal.ptr<float>(v);
      for (int u = 0; u < std::min(r, width); ++u) out[u] = blurred_at(in, u, r, w);
      for (int u = r; u < width - r; ++u) out[u] = w[0] * in[u - r];
      for (int k = 1; k <= 2 * r; ++k) {
        const float wk = w[k];
        const float* shifted = in - r + k;
        for (int u = r; u < width - r; ++u) out[u] += wk * shifted[u];
      }
      for (int u = std::max(r, width - r); u < width; ++u) out[u] = blurred_at(in, u, r, w);
    }
    const bool has_noise = im.noise_sigma > 0;
    const std::uint64_t noise_key = detail::mix64(sc->seed * 0x9E3779B97F4A7C15ull +
                                                  static_cast<std::uint64_t>(frame_index) * 2 +
                                                  static_cast<std::uint64_t>(cam_index));
    const auto& normal = normal_table();
    const float sigma = static_cast<float>(im.noise_sigma);
    const float gain = cam_index == 0 ? 1.0f : static_cast<float>(im.right_gain);
    const float offset = cam_index == 0 ? 0.0f : static_cast<float>(im.right_offset);
    image.create(height, width, CV_8UC1);
    float* sum = row_sum.data();
    float* noise = row_noise.data();
    for (int v = 0; v < height; ++v) {
      {
        const float* in = horizontal.ptr<float>(std::clamp(v - r, 0, height - 1));
        for (int u = 0; u < width; ++u) sum[u] = w[0] * in[u];
      }
      for (int k = 1; k <= 2 * r; ++k) {
        const float* in = horizontal.ptr<float>(std::clamp(v - r + k, 0, height - 1));
        const float wk = w[k];
        for (int u = 0; u < width; ++u) sum[u] += wk * in[u];
      }
      if (has_noise) {
        // Counter-based: 12 bits of one hash per pixel, 5 pixels per hash.
        for (int u = 0; u < width;) {
          std::uint64_t h = detail::mix64(noise_key + static_cast<std::uint64_t>(v * width + u));
          for (int j = 0; j < 5 && u < width; ++j, ++u, h >>= kNormalBits) {
            noise[u] = sigma * normal[h & (kNormalTableSize - 1)];
          }
        }
      } else {
        std::fill(row_noise.begin(), row_noise.end(), 0.0f);
      }
      const float* vg = vignette.ptr<float>(v);
      std::uint8_t* o = image.ptr<std::uint8_t>(v);
      for (int u = 0; u < width; ++u) {
        o[u] = cv::saturate_cast<std::uint8_t>(gain * vg[u] * sum[u] + offset + noise[u]);
      }
    }
  }

  // One horizontally blurred value with the border replicated.
  [[nodiscard]] float blurred_at(const float* in, int u, int r, const float* w) const {
    float acc = 0;
    for (int k = -r; k <= r; ++k) acc += w[k + r] * in[std::clamp(u + k, 0, width - 1)];
    return acc;
  }

  void render(int index, SimFrame& out) {
    if (index < 0 || index >= sc->frames) {
      throw Error(fmt::format("sim: frame {} is outside 0..{}", index, sc->frames - 1));
    }
    FrameTruth& truth = out.truth;
    truth.frame = index;
    const double t = index / sc->fps;
    const CameraPose left = pose_at(t, truth);
    CameraPose right = left;
    right.centre = left.centre + baseline * left.x_axis;
    place_prims(t);
    out.disparity.create(height, width, CV_32FC1);
    out.disparity_words.create(height, width, CV_16UC1);
    out.labels.create(height, width, CV_8UC1);
    out.object_ids.create(height, width, CV_16UC1);
    std::fill(obj_pixels.begin(), obj_pixels.end(), 0);
    std::fill(obj_region.begin(), obj_region.end(), std::array<int, 3>{});
    std::fill(obj_region_in_range.begin(), obj_region_in_range.end(), std::array<int, 3>{});
    cast<true>(left, 0, out);
    cast<false>(right, 1, out);
    region_truth(truth.roll_deg * kDeg, left, out);
    object_truth(truth, truth);
    finish_image(0, index, out.left);
    finish_image(1, index, out.right);
  }
};

Renderer::Renderer(std::shared_ptr<const Scenario> scenario)
    : impl_(std::make_unique<Impl>(std::move(scenario))) {}
Renderer::~Renderer() = default;

int Renderer::frame_count() const {
  return impl_->sc->frames;
}
double Renderer::fps() const {
  return impl_->sc->fps;
}
cv::Size Renderer::size() const {
  return {impl_->width, impl_->height};
}
std::string Renderer::name() const {
  return impl_->sc->name;
}
const Scenario& Renderer::scenario() const {
  return *impl_->sc;
}

calib::StereoCalibration Renderer::calibration() const {
  const RigSpec& r = impl_->sc->rig;
  return calib::rectified_calibration(r.width, r.height, r.focal_px, r.cx, r.cy, r.baseline_m,
                                      r.height_m, r.tilt_deg);
}

ground::CameraGeometry Renderer::geometry() const {
  const RigSpec& r = impl_->sc->rig;
  ground::CameraGeometry g;
  g.focal_px = r.focal_px;
  g.cx = r.cx;
  g.cy = r.cy;
  g.baseline_m = r.baseline_m;
  g.height_m = r.height_m;
  g.tilt_rad = r.tilt_deg * kDeg;
  g.width = r.width;
  g.height = r.height;
  return g;
}

void Renderer::render(int index, SimFrame& out) {
  impl_->render(index, out);
}

}  // namespace glasses::sim

// SPDX-License-Identifier: Apache-2.0
#include "real_data.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>
#ifdef GLASSES_GROUND_MODEL
#include "glasses/model/model.hpp"
#include "glasses/stereo/engine.hpp"
#endif

#include "glasses/ground/robust.hpp"
#include "glasses/ground/roll.hpp"
#include "glasses/stereo/error.hpp"
#include "plane_model.hpp"

namespace glasses::ground::testing {

std::string data_root() {
  if (const char* env = std::getenv("GLASSES_DATA"); env && *env) return env;
  const std::filesystem::path p =
      std::filesystem::path(GLASSES_SOURCE_DIR) / ".." / "shared" / "data" / "stereo";
  return std::filesystem::exists(p) ? p.lexically_normal().string() : std::string();
}

cv::Mat read_pfm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open " + path);
  std::string magic;
  int w = 0, h = 0;
  double scale = 0;
  in >> magic >> w >> h >> scale;
  in.get();  // the single whitespace after the header
  if (magic != "Pf" || w <= 0 || h <= 0 || scale == 0) throw Error("not a grey PFM file: " + path);
  const bool little = scale < 0;
  cv::Mat out(h, w, CV_32FC1);
  std::vector<unsigned char> row(static_cast<std::size_t>(w) * 4);
  for (int r = 0; r < h; ++r) {
    if (!in.read(reinterpret_cast<char*>(row.data()), static_cast<std::streamsize>(row.size()))) {
      throw Error("truncated PFM file: " + path);
    }
    float* dst = out.ptr<float>(h - 1 - r);  // stored bottom-to-top
    for (int c = 0; c < w; ++c) {
      const unsigned char* b = &row[static_cast<std::size_t>(c) * 4];
      const std::uint32_t bits =
          little ? (b[0] | (b[1] << 8) | (b[2] << 16) | (std::uint32_t{b[3]} << 24))
                 : (b[3] | (b[2] << 8) | (b[1] << 16) | (std::uint32_t{b[0]} << 24));
      std::memcpy(&dst[c], &bits, 4);
    }
  }
  return out;
}

const char* to_string(Source source) {
  return source == Source::kModel ? "model" : "ground truth";
}

bool have_model_engine() {
#ifdef GLASSES_GROUND_MODEL
  return true;
#else
  return false;
#endif
}

namespace {

#ifdef GLASSES_GROUND_MODEL
cv::Mat read_grey(const std::string& path) {
  // As `glasses stereo` reads its inputs: unchanged, then BGR -> grey.
  cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty() || image.depth() != CV_8U) throw Error("cannot read 8-bit image " + path);
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

cv::Mat model_disparity(const std::string& left, const std::string& right, int disparities) {
  const cv::Mat l = read_grey(left), r = read_grey(right);
  model::register_model_engine();
  stereo::EngineOptions o;
  o.config.width = l.cols;
  o.config.height = l.rows;
  o.config.disparities = disparities;
  auto engine = stereo::make_engine("model", o);
  cv::Mat d;
  engine->compute(l, r, d);
  return d;
}
#endif

// Robust 3-D plane over the lower rows, ground pixels within 5 cm of it, and the LS v-disparity
// line of those pixels.
void reference_ground(RealScene& s, bool use_height_prior, double prior_height) {
  const CameraGeometry& g = s.geometry;
  std::vector<Eigen::Vector3d> pts;
  std::vector<cv::Point> pix;
  for (int v = s.region_top; v < s.disparity_px.rows; ++v) {
    const float* d = s.disparity_px.ptr<float>(v);
    for (int u = 0; u < s.disparity_px.cols; ++u) {
      if (!(d[u] > 0)) continue;
      const double z = g.focal_px * g.baseline_m / d[u];
      const Eigen::Vector3d p((u - g.cx) * z / g.focal_px, (v - g.cy) * z / g.focal_px, z);
      pix.emplace_back(u, v);
      pts.push_back(p);
    }
  }
  std::vector<Eigen::Vector3d> cand;
  for (const auto& p : pts) {
    if (!use_height_prior || std::abs(p.y() - prior_height) < 0.3) cand.push_back(p);
  }
  PlaneModel model;
  model.up = Eigen::Vector3d(0, 1, 0);
  model.max_normal_angle_cos = std::cos(40.0 * 3.14159265358979 / 180.0);
  RobustEstimator<PlaneModel> est;
  RansacResult<PlaneModel::Params> r;
  RansacConfig cfg;
  cfg.threshold = 0.03;
  cfg.max_hypotheses = 2000;
  cfg.pretest = false;
  Rng rng(12345);
  if (!est.estimate(model, cand, cfg, rng, r)) throw Error(s.name + ": no reference plane");
  Eigen::Vector4d pl = r.params;
  if (pl[3] < 0) pl = -pl;  // normal pointing down (towards the ground, +y), c = camera height
  s.plane_height_m = pl[3];
  s.plane_tilt_rad = std::atan2(pl[2], pl[1]);
  s.ground_mask = cv::Mat::zeros(s.disparity_px.size(), CV_8UC1);
  double sw = 0, sv = 0, sd = 0, svv = 0, svd = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (std::abs(pl.head<3>().dot(pts[i]) - pl[3]) > 0.05) continue;
    s.ground_mask.at<std::uint8_t>(pix[i]) = 255;
    const double v = pix[i].y, d = s.disparity_px.at<float>(pix[i]);
    sw += 1;
    sv += v;
    sd += d;
    svv += v * v;
    svd += v * d;
  }
  s.ground_pixels = static_cast<int>(sw);
  const double a = (sw * svd - sv * sd) / (sw * svv - sv * sv);
  s.reference = {a, (sd - a * sv) / sw};
}

cv::Mat to_words(const cv::Mat& d) {
  cv::Mat w(d.size(), CV_16UC1);
  for (int v = 0; v < d.rows; ++v) {
    for (int u = 0; u < d.cols; ++u) {
      const float x = d.at<float>(v, u);
      w.at<std::uint16_t>(v, u) =
          (x > 0 && std::isfinite(x)) ? static_cast<std::uint16_t>(std::lround(8.0 * x)) : 0;
    }
  }
  return w;
}

}  // namespace

std::optional<RealScene> load_real_scene(const std::string& which, double region_top_fraction,
                                         Source source) {
  const std::string root = data_root();
  if (root.empty()) return std::nullopt;
  if (source == Source::kModel && !have_model_engine()) return std::nullopt;
  RealScene s;
  s.name = which;
  s.source = source;
  std::string left, right;
  CameraGeometry& g = s.geometry;
  bool prior = false;
  if (which == "kitti") {
    const std::string f = root + "/kitti2015/000005_10/gt_disparity.png";
    if (!std::filesystem::exists(f)) return std::nullopt;
    cv::Mat raw = cv::imread(f, cv::IMREAD_UNCHANGED);
    if (raw.type() != CV_16UC1) throw Error("unexpected KITTI ground truth format: " + f);
    raw.convertTo(s.disparity_px, CV_32FC1, 1.0 / 256.0);
    g.focal_px = 721.5377;
    g.cx = 609.56;
    g.cy = 172.85;
    g.baseline_m = 0.5327;
    g.height_m = 1.65;
    prior = true;
    s.max_disparity_px = 128;
    s.stereo_disparities = 128;
    left = root + "/kitti2015/000005_10/stereo_left.png";
    right = root + "/kitti2015/000005_10/stereo_right.png";
  } else if (which == "eth3d") {
    const std::string f = root + "/eth3d/playground/disp0.pfm";
    if (!std::filesystem::exists(f)) return std::nullopt;
    s.disparity_px = read_pfm(f);
    cv::Mat bad = (s.disparity_px != s.disparity_px) | (s.disparity_px == INFINITY);
    s.disparity_px.setTo(0, bad);
    g.focal_px = 542.019;
    g.cx = 541.836;
    g.cy = 255.198;
    g.baseline_m = 0.0595549;
    g.height_m = 1.5;  // replaced by the reference plane's height below
    s.max_disparity_px = 64;
    s.stereo_disparities = 32;
    left = root + "/eth3d/playground/im0.png";
    right = root + "/eth3d/playground/im1.png";
  } else {
    throw Error("unknown real scene: " + which);
  }
  g.width = s.disparity_px.cols;
  g.height = s.disparity_px.rows;
  s.region_top = static_cast<int>(std::lround(region_top_fraction * g.height));
  s.words = to_words(s.disparity_px);
  s.input = s.words;
#ifdef GLASSES_GROUND_MODEL
  if (source == Source::kModel) {
    if (!std::filesystem::exists(left) || !std::filesystem::exists(right)) return std::nullopt;
    s.input = model_disparity(left, right, s.stereo_disparities);
    if (s.input.size() != s.words.size())
      throw Error(which + ": image and ground truth sizes differ");
  }
#else
  (void)left;
  (void)right;
#endif
  reference_ground(s, prior, g.height_m);
  g.height_m = s.plane_height_m;
  g.tilt_rad = s.plane_tilt_rad;
  return s;
}

GroundLine reference_in_frame(const RealScene& s, double roll_rad, cv::Mat& mask) {
  if (roll_rad == 0) {
    mask = s.ground_mask;
    return s.reference;
  }
  const CameraGeometry& g = s.geometry;
  cv::Mat mask16, rot16(g.height, g.width, CV_16UC1), words(g.height, g.width, CV_16UC1);
  s.ground_mask.convertTo(mask16, CV_16UC1);
  rotate_disparity(mask16, rot16, roll_rad, g.cx, g.cy);
  rotate_disparity(s.words, words, roll_rad, g.cx, g.cy);
  mask = (rot16 == 255);
  double sw = 0, sv = 0, sd = 0, svv = 0, svd = 0;
  for (int v = s.region_top; v < g.height; ++v) {
    for (int u = 0; u < g.width; ++u) {
      if (!mask.at<std::uint8_t>(v, u)) continue;
      const double d = words.at<std::uint16_t>(v, u) / 8.0;
      sw += 1;
      sv += v;
      sd += d;
      svv += v * v;
      svd += v * d;
    }
  }
  const double a = (sw * svd - sv * sd) / (sw * svv - sv * sv);
  return {a, (sd - a * sv) / sw};
}

}  // namespace glasses::ground::testing

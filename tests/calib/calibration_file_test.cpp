// SPDX-License-Identifier: Apache-2.0
// Reading and writing calibration files: good files in every format, each missing key, bad
// distortion lengths, wrong matrix sizes, bad values, missing and unreadable files.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "glasses/calib/calibration.hpp"
#include "test_util.hpp"

namespace glasses::calib {
namespace {

using testing::contains;
using testing::default_file;
using testing::error_of;
using testing::ScratchDir;

using Writer = std::function<void(cv::FileStorage&)>;

/// Writes `c` key by key, leaving out `skip` and replacing the keys in `replace`.
void write_fields(const std::string& path, const StereoCalibration& c,
                  const std::set<std::string>& skip = {},
                  const std::map<std::string, Writer>& replace = {}) {
  const std::vector<std::pair<std::string, Writer>> fields = {
      {"image_width", [&](cv::FileStorage& fs) { fs << c.image_width; }},
      {"image_height", [&](cv::FileStorage& fs) { fs << c.image_height; }},
      {"mount_height_m", [&](cv::FileStorage& fs) { fs << c.mount_height_m; }},
      {"mount_tilt_deg", [&](cv::FileStorage& fs) { fs << c.mount_tilt_deg; }},
      {"K1", [&](cv::FileStorage& fs) { fs << cv::Mat(c.left.K); }},
      {"D1", [&](cv::FileStorage& fs) { fs << cv::Mat(c.left.D).reshape(1, 1); }},
      {"K2", [&](cv::FileStorage& fs) { fs << cv::Mat(c.right.K); }},
      {"D2", [&](cv::FileStorage& fs) { fs << cv::Mat(c.right.D).reshape(1, 1); }},
      {"R", [&](cv::FileStorage& fs) { fs << cv::Mat(c.R); }},
      {"T", [&](cv::FileStorage& fs) { fs << cv::Mat(c.T); }},
      {"R1", [&](cv::FileStorage& fs) { fs << cv::Mat(c.left.R); }},
      {"R2", [&](cv::FileStorage& fs) { fs << cv::Mat(c.right.R); }},
      {"P1", [&](cv::FileStorage& fs) { fs << cv::Mat(c.left.P); }},
      {"P2", [&](cv::FileStorage& fs) { fs << cv::Mat(c.right.P); }},
  };
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  ASSERT_TRUE(fs.isOpened());
  for (const auto& [key, writer] : fields) {
    if (skip.count(key) != 0) continue;
    fs << key;
    const auto r = replace.find(key);
    (r != replace.end() ? r->second : writer)(fs);
  }
}

Writer mat(const cv::Mat& m) {
  return [m](cv::FileStorage& fs) { fs << m; };
}

class CalibrationFile : public ::testing::Test {
 protected:
  StereoCalibration base_ = read_calibration(default_file("320x240"));
  ScratchDir dir_;

  /// The error of reading a file written from base_ with these changes.
  std::string read_error(const std::set<std::string>& skip,
                         const std::map<std::string, Writer>& replace = {}) {
    const std::string path = dir_.file("c.yaml");
    write_fields(path, base_, skip, replace);
    return error_of([&] { (void)read_calibration(path); });
  }
};

void expect_same(const StereoCalibration& a, const StereoCalibration& b) {
  EXPECT_EQ(a.image_width, b.image_width);
  EXPECT_EQ(a.image_height, b.image_height);
  EXPECT_EQ(a.mount_height_m, b.mount_height_m);
  EXPECT_EQ(a.mount_tilt_deg, b.mount_tilt_deg);
  EXPECT_EQ(a.rectified, b.rectified);
  for (const auto& [ca, cb] : {std::pair{&a.left, &b.left}, std::pair{&a.right, &b.right}}) {
    EXPECT_EQ(ca->K, cb->K);
    EXPECT_EQ(ca->D, cb->D);
    EXPECT_EQ(ca->R, cb->R);
    EXPECT_EQ(ca->P, cb->P);
  }
  EXPECT_EQ(a.R, b.R);
  EXPECT_EQ(a.T, b.T);
}

TEST_F(CalibrationFile, DefaultFileIsComplete) {
  EXPECT_TRUE(base_.rectified);
  ASSERT_TRUE(base_.Q.has_value());
  // Q as written by cv::stereoRectify agrees with the one derived from P1 and P2.
  const cv::Matx44d q = base_.q_from_projections();
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(base_.Q->val[k], q.val[k], 1e-9) << k;
  EXPECT_NO_THROW((void)load_calibration(default_file("320x240")));
}

TEST_F(CalibrationFile, RoundTripInEveryFormat) {
  for (const char* ext : {".yaml", ".yml", ".xml", ".json"}) {
    const std::string path = dir_.file(std::string("out") + ext);
    write_calibration(path, base_);
    const StereoCalibration back = read_calibration(path);
    expect_same(base_, back);
    EXPECT_TRUE(back.Q.has_value());
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  }
}

TEST_F(CalibrationFile, AcceptsListsForVectors) {
  const std::string path = dir_.file("lists.yaml");
  write_fields(path, base_, {},
               {{"D1",
                 [](cv::FileStorage& fs) {
                   fs << std::vector<double>{-0.1, 0.02, 0, 0};
                 }},
                {"T", [](cv::FileStorage& fs) {
                   fs << std::vector<double>{-0.06, 0, 0};
                 }}});
  const StereoCalibration c = read_calibration(path);
  EXPECT_EQ(c.left.D, (std::vector<double>{-0.1, 0.02, 0, 0}));
  EXPECT_EQ(c.T, cv::Vec3d(-0.06, 0, 0));
}

TEST_F(CalibrationFile, EachMissingKeyIsNamed) {
  for (const char* key : {"image_width", "image_height", "mount_height_m", "mount_tilt_deg", "K1",
                          "D1", "K2", "D2", "R", "T", "R1", "R2", "P1", "P2"}) {
    const std::string e = read_error({key});
    EXPECT_TRUE(contains(e, std::string("key ") + key + " is missing")) << key << ": " << e;
  }
}

TEST_F(CalibrationFile, WithoutRectificationTheDeviceRefuses) {
  const std::string path = dir_.file("raw.yaml");
  write_fields(path, base_, {"R1", "R2", "P1", "P2"});
  const StereoCalibration c = read_calibration(path);
  EXPECT_FALSE(c.rectified);
  EXPECT_TRUE(contains(error_of([&] { (void)c.geometry(); }), "glasses calib rectify"));
  const std::string e = error_of([&] { (void)load_calibration(path); });
  EXPECT_TRUE(contains(e, "run `glasses calib rectify")) << e;
  EXPECT_TRUE(contains(e, "development machine")) << e;
}

TEST_F(CalibrationFile, DistortionLengths) {
  for (int n : {4, 5, 8, 12, 14}) {
    const std::string path = dir_.file("d.yaml");
    write_fields(path, base_, {}, {{"D2", mat(cv::Mat::zeros(1, n, CV_64F))}});
    EXPECT_EQ(read_calibration(path).right.D.size(), static_cast<std::size_t>(n));
  }
  for (int n : {1, 3, 6, 7, 9, 13, 15}) {
    const std::string e = read_error({}, {{"D1", mat(cv::Mat::zeros(n, 1, CV_64F))}});
    EXPECT_TRUE(contains(e, "D1 has " + std::to_string(n) + " coefficients")) << e;
    EXPECT_TRUE(contains(e, "4, 5, 8, 12 or 14")) << e;
  }
}

TEST_F(CalibrationFile, WrongMatrixSizesAreNamed) {
  const std::vector<std::tuple<std::string, cv::Mat, std::string>> cases = {
      {"K1", cv::Mat::eye(2, 3, CV_64F), "K1 must be a 3x3 matrix, not 2x3"},
      {"K2", cv::Mat::eye(4, 4, CV_64F), "K2 must be a 3x3 matrix, not 4x4"},
      {"R", cv::Mat::zeros(3, 1, CV_64F), "R must be a 3x3 matrix, not 3x1"},
      {"T", cv::Mat::zeros(4, 1, CV_64F), "T must have 3 elements, not 4"},
      {"D1", cv::Mat::zeros(2, 5, CV_64F), "D1 must be a vector"},
      {"R1", cv::Mat::eye(3, 4, CV_64F), "R1 must be a 3x3 matrix, not 3x4"},
      {"P1", cv::Mat::eye(3, 3, CV_64F), "P1 must be a 3x4 matrix, not 3x3"},
      {"P2", cv::Mat::eye(4, 4, CV_64F), "P2 must be a 3x4 matrix, not 4x4"},
  };
  for (const auto& [key, value, message] : cases) {
    const std::string e = read_error({}, {{key, mat(value)}});
    EXPECT_TRUE(contains(e, message)) << key << ": " << e;
  }
  // Q is optional, but a wrong one is refused.
  const std::string path = dir_.file("q.yaml");
  write_fields(path, base_);
  {
    cv::FileStorage fs(path, cv::FileStorage::APPEND);
    fs << "Q" << cv::Mat::eye(3, 3, CV_64F);
  }
  EXPECT_TRUE(contains(error_of([&] { (void)read_calibration(path); }), "Q must be a 4x4"));
}

TEST_F(CalibrationFile, BadValuesAreNamed) {
  cv::Matx33d skew = base_.left.K;
  skew(0, 1) = 0.5;
  cv::Matx33d not_rotation = base_.R;
  not_rotation(0, 0) *= 1.01;
  cv::Matx34d right_of_left = base_.right.P;
  right_of_left(0, 3) = -right_of_left(0, 3);
  cv::Matx34d vertical = base_.right.P;
  vertical(1, 3) = vertical(0, 3);
  vertical(0, 3) = 0;
  cv::Matx34d other_cx = base_.right.P;
  other_cx(0, 2) += 3;
  cv::Mat with_nan = cv::Mat(base_.left.K).clone();
  with_nan.at<double>(0, 2) = std::nan("");
  const std::vector<std::tuple<std::string, Writer, std::string>> cases = {
      {"image_width", [](cv::FileStorage& fs) { fs << 1.5; }, "image_width must be an integer"},
      {"image_height", [](cv::FileStorage& fs) { fs << "tall"; },
       "image_height must be an integer"},
      {"image_width", [](cv::FileStorage& fs) { fs << 0; }, "image_width x image_height"},
      {"mount_height_m", [](cv::FileStorage& fs) { fs << -1.0; }, "mount_height_m must be in"},
      {"mount_tilt_deg", [](cv::FileStorage& fs) { fs << 120.0; }, "mount_tilt_deg must be in"},
      {"mount_tilt_deg", [](cv::FileStorage& fs) { fs << "down"; },
       "mount_tilt_deg must be a number"},
      {"K1", mat(cv::Mat(skew)), "K1: skew"},
      {"K1", mat(with_nan), "K1 holds a value that is not finite"},
      {"K2", mat(cv::Mat::zeros(3, 3, CV_64F)), "K2: focal lengths"},
      {"R", mat(cv::Mat(not_rotation)), "R is not a rotation"},
      {"R2", mat(-cv::Mat::eye(3, 3, CV_64F)), "R2 is not a rotation"},
      {"T", mat(cv::Mat::zeros(3, 1, CV_64F)), "T must not be zero"},
      {"P2", mat(cv::Mat(right_of_left)), "P2(0,3)"},
      {"P2", mat(cv::Mat(vertical)), "horizontal rig"},
      {"P2", mat(cv::Mat(other_cx)), "CALIB_ZERO_DISPARITY"},
      {"P1", mat(cv::Mat(base_.right.P)), "P1's last column"},
      {"K1", [](cv::FileStorage& fs) { fs << "eye"; }, "K1 is not a matrix"},
  };
  for (const auto& [key, writer, message] : cases) {
    const std::string e = read_error({}, {{key, writer}});
    EXPECT_TRUE(contains(e, message)) << key << " -> " << message << ": " << e;
  }
}

TEST_F(CalibrationFile, MissingAndUnreadableFiles) {
  const std::string missing = dir_.file("nope.yaml");
  std::string e = error_of([&] { (void)read_calibration(missing); });
  EXPECT_TRUE(contains(e, missing)) << e;
  EXPECT_TRUE(contains(e, "does not exist")) << e;
  EXPECT_TRUE(contains(error_of([&] { (void)read_calibration(dir_.file("")); }), "not a file"));

  const std::string garbage = dir_.file("garbage.yaml");
  std::ofstream(garbage) << "%YAML:1.0\nK1: [1, 2\n  : : {\n";
  e = error_of([&] { (void)read_calibration(garbage); });
  EXPECT_FALSE(e.empty());
  EXPECT_TRUE(contains(e, garbage)) << e;

  const std::string empty = dir_.file("empty.xml");
  std::ofstream(empty) << "";
  EXPECT_FALSE(error_of([&] { (void)read_calibration(empty); }).empty());
}

TEST_F(CalibrationFile, FailedWritesLeaveNoFile) {
  const std::string bad_dir = dir_.file("no/such/dir/out.yaml");
  EXPECT_TRUE(contains(error_of([&] { write_calibration(bad_dir, base_); }), "cannot write"));
  EXPECT_FALSE(std::filesystem::exists(bad_dir));
  const std::string bad_ext = dir_.file("out.txt");
  EXPECT_TRUE(contains(error_of([&] { write_calibration(bad_ext, base_); }), ".yaml"));
  EXPECT_FALSE(std::filesystem::exists(bad_ext));
  StereoCalibration bad = base_;
  bad.mount_height_m = 0;
  const std::string invalid = dir_.file("invalid.yaml");
  EXPECT_TRUE(contains(error_of([&] { write_calibration(invalid, bad); }), "mount_height_m"));
  EXPECT_FALSE(std::filesystem::exists(invalid));
}

TEST(RectifiedCalibration, GeometryIsWhatWasGiven) {
  const StereoCalibration c = rectified_calibration(320, 240, 250.0, 159.5, 119.5, 0.06, 1.6, 45);
  EXPECT_EQ(c.validate(), "");
  const RectifiedGeometry g = c.geometry();
  EXPECT_EQ(g.width, 320);
  EXPECT_EQ(g.height, 240);
  EXPECT_DOUBLE_EQ(g.f, 250.0);
  EXPECT_DOUBLE_EQ(g.cx, 159.5);
  EXPECT_DOUBLE_EQ(g.cy, 119.5);
  EXPECT_DOUBLE_EQ(g.baseline_m, 0.06);
  EXPECT_DOUBLE_EQ(g.mount_height_m, 1.6);
  EXPECT_DOUBLE_EQ(g.mount_tilt_deg, 45.0);
  // Q maps (x, y, d, 1) to depth f B / d.
  const cv::Vec4d p = c.q_from_projections() * cv::Vec4d(159.5, 119.5, 15.0, 1.0);
  EXPECT_NEAR(p[2] / p[3], 250.0 * 0.06 / 15.0, 1e-12);
}

}  // namespace
}  // namespace glasses::calib

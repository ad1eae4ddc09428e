// SPDX-License-Identifier: Apache-2.0
// The fast engine against the model's golden words (tests/data/fast_golden, made by
// make_fast_golden in the development build on x86), on every Highway target this CPU runs: on
// x86 its SIMD targets and the scalar one, under qemu-aarch64 (cortex-a72) and qemu-arm
// (cortex-a15) NEON and the scalar one. The device build runs it natively and cross (make
// test-arm); the target each run used is printed.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "glasses/stereo/error.hpp"
#include "glasses/stereo/fast_engine.hpp"
#include "golden_cases.hpp"

namespace glasses {
namespace {

const std::string kDataDir = std::string(GLASSES_SOURCE_DIR) + "/tests/data/fast_golden";

struct TargetGuard {
  ~TargetGuard() { hwy::SetSupportedTargetsForTest(0); }
};

/// Words of `got` that differ from `want` (all of them when the sizes differ), and the first one.
int differing_words(const cv::Mat& got, const cv::Mat& want, std::string& first) {
  if (got.size() != want.size() || got.type() != want.type()) {
    first = fmt::format("size {}x{} type {} vs {}x{} type {}", got.cols, got.rows, got.type(),
                        want.cols, want.rows, want.type());
    return static_cast<int>(want.total());
  }
  int count = 0;
  for (int y = 0; y < want.rows; ++y) {
    for (int x = 0; x < want.cols; ++x) {
      const auto g = got.at<std::uint16_t>(y, x);
      const auto w = want.at<std::uint16_t>(y, x);
      if (g != w && count++ == 0) first = fmt::format("({}, {}): {:#06x} vs {:#06x}", x, y, g, w);
    }
  }
  return count;
}

/// The targets to check: those the engine dispatches to on this CPU, plus the one this file is
/// compiled for (HWY_STATIC_TARGET, NEON on Arm), should the engine not list it
/// (HasTheSimdAndTheScalarTarget and DispatchesToTheSimdTargetByItself report that separately).
std::vector<std::int64_t> targets_to_check() {
  std::vector<std::int64_t> targets = stereo::fast_engine_targets();
  bool has_static = false;
  for (const std::int64_t t : targets) has_static |= t == HWY_STATIC_TARGET;
  if (!has_static) targets.insert(targets.begin(), HWY_STATIC_TARGET);
  return targets;
}

std::string target_names() {
  std::string names;
  for (const std::int64_t t : stereo::fast_engine_targets()) {
    names += std::string(names.empty() ? "" : " ") + hwy::TargetName(t);
  }
  return names;
}

TEST(FastGolden, HasTheSimdAndTheScalarTarget) {
  const std::vector<std::int64_t> targets = stereo::fast_engine_targets();
  std::printf("fast engine targets on this CPU: %s\n", target_names().c_str());
  bool scalar = false;
  bool simd = false;
  for (const std::int64_t t : targets) {
    scalar |= t == HWY_EMU128 || t == HWY_SCALAR;
#if HWY_ARCH_ARM
    simd |= t == HWY_NEON;
#else
    simd |= t != HWY_EMU128 && t != HWY_SCALAR;
#endif
  }
  EXPECT_TRUE(scalar) << "no portable (EMU128/SCALAR) target among " << target_names();
  EXPECT_TRUE(simd) << "no SIMD target (NEON on Arm) among " << target_names();
}

// Without a forced target the engine runs its SIMD code: on armhf Debian's libhwy reports only
// its portable targets, and the engine takes NEON itself when the CPU has it (fast_kernels.cpp).
TEST(FastGolden, DispatchesToTheSimdTargetByItself) {
  const std::string active = stereo::fast_engine_active_target();
  std::printf("fast engine runs %s\n", active.c_str());
#if HWY_ARCH_ARM
  EXPECT_EQ(active, "NEON");
#else
  EXPECT_NE(active, hwy::TargetName(HWY_EMU128));
  EXPECT_NE(active, hwy::TargetName(HWY_SCALAR));
#endif
}

class FastGoldenCase : public ::testing::TestWithParam<deploy::GoldenCase> {};

TEST_P(FastGoldenCase, EqualsTheModelOnEveryTarget) {
  const deploy::GoldenCase& c = GetParam();
  cv::Mat left;
  cv::Mat right;
  deploy::golden_input(c, kDataDir, left, right);
  const cv::Mat golden = deploy::read_png(kDataDir + "/" + c.name + ".png");
  // A golden frame of mostly invalid (0) words would show little: most pixels have a disparity.
  ASSERT_GT(cv::countNonZero(golden), static_cast<int>(golden.total() / 3)) << c.name;
  TargetGuard guard;
  stereo::EngineOptions options;
  options.config = c.config;
  options.threads = 1;  // the device program's default; two threads: TwoThreadWavefront
  stereo::FastEngine engine(options);
  for (const std::int64_t target : targets_to_check()) {
    hwy::SetSupportedTargetsForTest(target);
    const std::string active = stereo::fast_engine_active_target();
    ASSERT_EQ(active, hwy::TargetName(target)) << "dispatch did not switch";
    cv::Mat words;
    engine.compute(left, right, words);
    std::string first;
    const int differ = differing_words(words, golden, first);
    std::printf("%s on %s: %d of %zu words differ from the model's\n", c.name.c_str(),
                active.c_str(), differ, golden.total());
    EXPECT_EQ(differ, 0) << c.name << " (" << stereo::describe(c.config) << ") on " << active
                         << ", first at " << first;
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, FastGoldenCase, ::testing::ValuesIn(deploy::golden_cases()),
                         [](const ::testing::TestParamInfo<deploy::GoldenCase>& param_info) {
                           std::string name = param_info.param.name;
                           for (char& ch : name) {
                             if (ch == '-') ch = '_';
                           }
                           return name;
                         });

// The row wavefront over two threads gives the same words on every target.
TEST(FastGolden, TwoThreadWavefront) {
  const deploy::GoldenCase c = deploy::golden_cases().back();
  cv::Mat left;
  cv::Mat right;
  deploy::golden_input(c, kDataDir, left, right);
  const cv::Mat golden = deploy::read_png(kDataDir + "/" + c.name + ".png");
  TargetGuard guard;
  stereo::EngineOptions options;
  options.config = c.config;
  options.threads = 2;
  stereo::FastEngine engine(options);
  for (const std::int64_t target : targets_to_check()) {
    hwy::SetSupportedTargetsForTest(target);
    cv::Mat words;
    engine.compute(left, right, words);
    std::string first;
    EXPECT_EQ(differing_words(words, golden, first), 0)
        << c.name << " on " << stereo::fast_engine_active_target() << ", first at " << first;
  }
}

// The comparison above can fail: one changed word is found and named.
TEST(FastGolden, ACorruptedGoldenWordIsFound) {
  const deploy::GoldenCase c = deploy::golden_cases().front();
  cv::Mat golden = deploy::read_png(kDataDir + "/" + c.name + ".png");
  cv::Mat corrupted = golden.clone();
  corrupted.at<std::uint16_t>(golden.rows / 2, golden.cols / 2) ^= 0x0010;
  std::string first;
  EXPECT_EQ(differing_words(corrupted, golden, first), 1);
  EXPECT_NE(first.find(fmt::format("({}, {})", golden.cols / 2, golden.rows / 2)),
            std::string::npos);
}

TEST(FastGolden, AMissingGoldenFileIsOneClearError) {
  try {
    (void)deploy::read_png(kDataDir + "/no-such-case.png");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-case.png' cannot be read"), std::string::npos);
  }
}

}  // namespace
}  // namespace glasses

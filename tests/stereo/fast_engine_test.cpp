// SPDX-License-Identifier: Apache-2.0
// The fast engine against the model, word for word, on every Highway target the CPU supports
// (including the portable EMU128 target), with 1, 2 and 3 threads, with and without rectification
// tables, over a parameter sweep and crops of the real scenes. Also: buffer reuse without
// allocation, the bit-exact rectify_into(), and bad input.
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#if defined(GLASSES_HAVE_IMGCODECS)
#include <opencv2/imgcodecs.hpp>
#endif

#include "glasses/model/model.hpp"
#include "glasses/stereo/error.hpp"
#include "glasses/stereo/fast_engine.hpp"
#include "reference_support.hpp"

// Allocations through operator new, counted in fast_alloc_counter.cpp.
long fast_test_allocations();

namespace glasses {
namespace {

using stereo::CensusWindow;
using stereo::StereoConfig;
using stereo::SubpixelFit;

StereoConfig make_config(int w, int h, int D, CensusWindow win = CensusWindow::k9x7) {
  StereoConfig c;
  c.width = w;
  c.height = h;
  c.disparities = D;
  c.census = win;
  return c;
}

cv::Mat run_model(const StereoConfig& c, const test::ImagePair& pair,
                  std::shared_ptr<const stereo::RectTable> rect = nullptr) {
  model::StereoModel m(c, std::move(rect));
  cv::Mat out;
  m.compute(pair.left, pair.right, out);
  return out;
}

// Restores the real CPU targets when a test ends (also on failure).
struct TargetGuard {
  ~TargetGuard() { hwy::SetSupportedTargetsForTest(0); }
};

// Runs the fast engine with `threads` threads on every target; "" when all equal `expected`.
std::string check_all_targets(const StereoConfig& c, const test::ImagePair& pair,
                              const cv::Mat& expected, int threads,
                              std::shared_ptr<const stereo::RectTable> rect = nullptr) {
  TargetGuard guard;
  stereo::EngineOptions o;
  o.config = c;
  o.rect = std::move(rect);
  o.threads = threads;
  stereo::FastEngine engine(o);
  for (const std::int64_t target : stereo::fast_engine_targets()) {
    hwy::SetSupportedTargetsForTest(target);
    const std::string active = stereo::fast_engine_active_target();
    if (active != hwy::TargetName(target)) {
      return "dispatch did not switch to " + std::string(hwy::TargetName(target)) + " (got " +
             active + ")";
    }
    cv::Mat out;
    engine.compute(pair.left, pair.right, out);
    const std::string diff = test::first_difference(out, expected, "fast", "model");
    if (!diff.empty()) {
      return fmt::format("{} target {} threads {}{}: {}", stereo::describe(c), active, threads,
                         o.rect ? " rect" : "", diff);
    }
  }
  return {};
}

TEST(FastEngine, CompilesScalarAndSimdTargets) {
  const std::vector<std::int64_t> targets = stereo::fast_engine_targets();
  ASSERT_GE(targets.size(), 2u) << "expected at least one SIMD target and the scalar one";
  bool has_emu = false;
  for (const std::int64_t t : targets) has_emu |= (t == HWY_EMU128 || t == HWY_SCALAR);
  EXPECT_TRUE(has_emu);
  std::string names;
  for (const std::int64_t t : targets) names += std::string(hwy::TargetName(t)) + " ";
  std::printf("fast engine targets on this CPU: %s\n", names.c_str());
}

// ---- 1. Sweep over D, window, penalties and sizes (random noise and shifted textures) ----

struct Penalties {
  int p1;
  int p2;  // kWindowMaxP2: the window's largest P2 (stereo::max_p2)
};

constexpr int kWindowMaxP2 = -1;
int penalty_p2(const Penalties& p, CensusWindow window) {
  return p.p2 == kWindowMaxP2 ? stereo::max_p2(window) : p.p2;
}

using SweepParam = std::tuple<int, CensusWindow, Penalties>;
class FastSweep : public ::testing::TestWithParam<SweepParam> {};

TEST_P(FastSweep, FastEqualsModel) {
  const auto [D, window, penalties] = GetParam();
  const int wh = stereo::census_height(window);
  const std::vector<std::pair<int, int>> sizes = {{D + 1, wh}, {D + 15, 11}, {D + 40, 16}};
  std::uint32_t seed = static_cast<std::uint32_t>(D * 131 + static_cast<int>(window) * 17 +
                                                  penalties.p1 * 3 + penalties.p2);
  for (const auto& [w, h] : sizes) {
    StereoConfig c = make_config(w, h, D, window);
    c.p1 = penalties.p1;
    c.p2 = penalty_p2(penalties, window);
    for (int kind = 0; kind < 2; ++kind) {
      const test::ImagePair pair = kind == 0 ? test::random_noise_pair(w, h, ++seed)
                                             : test::random_shifted_pair(w, h, D, ++seed);
      const cv::Mat expected = run_model(c, pair);
      for (int threads = 1; threads <= 3; ++threads) {
        const std::string e = check_all_targets(c, pair, expected, threads);
        ASSERT_TRUE(e.empty()) << e;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    All, FastSweep,
    ::testing::Combine(
        ::testing::Values(32, 64, 128),
        ::testing::Values(CensusWindow::k5x5, CensusWindow::k7x7, CensusWindow::k9x7),
        ::testing::Values(Penalties{10, 120}, Penalties{0, 0}, Penalties{127, kWindowMaxP2},
                          Penalties{0, kWindowMaxP2}, Penalties{127, 127})),
    [](const ::testing::TestParamInfo<SweepParam>& param_info) {
      const Penalties p = std::get<2>(param_info.param);
      return fmt::format("D{}_{}_P{}_{}", std::get<0>(param_info.param),
                         stereo::census_width(std::get<1>(param_info.param)) * 10 +
                             stereo::census_height(std::get<1>(param_info.param)),
                         p.p1, penalty_p2(p, std::get<1>(param_info.param)));
    });

// ---- 2. Selection parameters: uniqueness, left-right tolerance, fit, median ----

TEST(FastEngine, SelectionParameters) {
  std::uint32_t seed = 500;
  for (const int D : {32, 64}) {
    const int w = D + 37;
    const int h = 19;
    const test::ImagePair shifted = test::random_shifted_pair(w, h, D, ++seed);
    const test::ImagePair noise = test::random_noise_pair(w, h, ++seed);
    for (const int u : {0, 5, 10, 99}) {
      for (const int t : {-1, 0, 1, 7}) {
        for (const SubpixelFit fit : {SubpixelFit::kEquiangular, SubpixelFit::kParabola}) {
          for (const bool median : {false, true}) {
            StereoConfig c = make_config(w, h, D);
            c.uniqueness = u;
            c.lr_tolerance = t;
            c.fit = fit;
            c.median = median;
            for (const test::ImagePair* pair : {&shifted, &noise}) {
              const cv::Mat expected = run_model(c, *pair);
              const std::string e = check_all_targets(c, *pair, expected, 1 + (u + t + 1) % 3);
              ASSERT_TRUE(e.empty()) << e;
            }
          }
        }
      }
    }
  }
}

// The edge-adaptive P2 (P2' = max(P1, P2 >> 1) across an intensity step >= E) for thresholds from
// "every step" to "never", with penalties where the halving changes P2 or is clamped at P1.
TEST(FastEngine, EdgeThresholds) {
  std::uint32_t seed = 700;
  for (const int e : {0, 1, 4, 8, 40, 255}) {
    for (const Penalties pen :
         {Penalties{10, 120}, Penalties{100, 120}, Penalties{0, 1}, Penalties{127, kWindowMaxP2}}) {
      StereoConfig c = make_config(97, 15, 64);
      c.edge_threshold = e;
      c.p1 = pen.p1;
      c.p2 = penalty_p2(pen, c.census);
      const test::ImagePair pair = test::random_shifted_pair(c.width, c.height, 64, ++seed);
      const cv::Mat expected = run_model(c, pair);
      const std::string err = check_all_targets(c, pair, expected, 1 + e % 3);
      ASSERT_TRUE(err.empty()) << err;
    }
  }
}

// The engine carries un-normalised path values and renormalises only when a minimum reaches a
// threshold (60000 in use: never on small images). Low thresholds force that branch often.
TEST(FastEngine, RenormalisationBranch) {
  struct Restore {
    ~Restore() { stereo::set_fast_engine_rebase_threshold_for_testing(0); }
  } restore;
  std::uint32_t seed = 800;
  for (const int threshold : {1, 50, 300, 2000}) {
    stereo::set_fast_engine_rebase_threshold_for_testing(threshold);
    for (const int D : {32, 128}) {
      StereoConfig c = make_config(D + 70, 25, D);
      c.p2 = stereo::max_p2(c.census);  // the largest path values
      const test::ImagePair pair = test::random_shifted_pair(c.width, c.height, D, ++seed);
      const cv::Mat expected = run_model(c, pair);
      const std::string err = check_all_targets(c, pair, expected, 2);
      ASSERT_TRUE(err.empty()) << "threshold " << threshold << ": " << err;
    }
  }
}

// Larger image, default config: rows long enough for the wavefront to run ahead and wait.
TEST(FastEngine, WavefrontOnLargerImages) {
  for (const int D : {64, 128}) {
    const StereoConfig c = make_config(D + 200, 60, D);
    const test::ImagePair pair = test::random_shifted_pair(c.width, c.height, D, 900u + D);
    const cv::Mat expected = run_model(c, pair);
    for (int threads = 1; threads <= 3; ++threads) {
      const std::string e = check_all_targets(c, pair, expected, threads);
      ASSERT_TRUE(e.empty()) << e;
    }
  }
}

// Odd widths, D128 and the aid's sensor size 752x480 (the sizes of the speed benchmark), on every
// target, 1 and 2 threads.
TEST(FastEngine, OddWidthsAndSensorSize) {
  std::uint32_t seed = 4000;
  for (const auto& [w, h, D] : std::vector<std::tuple<int, int, int>>{
           {129, 9, 128}, {197, 13, 64}, {333, 21, 128}, {751, 12, 64}}) {
    const StereoConfig c = make_config(w, h, D);
    const test::ImagePair pair = test::random_shifted_pair(w, h, D, ++seed);
    const cv::Mat expected = run_model(c, pair);
    for (const int threads : {1, 2}) {
      const std::string e = check_all_targets(c, pair, expected, threads);
      ASSERT_TRUE(e.empty()) << e;
    }
  }
  // 752x480 D64 once (the model takes a while), best target, wavefront over 2 threads.
  const StereoConfig c = make_config(752, 480, 64);
  const test::ImagePair pair = test::random_shifted_pair(752, 480, 64, 4100);
  stereo::EngineOptions o;
  o.config = c;
  o.threads = 2;
  stereo::FastEngine engine(o);
  cv::Mat out;
  engine.compute(pair.left, pair.right, out);
  EXPECT_EQ(test::first_difference(out, run_model(c, pair), "fast", "model"), "");
}

// ---- 2b. Frames in flight (submit / collect) ----

// Every frame of a stream, submitted up to threads() at a time, equals the model's; on every
// target, 1-3 threads, with rectification; interleaved with compute() between the rounds.
TEST(FastEngine, FramesInFlightEqualModel) {
  TargetGuard guard;
  const int w = 141;
  const int h = 23;
  const StereoConfig c = make_config(w, h, 64);
  auto rect = std::make_shared<const stereo::RectTable>(test::random_rect_table(w, h, 4, 31));
  std::vector<test::ImagePair> pairs;
  std::vector<cv::Mat> expected;
  for (std::uint32_t i = 0; i < 5; ++i) {
    pairs.push_back(test::random_shifted_pair(w, h, 64, 500 + i));
    expected.push_back(run_model(c, pairs.back(), rect));
  }
  for (const int threads : {1, 2, 3}) {
    stereo::EngineOptions o;
    o.config = c;
    o.rect = rect;
    o.threads = threads;
    stereo::FastEngine engine(o);
    for (const std::int64_t target : stereo::fast_engine_targets()) {
      hwy::SetSupportedTargetsForTest(target);
      std::vector<cv::Mat> out(pairs.size());
      std::size_t next_collect = 0;
      for (std::size_t f = 0; f < pairs.size(); ++f) {
        if (engine.frames_in_flight() == threads) {
          engine.collect();
          ++next_collect;
        }
        engine.submit(pairs[f].left, pairs[f].right, out[f]);
      }
      while (engine.frames_in_flight() > 0) engine.collect();
      for (std::size_t f = 0; f < pairs.size(); ++f) {
        ASSERT_EQ(test::first_difference(out[f], expected[f], "fast", "model"), "")
            << "frame " << f << " target " << hwy::TargetName(target) << " threads " << threads;
      }
      cv::Mat single;
      engine.compute(pairs[1].left, pairs[1].right, single);
      ASSERT_EQ(test::first_difference(single, expected[1], "fast", "model"), "");
    }
  }
}

// After the first round, a stream allocates nothing: no buffers, no operator new, same outputs.
TEST(FastEngine, FramesInFlightDoNotAllocate) {
  const StereoConfig c = make_config(120, 20, 32);
  stereo::EngineOptions o;
  o.config = c;
  o.threads = 2;
  stereo::FastEngine engine(o);
  const test::ImagePair a = test::random_shifted_pair(120, 20, 32, 61);
  const test::ImagePair b = test::random_shifted_pair(120, 20, 32, 62);
  cv::Mat out_a;
  cv::Mat out_b;
  engine.submit(a.left, a.right, out_a);
  engine.submit(b.left, b.right, out_b);
  engine.collect();
  engine.collect();
  const std::size_t buffers = engine.buffer_allocations();
  const long before = fast_test_allocations();
  engine.submit(b.left, b.right, out_a);
  engine.submit(a.left, a.right, out_b);
  engine.collect();
  engine.collect();
  EXPECT_EQ(fast_test_allocations(), before) << "submit()/collect() allocated with operator new";
  EXPECT_EQ(engine.buffer_allocations(), buffers);
  EXPECT_EQ(test::first_difference(out_a, run_model(c, b), "fast", "model"), "");
  EXPECT_EQ(test::first_difference(out_b, run_model(c, a), "fast", "model"), "");
}

// Misuse gives one clear error, never a hang.
TEST(FastEngine, FramesInFlightMisuse) {
  stereo::EngineOptions o;
  o.config = make_config(80, 12, 32);
  o.threads = 1;
  stereo::FastEngine engine(o);
  const test::ImagePair pair = test::random_noise_pair(80, 12, 3);
  cv::Mat out;
  EXPECT_THROW(engine.collect(), Error);
  engine.submit(pair.left, pair.right, out);
  EXPECT_EQ(engine.frames_in_flight(), 1);
  cv::Mat other;
  EXPECT_THROW(engine.submit(pair.left, pair.right, other), Error);
  EXPECT_THROW(engine.compute(pair.left, pair.right, other), Error);
  engine.collect();
  EXPECT_EQ(engine.frames_in_flight(), 0);
  const cv::Mat small(5, 5, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(engine.submit(small, small, other), Error);
  EXPECT_EQ(engine.frames_in_flight(), 0);
  engine.submit(pair.left, pair.right, other);  // the engine is still usable; destroyed in flight
}

// ---- 3. Rectification ----

TEST(FastEngine, RectifyIntoEqualsRectify) {
  for (const int shift : {3, 4, 5, 6}) {
    const int w = 77 + shift;
    const int h = 41;
    const stereo::RectTable t = test::random_rect_table(w, h, shift, 70u + shift);
    const test::ImagePair pair = test::random_noise_pair(w, h, 80u + shift);
    std::vector<std::int64_t> scratch(2 * static_cast<std::size_t>(t.nodes_x));
    for (const bool mirrored : {false, true}) {
      cv::Mat expected;
      stereo::rectify(t, t.right, pair.right, expected);
      cv::Mat got(h, w + 5, CV_8UC1, cv::Scalar(0));
      stereo::rectify_into(t, t.right, pair.right, got.data, got.step[0], mirrored, scratch.data(),
                           0, h);
      cv::Mat cropped = got(cv::Rect(0, 0, w, h)).clone();
      if (mirrored) cv::flip(cropped, cropped, 1);
      ASSERT_EQ(cv::countNonZero(cropped != expected), 0) << "shift " << shift;
    }
  }
}

TEST(FastEngine, WithRectTables) {
  std::uint32_t seed = 1000;
  for (const int shift : {3, 4, 6}) {
    for (const int D : {32, 64}) {
      const StereoConfig c = make_config(D + 29, 23, D);
      auto table = std::make_shared<const stereo::RectTable>(
          test::random_rect_table(c.width, c.height, shift, ++seed));
      const test::ImagePair pair = test::random_shifted_pair(c.width, c.height, D, ++seed);
      const cv::Mat expected = run_model(c, pair, table);
      for (int threads = 1; threads <= 3; ++threads) {
        const std::string e = check_all_targets(c, pair, expected, threads, table);
        ASSERT_TRUE(e.empty()) << e;
      }
    }
  }
  // An identity table gives the same frame as no table.
  const StereoConfig c = make_config(100, 20, 32);
  const test::ImagePair pair = test::random_shifted_pair(c.width, c.height, 32, 7);
  auto id = std::make_shared<const stereo::RectTable>(stereo::RectTable::identity(100, 20));
  const std::string e = check_all_targets(c, pair, run_model(c, pair), 2, id);
  EXPECT_TRUE(e.empty()) << e;
}

// ---- 4. Crops of the real scenes ----

TEST(FastEngine, RealSceneCrops) {
#if !defined(GLASSES_HAVE_IMGCODECS)
  GTEST_SKIP() << "built without opencv_imgcodecs";
#else
  const std::filesystem::path root = test::data_dir() / "middlebury_v2";
  int scenes = 0;
  for (const auto& [scene, D] :
       std::vector<std::pair<std::string, int>>{{"teddy", 64}, {"tsukuba", 32}, {"venus", 32}}) {
    const cv::Mat l = cv::imread((root / scene / "imL.png").string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat r = cv::imread((root / scene / "imR.png").string(), cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty()) continue;
    ++scenes;
    // A crop wide enough for the search range, from the middle of the scene.
    const int w = std::min(l.cols, D + 140);
    const int h = std::min(l.rows, 48);
    const cv::Rect roi((l.cols - w) / 2, (l.rows - h) / 2, w, h);
    const test::ImagePair pair{l(roi).clone(), r(roi).clone()};
    for (const int D2 : {D, 128}) {
      if (w <= D2) continue;
      const StereoConfig c = make_config(w, h, D2);
      const cv::Mat expected = run_model(c, pair);
      const std::string e = check_all_targets(c, pair, expected, scene == "teddy" ? 2 : 3);
      ASSERT_TRUE(e.empty()) << scene << ": " << e;
    }
  }
  if (scenes == 0) GTEST_SKIP() << "no Middlebury scenes under " << root;
#endif
}

// ---- 5. Buffer reuse, no allocation per frame ----

TEST(FastEngine, SecondFrameReusesBuffersAndDoesNotAllocate) {
  for (const int threads : {1, 3}) {
    StereoConfig c = make_config(150, 30, 64);
    stereo::EngineOptions o;
    o.config = c;
    o.threads = threads;
    o.rect = std::make_shared<const stereo::RectTable>(test::random_rect_table(150, 30, 4, 5));
    stereo::FastEngine engine(o);
    const test::ImagePair a = test::random_shifted_pair(150, 30, 64, 11);
    const test::ImagePair b = test::random_shifted_pair(150, 30, 64, 12);
    cv::Mat out;
    engine.compute(a.left, a.right, out);
    const cv::Mat first = out.clone();
    const std::size_t buffers = engine.buffer_allocations();
    const std::uint8_t* data = out.data;
    const long before = fast_test_allocations();
    engine.compute(b.left, b.right, out);
    const long after = fast_test_allocations();
    EXPECT_EQ(after, before) << "compute() allocated with operator new";
    EXPECT_EQ(engine.buffer_allocations(), buffers);
    EXPECT_EQ(out.data, data) << "the output frame was reallocated";
    EXPECT_EQ(test::first_difference(first, run_model(c, a, o.rect), "fast", "model"), "");
    EXPECT_EQ(test::first_difference(out, run_model(c, b, o.rect), "fast", "model"), "");
    EXPECT_NE(test::first_difference(first, out, "first", "second"), "");
  }
}

// The engine is registered under "fast" and reachable through the registry.
TEST(FastEngine, Registry) {
  stereo::register_builtin_engines();
  stereo::EngineOptions o;
  o.config = make_config(80, 12, 32);
  auto engine = stereo::make_engine("fast", o);
  EXPECT_EQ(engine->name(), "fast");
  EXPECT_EQ(engine->config(), o.config);
}

// ---- 6. Bad input ----

TEST(FastEngine, RejectsBadInput) {
  stereo::EngineOptions o;
  o.config = make_config(80, 12, 32);
  stereo::FastEngine engine(o);
  cv::Mat out;
  const cv::Mat good(12, 80, CV_8UC1, cv::Scalar(9));
  EXPECT_THROW(engine.compute(cv::Mat(12, 81, CV_8UC1), good, out), Error);
  EXPECT_THROW(engine.compute(good, cv::Mat(12, 80, CV_16UC1), out), Error);
  EXPECT_THROW(engine.compute(cv::Mat(), good, out), Error);
  EXPECT_THROW(engine.compute(good, cv::Mat(12, 80, CV_8UC3), out), Error);
  stereo::EngineOptions bad = o;
  bad.config.width = 32;
  EXPECT_THROW(stereo::FastEngine{bad}, Error);
  bad = o;
  bad.threads = 0;
  EXPECT_THROW(stereo::FastEngine{bad}, Error);
  bad = o;
  bad.rect = std::make_shared<const stereo::RectTable>(stereo::RectTable::identity(81, 12));
  EXPECT_THROW(stereo::FastEngine{bad}, Error);
  // A flat image is legal and gives a defined frame.
  engine.compute(good, good, out);
  EXPECT_EQ(out.type(), CV_16UC1);
  EXPECT_EQ(test::first_difference(out, run_model(o.config, {good, good}), "fast", "model"), "");
}

}  // namespace
}  // namespace glasses

// SPDX-License-Identifier: Apache-2.0
// No allocation per frame after the first: this executable interposes malloc & co. (glibc) and
// counts the calls made while GroundDetector::process runs on frames 2..N.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <numbers>

#include "glasses/ground/detector.hpp"
#include "glasses/ground/synthetic.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
inline void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)  // gcc; clang: __has_feature(address_sanitizer)
#define GLASSES_GROUND_ALLOC_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GLASSES_GROUND_ALLOC_UNDER_ASAN 1
#endif
#endif

#if defined(GLASSES_GROUND_ALLOC_UNDER_ASAN)
// Under ASan (scripts/sanitize.sh) malloc is the sanitizer's: memory from an interposed
// __libc_malloc would reach ASan's free() and crash the program before main. Count through the
// sanitizer allocator's hook instead (it sees malloc & co. and operator new alike).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*)(const volatile void*,
                                                                  std::size_t),
                                                         void (*)(const volatile void*));
namespace {
void on_sanitizer_malloc(const volatile void*, std::size_t) {
  note();
}
void on_sanitizer_free(const volatile void*) {}
[[maybe_unused]] const int g_hooks_installed =
    __sanitizer_install_malloc_and_free_hooks(on_sanitizer_malloc, on_sanitizer_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  note();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  note();
  void* p = __libc_memalign(a, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif

namespace glasses::ground {
namespace {

TEST(Allocation, NoneAfterTheFirstFrame) {
  const CameraGeometry g = synthetic::glasses_geometry();
  // A sequence that exercises every path: rotated and unrotated frames, previous-ground mode,
  // boxes, invalid blobs, and a wall (previous and nominal fallbacks).
  std::vector<cv::Mat> frames;
  for (double roll : {0.0, 10.0, -12.0, 1.0}) {
    synthetic::Scene s;
    s.noise_px = 0.1;
    s.dropout = 0.02;
    s.roll_rad = roll * std::numbers::pi / 180.0;
    s.boxes = {{-0.25, 0.25, 1.0, 1.3, 0.0, 0.5}};
    s.invalid = {cv::Rect(100, 200, 40, 30)};
    cv::Mat d;
    synthetic::render(g, s, d);
    frames.push_back(d);
  }
  synthetic::Scene wall;
  wall.wall_z = 0.7;
  cv::Mat w;
  synthetic::render(g, wall, w);
  for (int i = 0; i < 4; ++i) frames.push_back(w);
  GroundConfig cfg;
  cfg.max_previous_frames = 2;
  GroundDetector det(g, cfg);
  ObstacleMap map;
  det.process(frames[0], map);  // the first frame may allocate (output matrices)
  bool rotated = false, previous = false, nominal = false;
  long total = 0;
  for (int round = 0; round < 3; ++round) {
    for (const cv::Mat& f : frames) {
      g_allocations = 0;
      g_counting = true;
      const GroundResult& r = det.process(f, map);
      g_counting = false;
      total += g_allocations;
      rotated |= r.rotated;
      previous |= r.source == LineSource::kPrevious;
      nominal |= r.source == LineSource::kNominal;
    }
  }
  EXPECT_EQ(total, 0);
  EXPECT_TRUE(rotated);
  EXPECT_TRUE(previous);
  EXPECT_TRUE(nominal);
  // The counter works.
  g_allocations = 0;
  g_counting = true;
  cv::Mat probe(10, 10, CV_8UC1);
  g_counting = false;
  EXPECT_GT(g_allocations.load(), 0);
}

}  // namespace
}  // namespace glasses::ground

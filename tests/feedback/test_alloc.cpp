// SPDX-License-Identifier: Apache-2.0
// Feedback::update must not allocate on frames without a message: counted with a replaced global
// operator new (this file only replaces it; the count is read around the calls under test).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "glasses/feedback/feedback.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
// At -O1 (the ASan + UBSan build of scripts/sanitize.sh) gcc inlines these into gtest's test
// factory, sees free() on a pointer from a new-expression and warns (-Wmismatched-new-delete),
// not knowing that the operator new above is malloc. The pairing is right; silence that only here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace glasses::feedback {
namespace {

TEST(Feedback, UpdateIsAllocationFreeWithoutSpeech) {
  ground::ObstacleMap m;
  m.labels = cv::Mat(240, 320, CV_8UC1, cv::Scalar(static_cast<int>(ground::Label::kGround)));
  m.depth_m = cv::Mat(240, 320, CV_32FC1, cv::Scalar(2.5f));
  m.labels(cv::Rect(120, 150, 80, 90)).setTo(static_cast<int>(ground::Label::kObstacle));
  m.camera.focal_px = 246.8;  // the 45-degree rig: the centre distance is computed every frame
  m.camera.cx = 159.5;
  m.camera.cy = 119.5;
  m.camera.tilt_rad = 0.7854;
  Feedback fb(FeedbackConfig{});
  int spoken = 0;
  for (int f = 0; f < 3; ++f) spoken += fb.update(m, 50.0 * f).speech.has_value() ? 1 : 0;
  ASSERT_EQ(spoken, 1) << "the first alarm frame speaks (and may allocate)";
  const long before = g_allocations.load();
  for (int f = 3; f < 50; ++f) {
    const Decision d = fb.update(m, 50.0 * f);
    ASSERT_TRUE(d.motors[kCentre]);
    ASSERT_TRUE(d.center_distance_m.has_value());
    ASSERT_FALSE(d.speech.has_value());
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace glasses::feedback

// SPDX-License-Identifier: Apache-2.0
// The bounded frame queue of `glasses run`: live sources lose the oldest frame when processing
// falls behind (counted), recordings wait (lossless); close() drains, cancel() discards.
#include "frame_queue.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace {

using glasses::app::FrameQueue;

TEST(FrameQueue, DropOldestKeepsTheNewestFramesAndCountsTheRest) {
  FrameQueue<int> q(3, true);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(q.push(i));
  EXPECT_EQ(q.dropped(), 7u);
  q.close();
  EXPECT_EQ(q.pop(), 7);
  EXPECT_EQ(q.pop(), 8);
  EXPECT_EQ(q.pop(), 9);
  EXPECT_EQ(q.pop(), std::nullopt);
  EXPECT_FALSE(q.push(10));
}

TEST(FrameQueue, LosslessModeWaitsForRoom) {
  FrameQueue<int> q(2, false);
  std::thread producer([&] {
    for (int i = 0; i < 100; ++i) q.push(i);
    q.close();
  });
  int expected = 0;
  while (auto v = q.pop()) EXPECT_EQ(*v, expected++);
  producer.join();
  EXPECT_EQ(expected, 100);
  EXPECT_EQ(q.dropped(), 0u);
}

TEST(FrameQueue, PopForTimesOutWithoutFramesAndCancelDiscards) {
  FrameQueue<int> q(2, true);
  bool timed_out = false;
  EXPECT_EQ(q.pop_for(std::chrono::milliseconds(5), timed_out), std::nullopt);
  EXPECT_TRUE(timed_out);
  q.push(1);
  EXPECT_EQ(q.pop_for(std::chrono::milliseconds(5), timed_out), 1);
  EXPECT_FALSE(timed_out);
  q.push(2);
  q.cancel();
  EXPECT_EQ(q.pop(), std::nullopt);
  EXPECT_EQ(q.pop_for(std::chrono::milliseconds(5), timed_out), std::nullopt);
  EXPECT_FALSE(timed_out);
}

}  // namespace

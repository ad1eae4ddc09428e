// SPDX-License-Identifier: Apache-2.0
// A bounded frame queue between the source thread and the processing loop. Live sources drop the
// oldest frame when the queue is full (latency never grows); replays may block instead (lossless).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <utility>

namespace glasses::app {

template <typename T>
class FrameQueue {
 public:
  FrameQueue(std::size_t capacity, bool drop_oldest)
      : capacity_(capacity), drop_oldest_(drop_oldest) {}

  /// Adds a frame; with drop_oldest a full queue loses its oldest frame (counted), otherwise the
  /// call waits for room. Returns false when the queue was closed.
  bool push(T item) {
    std::unique_lock lock(mutex_);
    if (!drop_oldest_) room_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
    if (closed_) return false;
    if (items_.size() >= capacity_) {
      items_.pop_front();
      ++dropped_;
    }
    items_.push_back(std::move(item));
    ready_.notify_one();
    return true;
  }

  /// Next frame, or nothing once the queue is closed and empty.
  std::optional<T> pop() {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return closed_ || !items_.empty(); });
    return take_front();
  }

  /// Like pop(), but gives up after `timeout`: then `timed_out` is set and nothing is returned.
  template <typename Duration>
  std::optional<T> pop_for(Duration timeout, bool& timed_out) {
    std::unique_lock lock(mutex_);
    timed_out = !ready_.wait_for(lock, timeout, [&] { return closed_ || !items_.empty(); });
    return timed_out ? std::nullopt : take_front();
  }

  /// No more frames: pop() drains what is left, push() refuses.
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    ready_.notify_all();
    room_.notify_all();
  }

  /// Closes and throws away what is queued (the consumer stopped).
  void cancel() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    items_.clear();
    ready_.notify_all();
    room_.notify_all();
  }

  [[nodiscard]] std::size_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  // Called with the lock held.
  std::optional<T> take_front() {
    if (items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    room_.notify_one();
    return item;
  }

  const std::size_t capacity_;
  const bool drop_oldest_;
  mutable std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::deque<T> items_;
  std::size_t dropped_ = 0;
  bool closed_ = false;
};

}  // namespace glasses::app

#pragma once
// A one-value slot where the latest value wins: a writer's new value replaces one nobody has
// read yet, so a slow reader never builds a queue and always sees the newest data. The one
// hand-off between threads of the executive (clouds, odometry, replan requests and results,
// command targets, movers) and the publication protocol of every map backend (immutable
// snapshots swapped in by the single writer).
//
// Two ways to read, one per slot: as a mailbox (take(), waitTake(): the value is moved out and
// the slot is empty until the next put) or as a published value (latest(): a copy, the value
// stays). The mutex guards only the hand-off: nothing is computed under it, and a replaced
// value is destroyed after the lock is released (freeing a big snapshot never blocks a reader).
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <utility>

namespace mavplan {

template <class T>
class LatestSlot {
 public:
  using WallTime = std::chrono::steady_clock::time_point;

  LatestSlot() = default;
  explicit LatestSlot(T initial) : value_(std::move(initial)) {}
  LatestSlot(const LatestSlot&) = delete;
  LatestSlot& operator=(const LatestSlot&) = delete;

  // Replaces the value (read or not) and wakes the waiters.
  void put(T value) {
    std::optional<T> old(std::move(value));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      value_.swap(old);
    }
    cv_.notify_all();
  }

  // The value, moved out; none when nothing was put since the last take.
  std::optional<T> take() {
    std::optional<T> out;
    std::lock_guard<std::mutex> lock(mutex_);
    out.swap(value_);
    return out;
  }

  // A copy of the value; none before the first put.
  std::optional<T> latest() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return value_;
  }

  // Waits until there is a value, the slot is closed or `deadline` passes; then take().
  std::optional<T> waitTake(WallTime deadline = WallTime::max()) {
    std::unique_lock<std::mutex> lock(mutex_);
    waitLocked(lock, deadline);
    std::optional<T> out;
    if (!closed_) out.swap(value_);
    return out;
  }

  // Waits like waitTake() without taking; true when there is a value (and the slot is open).
  bool waitFilled(WallTime deadline = WallTime::max()) {
    std::unique_lock<std::mutex> lock(mutex_);
    waitLocked(lock, deadline);
    return !closed_ && value_.has_value();
  }

  // Wakes every waiter for good: waits return at once from now on (shutdown).
  void close() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }

 private:
  void waitLocked(std::unique_lock<std::mutex>& lock, WallTime deadline) {
    const auto ready = [this] { return closed_ || value_.has_value(); };
    if (deadline == WallTime::max())
      cv_.wait(lock, ready);
    else
      cv_.wait_until(lock, deadline, ready);
  }

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<T> value_;
  bool closed_ = false;
};

}  // namespace mavplan

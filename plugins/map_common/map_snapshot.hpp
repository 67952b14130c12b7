#pragma once
// The publication protocol every map backend uses. The cloud thread (the only writer) builds
// a complete, immutable snapshot off to the side and then swaps it in here; readers copy the
// shared_ptr. The mutex guards only that pointer copy, so neither side ever waits for more
// than a pointer swap, and a reader keeps its snapshot alive for as long as it holds it.
#include <memory>
#include <mutex>
#include <utility>

namespace mavplan::maps {

template <class T>
class SnapshotSlot {
 public:
  explicit SnapshotSlot(std::shared_ptr<const T> initial) : current_(std::move(initial)) {}

  void publish(std::shared_ptr<const T> next) {
    std::shared_ptr<const T> old;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      old = std::exchange(current_, std::move(next));
    }
    // `old` is released here, outside the lock: freeing a big snapshot never blocks a reader.
  }

  std::shared_ptr<const T> get() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return current_;
  }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const T> current_;
};

}  // namespace mavplan::maps

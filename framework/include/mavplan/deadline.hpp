#pragma once
// A call that may never return (a planner plugin that ignores its termination condition) run
// with a hard deadline. C++ cannot stop a thread, so a late call is abandoned: its thread runs on,
// detached, keeping alive what `work` captured (capture by value, shared_ptrs for shared state),
// and its result is dropped. A process holding abandoned calls should end with std::_Exit once
// its outputs are written: static destructors and dlclose() must not run under a live plugin.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace mavplan {

namespace detail {
std::atomic<int>& abandonedCallCount();
}

// A planner call's hard deadline (wall): twice its time limit plus half a second for set-up and
// smoothing. Past it the call is abandoned and counted as failed.
inline double plannerHardDeadlineS(double time_limit_s) { return 2.0 * time_limit_s + 0.5; }

// Calls abandoned at their deadline that have not returned since (process-wide).
inline int abandonedCalls() { return detail::abandonedCallCount().load(); }

// work()'s result if it returns within deadline_s wall seconds (its exception rethrown here),
// std::nullopt if not.
template <class R>
std::optional<R> callWithDeadline(std::function<R()> work, double deadline_s) {
  struct Shared {
    std::mutex mutex;
    std::condition_variable done_cv;
    bool done = false, abandoned = false;
    std::optional<R> value;
    std::exception_ptr error;
  };
  auto shared = std::make_shared<Shared>();
  std::thread([shared, fn = std::move(work)]() mutable {
    std::optional<R> value;
    std::exception_ptr error;
    try {
      value.emplace(fn());
    } catch (...) {
      error = std::current_exception();
    }
    // What `work` captured dies here, before the caller is told: a caller that returns and
    // unloads plugins must never race this thread destroying a plugin's planner.
    fn = nullptr;
    std::lock_guard<std::mutex> lock(shared->mutex);
    shared->value = std::move(value);
    shared->error = std::move(error);
    shared->done = true;
    if (shared->abandoned) --detail::abandonedCallCount();
    shared->done_cv.notify_all();
  }).detach();
  std::unique_lock<std::mutex> lock(shared->mutex);
  const auto until =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(std::min(deadline_s, 1e9)));
  if (!shared->done_cv.wait_until(lock, until, [&] { return shared->done; })) {
    shared->abandoned = true;
    ++detail::abandonedCallCount();
    return std::nullopt;
  }
  // Taken out, so the thread's last reference to `shared` holds nothing of the plugin's.
  if (shared->error) std::rethrow_exception(std::exchange(shared->error, nullptr));
  return std::exchange(shared->value, std::nullopt);
}

}  // namespace mavplan

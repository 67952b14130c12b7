#include <mavplan/deadline.hpp>

namespace mavplan::detail {
std::atomic<int>& abandonedCallCount() {
  static std::atomic<int> count{0};
  return count;
}
}  // namespace mavplan::detail

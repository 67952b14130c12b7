#include "realtime.hpp"

#include <pthread.h>
#include <sched.h>

#include <cstring>

namespace mavplan::ros1 {

std::string useRealTimePriority(int priority) {
  if (priority <= 0) return "";
  sched_param p{};
  p.sched_priority = priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
  if (err == 0) return "";
  return std::string("SCHED_FIFO ") + std::to_string(priority) + ": " + std::strerror(err) +
         (err == EPERM ? " (needs root, CAP_SYS_NICE or `ulimit -r`)" : "");
}

void useNormalPriority() {
  sched_param p{};
  p.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
}

}  // namespace mavplan::ros1

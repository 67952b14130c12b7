#pragma once
// Real-time scheduling for the command path (the stream's publisher, a simulator's receiver):
// SCHED_FIFO at `priority` for the calling thread, as a vehicle computer runs its control
// loops, so a busy planner or ray caster on the same cores cannot delay a command. Needs root,
// CAP_SYS_NICE or an rtprio limit (ulimit -r); without, the thread stays as it was.
#include <string>

namespace mavplan::ros1 {

// Returns "" on success, else why not (the thread's scheduling is then unchanged).
// `priority` 0 asks for nothing and succeeds.
std::string useRealTimePriority(int priority);
// Back to normal (SCHED_OTHER) scheduling for the calling thread: always allowed.
void useNormalPriority();

}  // namespace mavplan::ros1

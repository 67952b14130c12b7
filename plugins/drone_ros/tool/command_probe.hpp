#pragma once
// mavplan_ros command-probe: the command stream's rate and jitter as a vehicle-side node receives
// it, in a process of its own (as MAVROS or the DJI SDK node would be). The sim node also
// measures what it receives, but it shares its roscpp poll thread with the 600 KB scans it
// publishes; this probe publishes nothing, so its figures are the stream's, not the simulator's.
#include <string>

namespace mavplan::ros1 {

struct CommandProbeOptions {
  std::string topic = "/mavplan/cmd_vel";  // geometry_msgs/TwistStamped
  std::string out;                         // command_probe.json here (stdout always)
  double duration_s = 0.0;                 // > 0: end after this many wall seconds
  double master_timeout_s = 3.0;
  int rt_priority = 20;  // SCHED_FIFO of the receiving threads (0: normal; needs root or CAP_SYS_NICE)
};

// Runs until SIGINT/SIGTERM/SIGHUP (or duration_s); prints the figures as JSON.
int runCommandProbe(const CommandProbeOptions& options);

}  // namespace mavplan::ros1

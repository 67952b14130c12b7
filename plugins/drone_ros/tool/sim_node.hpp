#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace mavplan::ros1 {

struct SimNodeOptions {
  std::string world;  // sim world YAML
  std::uint64_t seed = 0;
  std::vector<std::string> set;  // KEY=VALUE SimDrone params
  std::string node_name = "mavplan_sim";
  std::string world_frame = "world";
  double takeoff_altitude_m = 2.0;  // the take-off service's altitude; RosDrone then trims it
  double master_timeout_s = 3.0;
  double duration_s = 0.0;  // > 0: end after this many wall seconds
  // Simulated seconds per wall second; not 1 implies sim_time.
  double speed = 1.0;
  // Publish /clock (simulated time) and set /use_sim_time on the master; stamps in simulated time.
  bool sim_time = false;
  // SCHED_FIFO priority of the threads that receive commands (roscpp's and the command
  // spinner's); 0: normal scheduling.
  int rt_priority = 20;
  std::string out;  // sim_summary.json here (ground truth)
};

// Runs until SIGINT/SIGTERM/SIGHUP (or duration_s); prints the ground truth as JSON.
int runSimNode(const SimNodeOptions& options);

}  // namespace mavplan::ros1

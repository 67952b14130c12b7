// mavplan_ros: the ROS 1 side of mavplan (the core never includes a ROS header):
//   mavplan_ros sim-node WORLD.yaml          the built-in simulator as a ROS node
//   mavplan_ros replay BAG --cloud-topic T   perception + a map backend over a bag's clouds
//   mavplan_ros dji-bridge                   DJI Onboard-SDK-ROS 3.8 <-> RosDrone's dji preset
//   mavplan_ros command-probe                the command stream's rate and jitter, received apart
#include "command_probe.hpp"
#include "dji_bridge.hpp"
#include "replay.hpp"
#include "sim_node.hpp"

#include <mavplan/errors.hpp>

#include <CLI/CLI.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"mavplan_ros: mavplan over ROS 1"};
  app.require_subcommand(1);
  mavplan::ros1::SimNodeOptions sim;
  CLI::App* node =
      app.add_subcommand("sim-node", "Run the built-in simulator as a ROS node (plain preset names)");
  node->add_option("world", sim.world, "sim world YAML (config/sim_worlds/)")
      ->required()
      ->check(CLI::ExistingFile);
  node->add_option("--seed", sim.seed, "seeds the forest, lidar and noise");
  node->add_option("--set", sim.set,
                   "KEY=VALUE SimDrone parameter (plugins/drone_sim/README.md); repeatable");
  node->add_option("--node-name", sim.node_name, "the ROS node's name");
  node->add_option("--world-frame", sim.world_frame, "frame of odometry and TF");
  node->add_option("--takeoff-altitude", sim.takeoff_altitude_m, "altitude of the take-off service (m)")
      ->check(CLI::Range(0.1, 1000.0));
  node->add_option("--duration", sim.duration_s, "end after this many wall seconds (0: on a signal)")
      ->check(CLI::NonNegativeNumber);
  node->add_option("--out", sim.out, "write sim_summary.json (ground truth) here");
  node->add_option("--speed", sim.speed, "simulated seconds per wall second (not 1: implies --sim-time)")
      ->check(CLI::Range(0.05, 20.0));
  node->add_option(
          "--rt-priority", sim.rt_priority,
          "SCHED_FIFO priority of the command receiving threads (0: normal; needs root or CAP_SYS_NICE)")
      ->check(CLI::Range(0, 99));
  node->add_flag("--sim-time", sim.sim_time,
                 "publish /clock and set /use_sim_time on the master (start this node before mavplan)");
  mavplan::ros1::ReplayOptions replay;
  CLI::App* rp = app.add_subcommand(
      "replay", "Perception + a map backend over every cloud of a bag, timed (no roscore needed)");
  rp->add_option("bag", replay.bag, "the bag file")->required();
  rp->add_option("--cloud-topic", replay.cloud_topic, "sensor_msgs/PointCloud2 topic")->required();
  rp->add_option("--odom-topic", replay.odom_topic,
                 "nav_msgs/Odometry topic for the sensor pose (default: the bag's /tf)");
  rp->add_option("--world-frame", replay.world_frame, "tf frame of the map (with /tf)");
  rp->add_option("--map", replay.map_type, "map backend type (mavplan plugins)");
  rp->add_option("--perception", replay.perception,
                 "file with a perception: block (default config/perception.yaml)");
  rp->add_option("--out", replay.out, "output directory")->required();
  mavplan::ros1::DjiBridgeOptions dji;
  CLI::App* bridge = app.add_subcommand(
      "dji-bridge", "DJI Onboard-SDK-ROS 3.8 topics and services as RosDrone's dji preset expects them");
  bridge->add_option("--world-frame", dji.world_frame, "frame of the odometry and TF (DJI's local ENU)");
  bridge->add_option("--body-frame", dji.body_frame, "the odometry's child frame");
  bridge->add_option("--odom-topic", dji.odom_topic, "nav_msgs/Odometry out");
  bridge->add_option("--service-prefix", dji.service_prefix,
                     "Trigger services PREFIX/{arm,takeoff,land,emergency}");
  bridge->add_flag("!--no-local-pos-ref", dji.set_local_pos_ref,
                   "do not call /dji_sdk/set_local_pos_ref at start (already set)");
  bridge->add_flag("!--no-tf", dji.tf, "do not broadcast world -> body with each odometry");
  bridge
      ->add_option("--max-skew", dji.max_skew_s,
                   "attitude/velocity older than a position by more: skipped (s)")
      ->check(CLI::Range(0.001, 10.0));
  bridge
      ->add_option("--service-timeout", dji.service_timeout_s, "a DJI service not answering in this long (s)")
      ->check(CLI::Range(0.1, 120.0));
  bridge->add_option("--duration", dji.duration_s, "end after this many wall seconds (0: on a signal)")
      ->check(CLI::NonNegativeNumber);
  mavplan::ros1::CommandProbeOptions probe;
  CLI::App* pr = app.add_subcommand(
      "command-probe", "Receive the command topic in a process of its own: its rate and interval jitter");
  pr->add_option("--topic", probe.topic, "geometry_msgs/TwistStamped command topic");
  pr->add_option("--out", probe.out, "write command_probe.json and command_probe.csv here");
  pr->add_option("--duration", probe.duration_s, "end after this many wall seconds (0: on a signal)")
      ->check(CLI::NonNegativeNumber);
  pr->add_option("--rt-priority", probe.rt_priority,
                 "SCHED_FIFO priority of the receiving threads (0: normal; needs root or CAP_SYS_NICE)")
      ->check(CLI::Range(0, 99));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "mavplan_ros: error: " << e.what() << "\n";
    return 2;
  }
  try {
    if (*node) return mavplan::ros1::runSimNode(sim);
    if (*rp) return mavplan::ros1::runReplay(replay);
    if (*bridge) return mavplan::ros1::runDjiBridge(dji);
    if (*pr) return mavplan::ros1::runCommandProbe(probe);
  } catch (const std::exception& e) {
    std::cerr << "mavplan_ros: error: " << e.what() << "\n";
    return 2;
  }
  return 2;
}

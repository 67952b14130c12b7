#include "command_probe.hpp"

#include "../src/realtime.hpp"
#include "../src/ros_node.hpp"

#include <mavplan/json_number.hpp>
#include <mavplan/stats.hpp>

#include <geometry_msgs/TwistStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>
#include <vector>

namespace mavplan::ros1 {

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

nlohmann::json percentilesJson(const std::vector<double>& values) {
  const Percentiles p = percentiles(values);
  return {{"p50", jsonNumber(p.p50)}, {"p99", jsonNumber(p.p99)}, {"max", jsonNumber(p.max)}};
}

}  // namespace

int runCommandProbe(const CommandProbeOptions& o) {
  // As the sim node: roscpp's threads (its poll thread reads the socket) inherit the scheduling
  // of the thread that starts the node.
  const std::string rt_why = useRealTimePriority(o.rt_priority);
  ensureRosNode("mavplan_command_probe", o.master_timeout_s);
  useNormalPriority();
  if (!rt_why.empty()) std::cerr << "mavplan_ros command-probe: normal scheduling: " << rt_why << "\n";

  // Receipt on the monotonic clock (the wall clock of this VM was seen to drift 5 ms/s against
  // it), and the sender's stamp for its own pacing.
  std::mutex mutex;  // guards the two vectors: the spinner's thread appends, main reads at the end
  std::vector<double> receipts_s, stamps_s;
  const auto t0 = std::chrono::steady_clock::now();
  ros::CallbackQueue queue;
  ros::NodeHandle nh;
  nh.setCallbackQueue(&queue);
  ros::Subscriber sub = nh.subscribe<geometry_msgs::TwistStamped>(
      o.topic, 5,
      [&](const geometry_msgs::TwistStamped::ConstPtr& m) {
        const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::lock_guard<std::mutex> lock(mutex);
        receipts_s.push_back(now);
        stamps_s.push_back(m->header.stamp.toSec());
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::AsyncSpinner spinner(1, &queue);
  spinner.start();
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, onSignal);
  while (!g_stop && ros::ok()) {
    if (o.duration_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= o.duration_s)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  spinner.stop();

  nlohmann::json j;
  j["topic"] = o.topic;
  j["real_time_priority"] = rt_why.empty() ? o.rt_priority : 0;
  std::lock_guard<std::mutex> lock(mutex);
  j["commands_received"] = receipts_s.size();
  if (receipts_s.size() > 2) {
    // Deviation of each interval from the period the stream's own mean rate implies, as the sim
    // node reports it (sim_summary.json), on receipts and on the sender's stamps.
    const double rate = static_cast<double>(receipts_s.size() - 1) / (receipts_s.back() - receipts_s.front());
    std::vector<double> received_ms, sent_ms;
    for (std::size_t i = 1; i < receipts_s.size(); ++i) {
      received_ms.push_back(1e3 * std::abs(receipts_s[i] - receipts_s[i - 1] - 1.0 / rate));
      sent_ms.push_back(1e3 * std::abs(stamps_s[i] - stamps_s[i - 1] - 1.0 / rate));
    }
    j["command_rate_hz"] = jsonNumber(rate);
    j["command_interval_deviation_ms"] = percentilesJson(received_ms);
    j["command_stamp_interval_deviation_ms"] = percentilesJson(sent_ms);
  }
  std::cout << j.dump() << "\n";
  if (!o.out.empty()) {
    std::filesystem::create_directories(o.out);
    std::ofstream(o.out + "/command_probe.json") << j.dump(2) << "\n";
    std::ofstream csv(o.out + "/command_probe.csv");
    csv << "receipt_s,stamp_s\n";
    csv.precision(17);
    for (std::size_t i = 0; i < receipts_s.size(); ++i) csv << receipts_s[i] << "," << stamps_s[i] << "\n";
  }
  return 0;
}

}  // namespace mavplan::ros1

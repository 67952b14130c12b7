// Threads: ROS callbacks run on this drone's own AsyncSpinner (two threads, its own callback
// queue: a cloud waiting for its transform never holds odometry up; roscpp runs one callback of
// a subscription at a time). The publisher thread sends a command every 1/command_rate_hz.
// Shared between them, under `mutex`: the odometry history, the executive's latest command and
// the publishing mode; counters are atomics. The base class's transition methods run on the
// executive's thread and wait here for the vehicle (take-off, landing) without holding `mutex`.
#include "ros_drone.hpp"

#include "cloud_codec.hpp"
#include "conversions.hpp"
#include "realtime.hpp"
#include "ros_clock.hpp"
#include "ros_drone_config.hpp"
#include "ros_node.hpp"
#include "viz.hpp"

#include <mavplan/deadline.hpp>
#include <mavplan/errors.hpp>

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

namespace mavplan::ros1 {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kOdometryHistoryS = 2.0;  // the mount mode looks up a cloud's pose here
constexpr double kStaleOdometryS = 0.5;    // take-off and landing hover on older odometry

// What the publisher thread sends.
enum class Mode {
  Silent,   // nothing (disarmed): the vehicle side is not listening
  Hover,    // zero velocity: armed on the ground (PX4 needs the stream before OFFBOARD), emergency
  Climb,    // to target_z at takeoff_speed_mps (take-off without a service)
  Descend,  // at land_speed_mps (landing without a service)
  Follow,   // the executive's latest command; hover once it is older than command_timeout_s
};

Pose mountPose(const RosDroneConfig& c) {
  Pose p;
  p.position = Vec3(c.mount_x_m, c.mount_y_m, c.mount_z_m);
  p.orientation = Eigen::AngleAxisd(c.mount_yaw_deg * kDeg, Vec3::UnitZ()) *
                  Eigen::AngleAxisd(c.mount_pitch_deg * kDeg, Vec3::UnitY()) *
                  Eigen::AngleAxisd(c.mount_roll_deg * kDeg, Vec3::UnitX());
  return p;
}
}  // namespace

struct RosDrone::Impl {
  RosDroneConfig config;
  std::shared_ptr<RosClock> clock;
  RosDrone* self;

  ros::CallbackQueue queue;
  std::unique_ptr<ros::NodeHandle> nh;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Subscriber cloud_sub, odom_sub;
  ros::Publisher command_pub;
  ros::Publisher viz_target, viz_online, viz_projected, viz_map, viz_movers, viz_state;  // viz_prefix
  std::unique_ptr<tf2_ros::Buffer> tf_buffer;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener;

  std::mutex mutex;  // guards everything down to `stop`
  std::condition_variable wake;
  std::deque<Odometry> odometry;  // the last kOdometryHistoryS, oldest first
  std::optional<VelocityCommand> command;
  double command_received_s = -1e300;
  Mode mode = Mode::Silent;
  double target_z = 0.0;
  double ground_z = 0.0;
  bool stop = false;
  std::thread publisher;

  std::map<std::string, std::atomic<std::uint64_t>> counts;  // keys fixed at construction
  std::mutex warn_mutex;
  std::map<std::string, double> last_warned_s;

  Impl(const ParamValues& params, RosDrone* owner) : config(readRosDroneConfig(params)), self(owner) {
    ensureRosNode(config.node_name, config.master_timeout_s);
    if (ros::Time::isSimTime() && !ros::Time::waitForValid(ros::WallDuration(config.master_timeout_s)))
      throw Error("/use_sim_time is set but nothing publishes /clock");
    clock = std::make_shared<RosClock>();
    for (const char* key :
         {"clouds", "clouds_dropped_malformed", "clouds_dropped_no_transform", "points_dropped_non_finite",
          "odometry", "odometry_dropped", "commands_published"})
      counts[key] = 0;
  }

  void count(const std::string& key, std::uint64_t n = 1) { counts.at(key) += n; }

  // At most one line per key every 5 s, with how many were dropped: a stream of bad messages
  // must not drown the terminal.
  void warn(const std::string& key, const std::string& message) {
    const double now = clock->now_s();
    std::lock_guard<std::mutex> lock(warn_mutex);
    auto it = last_warned_s.find(key);
    if (it != last_warned_s.end() && now - it->second < 5.0) return;
    last_warned_s[key] = now;
    std::cerr << "mavplan: warning: RosDrone: " << message << " (" << counts.at(key).load() << " so far)\n";
  }

  std::optional<Odometry> latestOdometry() {
    std::lock_guard<std::mutex> lock(mutex);
    if (odometry.empty()) return std::nullopt;
    return odometry.back();
  }

  // ------------------------------------------------------------ callbacks (spinner threads)
  void onOdometry(const nav_msgs::Odometry::ConstPtr& msg) {
    const OdometryResult r =
        fromOdometryMsg(*msg, config.odom_twist_in_body ? TwistFrame::Body : TwistFrame::World,
                        clock->fromStamp(msg->header.stamp));
    if (!r.odometry) {
      count("odometry_dropped");
      warn("odometry_dropped", "odometry on " + config.odom_topic + " dropped: " + r.error);
      return;
    }
    count("odometry");
    {
      std::lock_guard<std::mutex> lock(mutex);
      odometry.push_back(*r.odometry);
      while (odometry.size() > 1 && odometry.back().stamp_s - odometry.front().stamp_s > kOdometryHistoryS)
        odometry.pop_front();
    }
    wake.notify_all();
    self->publishOdometry(*r.odometry);
  }

  std::optional<Pose> sensorPose(const sensor_msgs::PointCloud2& msg, double stamp_s, std::string& why) {
    if (config.sensor_pose_from_tf) {
      try {
        const geometry_msgs::TransformStamped t = tf_buffer->lookupTransform(
            config.world_frame, msg.header.frame_id, msg.header.stamp, ros::Duration(config.tf_timeout_s));
        const auto& tr = t.transform.translation;
        const auto& q = t.transform.rotation;
        Pose p;
        p.position = Vec3(tr.x, tr.y, tr.z);
        p.orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
        if (!p.position.allFinite() || !(std::abs(p.orientation.norm() - 1.0) < 0.1)) {
          why = "the transform " + config.world_frame + " <- " + msg.header.frame_id + " is not a valid pose";
          return std::nullopt;
        }
        p.orientation.normalize();
        return p;
      } catch (const tf2::TransformException& e) {
        why = e.what();
        return std::nullopt;
      }
    }
    // The odometry pose nearest the cloud's stamp, with the sensor's mount.
    std::lock_guard<std::mutex> lock(mutex);
    const Odometry* best = nullptr;
    for (const Odometry& o : odometry)
      if (!best || std::abs(o.stamp_s - stamp_s) < std::abs(best->stamp_s - stamp_s)) best = &o;
    if (!best || std::abs(best->stamp_s - stamp_s) > 0.5) {
      why = "no odometry within 0.5 s of the cloud's stamp";
      return std::nullopt;
    }
    return composePose(best->pose, mountPose(config));
  }

  void onCloud(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    DecodedCloud d = decodeCloud(*msg);
    if (!d.error.empty()) {
      count("clouds_dropped_malformed");
      warn("clouds_dropped_malformed", "cloud on " + config.cloud_topic + " dropped: " + d.error);
      return;
    }
    if (d.non_finite) count("points_dropped_non_finite", d.non_finite);
    d.cloud.stamp_s = clock->fromStamp(msg->header.stamp);
    std::string why;
    const std::optional<Pose> pose = sensorPose(*msg, d.cloud.stamp_s, why);
    if (!pose) {
      count("clouds_dropped_no_transform");
      warn("clouds_dropped_no_transform", "cloud on " + config.cloud_topic + " dropped: " + why);
      return;
    }
    count("clouds");
    self->publishCloud(d.cloud, *pose);
  }

  // ------------------------------------------------------------ publisher thread
  VelocityCommand commandFor(double now) {
    VelocityCommand c;
    c.stamp_s = now;
    const std::optional<Odometry> odom =
        odometry.empty() ? std::nullopt : std::optional<Odometry>(odometry.back());
    const bool fresh_odometry = odom && now - odom->stamp_s <= kStaleOdometryS;
    switch (mode) {
      case Mode::Climb:
        if (fresh_odometry)
          c.velocity_mps.z() = std::clamp(1.5 * (target_z - odom->pose.position.z()),
                                          -config.takeoff_speed_mps, config.takeoff_speed_mps);
        break;
      case Mode::Descend:
        if (fresh_odometry) c.velocity_mps.z() = -config.land_speed_mps;
        break;
      case Mode::Follow:
        if (command && now - command_received_s <= config.command_timeout_s) {
          c.velocity_mps = command->velocity_mps;
          c.yaw_rate_rps = command->yaw_rate_rps;
        }
        break;
      default:
        break;
    }
    return c;
  }

  void publish(const VelocityCommand& c) {
    switch (config.command_type) {
      case CommandType::TwistStamped: {
        geometry_msgs::TwistStamped m;
        m.header.stamp = ros::Time::now();
        m.header.frame_id = config.world_frame;
        m.twist = toTwist(c);
        command_pub.publish(m);
        break;
      }
      case CommandType::Twist:
        command_pub.publish(toTwist(c));
        break;
      case CommandType::DjiJoy: {
        sensor_msgs::Joy m = toDjiJoy(c);
        m.header.stamp = ros::Time::now();
        m.header.frame_id = config.world_frame;
        command_pub.publish(m);
        break;
      }
    }
    count("commands_published");
  }

  // Paced on the steady clock: a real vehicle needs the stream's rate whatever the ROS clock
  // does. Under /use_sim_time the vehicle is a simulator that consumes commands in simulated
  // time, so the stream is paced on /clock instead (15 Hz of simulated time at any speed).
  void publisherLoop() {
    const std::string why = useRealTimePriority(config.command_thread_priority);
    if (!why.empty())
      std::cerr << "mavplan: warning: RosDrone: the command stream runs at normal priority (" << why
                << "): its timing then depends on the machine's load\n";
    const bool sim_time = ros::Time::isSimTime();
    const double period_s = 1.0 / config.command_rate_hz;
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(period_s));
    auto next = std::chrono::steady_clock::now();
    double next_s = clock->now_s();
    std::unique_lock<std::mutex> lock(mutex);
    while (!stop) {
      if (sim_time) {
        next_s += period_s;
        const double now_s = clock->now_s();
        if (next_s < now_s) next_s = now_s + period_s;  // fell behind (or /clock jumped): no burst
        next = clock->wallTimeAt(next_s);
      } else {
        next += period;
        const auto now = std::chrono::steady_clock::now();
        if (next < now) next = now + period;  // fell behind: no burst
      }
      if (wake.wait_until(lock, next, [&] { return stop; })) return;
      if (mode == Mode::Silent) continue;
      const VelocityCommand c = commandFor(clock->now_s());
      lock.unlock();
      publish(c);
      lock.lock();
    }
  }

  // ------------------------------------------------------------ vehicle side
  // A Trigger service with a deadline: a bridge that never answers is a refusal, not a hang.
  bool callTrigger(const std::string& name) {
    if (name.empty()) return true;
    const double timeout = config.service_timeout_s;
    auto outcome = callWithDeadline<std::pair<bool, std::string>>(
        [name, timeout]() -> std::pair<bool, std::string> {
          if (!ros::service::waitForService(name, ros::Duration(timeout)))
            return {false, "service " + name + " is not offered"};
          std_srvs::Trigger srv;
          if (!ros::service::call(name, srv)) return {false, "service " + name + " failed"};
          return {srv.response.success, srv.response.message};
        },
        timeout + 1.0);
    if (!outcome) {
      std::cerr << "mavplan: error: RosDrone: service " << name << " did not answer within " << timeout
                << " s\n";
      return false;
    }
    if (!outcome->first)
      std::cerr << "mavplan: error: RosDrone: " << name << " refused: " << outcome->second << "\n";
    return outcome->first;
  }

  // Waits until `done(z)` holds for fresh odometry, or the take-off timeout, or stop.
  template <class Done>
  bool waitForAltitude(Done done) {
    std::unique_lock<std::mutex> lock(mutex);
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(config.takeoff_timeout_s);
    return wake.wait_until(lock, until, [&] {
      return stop || (!odometry.empty() && clock->now_s() - odometry.back().stamp_s <= kStaleOdometryS &&
                      done(odometry.back()));
    }) && !stop;
  }

  void setMode(Mode m, double z = 0.0) {
    std::lock_guard<std::mutex> lock(mutex);
    mode = m;
    target_z = z;
  }
};

RosDrone::RosDrone(const ParamValues& params) : impl_(std::make_unique<Impl>(params, this)) {}

RosDrone::~RosDrone() { stop(); }

ClockPtr RosDrone::clock() const { return impl_->clock; }

SensingLimits RosDrone::sensingLimits() const {
  SensingLimits s;
  s.range_m = impl_->config.sensor_range_m;
  s.scan_rate_hz = impl_->config.scan_rate_hz;
  s.response_lag_s = impl_->config.response_lag_s;
  s.max_decel_mps2 = impl_->config.max_decel_mps2;
  return s;
}

DroneCounters RosDrone::counters() const {
  DroneCounters out;
  for (const auto& [key, value] : impl_->counts) out[key] = value.load();
  // Not a count: the ROS time (ns) at which the flight record's t_s reads 0, to line the record
  // up with a bag of the same flight.
  out["clock_origin_ros_ns"] = impl_->clock->toStamp(0.0).toNSec();
  return out;
}

void RosDrone::start() {
  Impl& d = *impl_;
  if (d.nh) return;
  d.nh = std::make_unique<ros::NodeHandle>();
  d.nh->setCallbackQueue(&d.queue);
  if (d.config.sensor_pose_from_tf) {
    d.tf_buffer = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
    d.tf_listener = std::make_unique<tf2_ros::TransformListener>(*d.tf_buffer, *d.nh, true);
  }
  // Small queues: the executive wants the latest cloud and odometry, never a backlog.
  // Odometry without Nagle: small messages whose age the watchdog judges.
  d.odom_sub = d.nh->subscribe<nav_msgs::Odometry>(
      d.config.odom_topic, 5, [&d](const nav_msgs::Odometry::ConstPtr& m) { d.onOdometry(m); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  d.cloud_sub = d.nh->subscribe<sensor_msgs::PointCloud2>(
      d.config.cloud_topic, 2, [&d](const sensor_msgs::PointCloud2::ConstPtr& m) { d.onCloud(m); });
  switch (d.config.command_type) {
    case CommandType::TwistStamped:
      d.command_pub = d.nh->advertise<geometry_msgs::TwistStamped>(d.config.command_topic, 1);
      break;
    case CommandType::Twist:
      d.command_pub = d.nh->advertise<geometry_msgs::Twist>(d.config.command_topic, 1);
      break;
    case CommandType::DjiJoy:
      d.command_pub = d.nh->advertise<sensor_msgs::Joy>(d.config.command_topic, 1);
      break;
  }
  if (!d.config.viz_prefix.empty()) {
    const std::string& v = d.config.viz_prefix;
    d.viz_target = d.nh->advertise<nav_msgs::Path>(v + "/target", 1, true);  // latched: sent once
    d.viz_online = d.nh->advertise<nav_msgs::Path>(v + "/online", 1);
    d.viz_projected = d.nh->advertise<nav_msgs::Path>(v + "/projected", 5, true);
    d.viz_map = d.nh->advertise<visualization_msgs::MarkerArray>(v + "/map", 1);
    d.viz_movers = d.nh->advertise<visualization_msgs::MarkerArray>(v + "/movers", 1);
    d.viz_state = d.nh->advertise<std_msgs::String>(v + "/state", 1, true);
  }
  d.spinner = std::make_unique<ros::AsyncSpinner>(2, &d.queue);
  d.spinner->start();
  d.publisher = std::thread([&d] { d.publisherLoop(); });
}

double RosDrone::viewRateHz() const {
  return impl_->config.viz_prefix.empty() ? 0.0 : impl_->config.viz_rate_hz;
}

// On the executive's estimator thread, between start() and stop() (the executive joins its
// threads before it stops the drone); publish() only queues the messages for roscpp's threads.
void RosDrone::show(const FlightView& view) {
  Impl& d = *impl_;
  if (d.config.viz_prefix.empty() || !d.nh) return;
  const ros::Time stamp = d.clock->toStamp(view.t_s);
  const std::string& frame = d.config.world_frame;
  if (!view.target.empty()) d.viz_target.publish(toPathMsg(view.target, frame, stamp));
  d.viz_online.publish(toPathMsg(view.online, frame, stamp));
  if (view.projected) d.viz_projected.publish(toPathMsg(*view.projected, frame, stamp));
  d.viz_map.publish(mapMarkers(view, frame, stamp));
  d.viz_movers.publish(moverMarkers(view, frame, stamp));
  std_msgs::String state;
  state.data = view.state;
  d.viz_state.publish(state);
}

void RosDrone::stop() {
  Impl& d = *impl_;
  {
    std::lock_guard<std::mutex> lock(d.mutex);
    d.stop = true;
  }
  d.wake.notify_all();
  if (d.publisher.joinable()) d.publisher.join();
  if (d.spinner) d.spinner->stop();
  d.cloud_sub.shutdown();
  d.odom_sub.shutdown();
  d.command_pub.shutdown();
  for (ros::Publisher* p :
       {&d.viz_target, &d.viz_online, &d.viz_projected, &d.viz_map, &d.viz_movers, &d.viz_state})
    p->shutdown();
  d.tf_listener.reset();
  d.spinner.reset();
  d.nh.reset();
}

bool RosDrone::onArm() {
  Impl& d = *impl_;
  const std::optional<Odometry> odom = d.latestOdometry();
  if (!odom) {
    std::cerr << "mavplan: error: RosDrone: no odometry on " << d.config.odom_topic << ": not arming\n";
    return false;
  }
  if (!d.callTrigger(d.config.arm_service)) return false;
  d.ground_z = odom->pose.position.z();
  d.setMode(Mode::Hover);  // the setpoint stream starts before any mode switch (PX4 OFFBOARD)
  return true;
}

bool RosDrone::onDisarm() {
  impl_->setMode(Mode::Silent);
  return true;
}

bool RosDrone::onTakeOff(double altitude_m) {
  Impl& d = *impl_;
  if (!d.callTrigger(d.config.takeoff_service)) return false;
  // Whatever height the vehicle's own take-off reached, climb (or sink) to the one asked for.
  d.setMode(Mode::Climb, altitude_m);
  const double tol = d.config.altitude_tolerance_m;
  const bool reached =
      d.waitForAltitude([&](const Odometry& o) { return std::abs(o.pose.position.z() - altitude_m) <= tol; });
  d.setMode(reached ? Mode::Follow : Mode::Hover);
  if (!reached)
    std::cerr << "mavplan: error: RosDrone: take-off to " << altitude_m << " m not reached within "
              << d.config.takeoff_timeout_s << " s\n";
  return reached;
}

bool RosDrone::onLand() {
  Impl& d = *impl_;
  const double tol = d.config.altitude_tolerance_m;
  if (!d.config.land_service.empty()) {
    d.setMode(Mode::Silent);  // the vehicle lands itself
    if (!d.callTrigger(d.config.land_service)) {
      d.setMode(Mode::Hover);
      return false;
    }
  } else {
    d.setMode(Mode::Descend);
  }
  const bool landed =
      d.waitForAltitude([&](const Odometry& o) { return o.pose.position.z() <= d.ground_z + tol; });
  d.setMode(Mode::Hover);
  return landed;
}

void RosDrone::onEmergencyStop() {
  Impl& d = *impl_;
  d.setMode(Mode::Hover);
  d.callTrigger(d.config.emergency_service);
}

bool RosDrone::onSendVelocity(const VelocityCommand& command) {
  Impl& d = *impl_;
  if (!command.velocity_mps.allFinite() || !std::isfinite(command.yaw_rate_rps)) return false;
  std::lock_guard<std::mutex> lock(d.mutex);
  d.command = command;
  d.command_received_s = d.clock->now_s();
  return true;
}

}  // namespace mavplan::ros1

#pragma once
// Test doubles for the executive: a kinematic drone on a scaled clock (its own thread streams
// odometry and one-point clouds (the ground below)) and a map whose snapshot is a fixed FclWorld.
#include <mavplan/drone.hpp>
#include <mavplan/map.hpp>
#include <mavplan/world.hpp>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace mavplan::testing {

class FakeDrone : public DroneInterface {
 public:
  explicit FakeDrone(double real_time_factor, Vec3 start = Vec3::Zero(),
                     std::shared_ptr<const FclWorld> truth = nullptr)
      : clock_(std::make_shared<ScaledClock>(real_time_factor)), position_(start), truth_(std::move(truth)) {}
  ~FakeDrone() override { stop(); }

  ClockPtr clock() const override { return clock_; }
  // Odometry stops after this clock time (the vehicle keeps flying its last command).
  std::atomic<double> odometry_until_s{1e300};

  void start() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (thread_.joinable()) return;
    running_ = true;
    thread_ = std::thread([this] { loop(); });
  }
  void stop() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_ = false;
      cv_.notify_all();
    }
    if (thread_.joinable()) thread_.join();
  }

  Vec3 position() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return position_;
  }
  std::size_t collisions() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return collisions_;
  }
  std::vector<VelocityCommand> received() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

 protected:
  bool onArm() override { return true; }
  bool onDisarm() override { return true; }
  bool onTakeOff(double altitude_m) override {
    std::lock_guard<std::mutex> lock(mutex_);
    position_.z() = altitude_m;
    return true;
  }
  bool onLand() override { return true; }
  void onEmergencyStop() override {
    std::lock_guard<std::mutex> lock(mutex_);
    velocity_.setZero();
  }
  bool onSendVelocity(const VelocityCommand& command) override {
    std::lock_guard<std::mutex> lock(mutex_);
    velocity_ = command.velocity_mps;
    yaw_rate_ = command.yaw_rate_rps;
    received_.push_back(command);
    return true;
  }

 private:
  void loop() {
    const double dt = 0.02;
    double t = clock_->now_s();
    double next_cloud = t;
    std::unique_lock<std::mutex> lock(mutex_);
    while (running_) {
      if (clock_->waitUntil(cv_, lock, t + dt, [&] { return !running_; })) break;
      t += dt;
      position_ += velocity_ * dt;
      yaw_ += yaw_rate_ * dt;
      const bool inside = truth_ && !truth_->isFree(position_, RobotBody::sphere(0.3));
      if (inside && !inside_) ++collisions_;
      inside_ = inside;
      Odometry o;
      o.stamp_s = t;
      o.pose.position = position_;
      o.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_, Vec3::UnitZ()));
      o.velocity_mps = velocity_;
      const bool cloud = t >= next_cloud;
      if (cloud) next_cloud += 0.1;
      lock.unlock();  // callbacks run without the backend's lock
      if (t < odometry_until_s) publishOdometry(o);
      // One return from the ground below: the executive refuses scans without a finite point.
      if (cloud) publishCloud(PointCloud{t, {Eigen::Vector3f(0.0f, 0.0f, -2.0f)}}, o.pose);
      lock.lock();
    }
  }

  std::shared_ptr<ScaledClock> clock_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::thread thread_;
  bool running_ = false;
  Vec3 position_;
  Vec3 velocity_ = Vec3::Zero();
  double yaw_ = 0.0, yaw_rate_ = 0.0;
  std::shared_ptr<const FclWorld> truth_;
  bool inside_ = false;
  std::size_t collisions_ = 0;
  std::vector<VelocityCommand> received_;
};

// The map knows the world from the start; inserts are only counted.
class FakeMap : public ObstacleMap {
 public:
  explicit FakeMap(std::shared_ptr<const FclWorld> world) : world_(std::move(world)) {}
  void insert(const PointCloud&, const Pose&) override { ++inserts; }
  ObstacleQueryPtr snapshot() const override { return world_; }
  std::atomic<std::size_t> inserts{0};

 private:
  std::shared_ptr<const FclWorld> world_;
};

}  // namespace mavplan::testing

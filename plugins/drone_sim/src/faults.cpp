#include "faults.hpp"

#include <cmath>

namespace mavplan::sim {

bool FaultConfig::any() const {
  return odometry_dropout_at_s >= 0 || odometry_delay_at_s >= 0 || odometry_jump_at_s >= 0 ||
         cloud_dropout_at_s >= 0 || cloud_delay_at_s >= 0 || cloud_empty_at_s >= 0 ||
         command_loss_at_s >= 0 || lidar_fails_at_s >= 0 || cloud_spurious_points > 0 ||
         cloud_nan_fraction > 0;
}

bool FaultInjector::inWindow(double at_s, double length_s, double t_s) const {
  if (at_s < 0 || airborne_s_ < 0) return false;
  const double since = t_s - airborne_s_;
  return since >= at_s && (length_s <= 0 || since < at_s + length_s);
}

void FaultInjector::odometry(const Odometry& o, double t_s) {
  if (inWindow(c_.odometry_dropout_at_s, c_.odometry_dropout_s, t_s)) return;
  Odometry out = o;
  if (inWindow(c_.odometry_jump_at_s, 0, t_s)) out.pose.position.y() += c_.odometry_jump_m;
  const double delay = inWindow(c_.odometry_delay_at_s, 0, t_s) ? c_.odometry_delay_s : 0.0;
  odometry_.emplace_back(t_s + delay, out);
}

void FaultInjector::cloud(PointCloud scan, const Pose& sensor, double t_s) {
  if (inWindow(c_.cloud_dropout_at_s, c_.cloud_dropout_s, t_s) || inWindow(c_.lidar_fails_at_s, 0, t_s))
    return;
  if (inWindow(c_.cloud_empty_at_s, c_.cloud_empty_s, t_s)) scan.points.clear();
  // The localisation jumped: the sensor pose sent with each scan comes from it too (as a real
  // vehicle's tf does), so the map is built in the jumped frame.
  Pose pose = sensor;
  if (inWindow(c_.odometry_jump_at_s, 0, t_s)) pose.position.y() += c_.odometry_jump_m;
  if (c_.cloud_nan_fraction > 0) {
    std::bernoulli_distribution nan(c_.cloud_nan_fraction);
    for (Eigen::Vector3f& p : scan.points)
      if (nan(rng_)) p = Eigen::Vector3f::Constant(std::nanf(""));
  }
  // Spurious returns: single points anywhere within 10 m of the sensor (dust, rain, reflections).
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  for (int i = 0; i < c_.cloud_spurious_points; ++i) scan.points.emplace_back(u(rng_), u(rng_), u(rng_));
  const double delay = inWindow(c_.cloud_delay_at_s, 0, t_s) ? c_.cloud_delay_s : 0.0;
  clouds_.emplace_back(t_s + delay, std::make_pair(std::move(scan), pose));
}

std::vector<Odometry> FaultInjector::dueOdometry(double t_s) {
  std::vector<Odometry> out;
  while (!odometry_.empty() && odometry_.front().first <= t_s) {
    out.push_back(odometry_.front().second);
    odometry_.pop_front();
  }
  return out;
}

std::vector<std::pair<PointCloud, Pose>> FaultInjector::dueClouds(double t_s) {
  std::vector<std::pair<PointCloud, Pose>> out;
  while (!clouds_.empty() && clouds_.front().first <= t_s) {
    out.push_back(std::move(clouds_.front().second));
    clouds_.pop_front();
  }
  return out;
}

}  // namespace mavplan::sim

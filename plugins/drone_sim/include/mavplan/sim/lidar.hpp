#pragma once
// A spinning multi-ring lidar (default: Velodyne VLP-16 geometry) ray cast against a World with
// Intel Embree. Not thread-safe: one thread (the simulator's) owns a Lidar.
#include <mavplan/map.hpp>
#include <mavplan/sim/world.hpp>

#include <cstdint>
#include <memory>
#include <vector>

namespace mavplan::sim {

struct LidarConfig {
  int rings = 16;
  double min_elevation_deg = -15.0;  // ring 0
  double max_elevation_deg = 15.0;   // ring rings-1; rings are evenly spaced in between
  double azimuth_resolution_deg = 0.2;
  double min_range_m = 0.3;  // returns closer than this are dropped (the sensor's blind zone)
  double max_range_m = 30.0;
  double range_noise_m = 0.0;  // standard deviation of Gaussian noise added along each ray
};

class Lidar {
 public:
  // Builds the static scene once (ground, static obstacles) plus one instance per moving
  // obstacle. Throws std::runtime_error if Embree fails, std::invalid_argument on a bad config.
  Lidar(const World& world, const LidarConfig& config, std::uint64_t noise_seed);
  ~Lidar();
  Lidar(const Lidar&) = delete;
  Lidar& operator=(const Lidar&) = delete;

  // Moves every moving obstacle to where it is at `t_s` (one top-level rebuild).
  void setTime(double t_s);

  // One full revolution from `sensor_pose` (world frame). Points are in the SENSOR frame
  // (x forward, z up), ordered by azimuth then ring; rays without a return are omitted.
  PointCloud scan(const Pose& sensor_pose, double stamp_s);

  std::size_t raysPerScan() const;
  int azimuthCount() const;
  double ringElevationDeg(int ring) const;
  const LidarConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mavplan::sim

#pragma once
// The speed no config can exceed: the vehicle must be able to stop inside space it has seen
// free recently (docs/reliability.md states and derives the formula).
#include <mavplan/drone.hpp>
#include <mavplan/executive/executive.hpp>

#include <string>
#include <vector>

namespace mavplan::executive {

struct SpeedCap {
  double cap_mps = 0.0;     // the largest safe commanded speed
  double seen_m = 0.0;      // R: how far ahead obstacles are known (sensor, crop, avoid zone)
  double room_m = 0.0;      // R minus the body and its safety margin
  double blind_s = 0.0;     // t_b: longest time without a new cloud before the watchdog hovers
  double reaction_s = 0.0;  // t_r: cloud -> map -> estimator -> command -> vehicle responding
  double decel_mps2 = 0.0;  // a: braking deceleration (controller and vehicle, the smaller)
  std::string why;          // the numbers in words, for warnings and errors
};

// v such that v (t_b + t_r) + v^2 / (2 a) = room, from the config, what the drone reports and
// the perception crop radius (infinity without a pipeline). Throws ConfigError when no speed is
// safe: no room at all, scans slower than the watchdog allows, or a cap below 0.1 m/s.
SpeedCap safeSpeedCap(const ExecutiveConfig& config, const SensingLimits& limits, double crop_radius_m);

// Lowers every speed of `config` above cap.cap_mps to it; returns one warning per lowered key.
std::vector<std::string> applySpeedCap(ExecutiveConfig& config, const SpeedCap& cap);

}  // namespace mavplan::executive

#include <mavplan/errors.hpp>
#include <mavplan/executive/speed_cap.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mavplan::executive {

namespace {
std::string num(double v, int digits = 2) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
double known(double v, double otherwise) { return std::isfinite(v) ? v : otherwise; }

// Solves v t + v^2 / (2 a) = room for v >= 0.
double stoppingSpeed(double room_m, double latency_s, double decel_mps2) {
  if (!(room_m > 0.0)) return 0.0;
  return decel_mps2 * (-latency_s + std::sqrt(latency_s * latency_s + 2.0 * room_m / decel_mps2));
}
}  // namespace

SpeedCap safeSpeedCap(const ExecutiveConfig& config, const SensingLimits& limits, double crop_radius_m) {
  SpeedCap c;
  const double sensor_m = known(limits.range_m, std::numeric_limits<double>::infinity());
  c.seen_m = std::min({sensor_m, crop_radius_m, config.estimator.obs_avoid_distance_m});
  const double margin_m = config.estimator.body.radius_m + config.estimator.safety_margin_m;
  c.room_m = c.seen_m - margin_m;
  // Clouds may stop for up to the watchdog's timeout before the vehicle hovers: that long it
  // flies on what it saw last. Scans slower than that timeout would hover the vehicle forever.
  const double scan_period_s = known(1.0 / limits.scan_rate_hz, 0.0);
  if (scan_period_s > config.cloud_timeout_s)
    throw ConfigError("the sensor scans every " + num(scan_period_s) + " s but timeouts.clouds_s is " +
                      num(config.cloud_timeout_s) +
                      " s: the vehicle would be blind between scans (raise clouds_s to at least the scan "
                      "period; the speed cap then follows from it)");
  c.blind_s = config.cloud_timeout_s;
  c.reaction_s = config.sensing_latency_s + 1.0 / config.estimator_rate_hz +
                 1.0 / config.controller.command_rate_hz + known(limits.response_lag_s, 0.0);
  c.decel_mps2 = std::min(config.controller.max_accel_mps2, known(limits.max_decel_mps2, 1e300));
  c.cap_mps = stoppingSpeed(c.room_m, c.blind_s + c.reaction_s, c.decel_mps2);
  if (config.keep_flying_while_replanning)  // it flies on toward a conflict until this close
    c.cap_mps =
        std::min(c.cap_mps, stoppingSpeed(config.keep_flying_min_distance_m, c.reaction_s, c.decel_mps2));
  c.why = "sees " + num(c.seen_m) + " m (min of sensor range " + num(sensor_m) + ", perception crop " +
          num(crop_radius_m) + ", avoid zone " + num(config.estimator.obs_avoid_distance_m) + "), needs " +
          num(margin_m) + " m for body and margin, may fly blind " + num(c.blind_s) + " s + react " +
          num(c.reaction_s) + " s, brakes at " + num(c.decel_mps2) + " m/s²";
  if (!(c.room_m > 0.0)) throw ConfigError("no speed is safe: the vehicle " + c.why);
  constexpr double kSlowest = 0.1;  // slower than this a mission is not worth flying
  if (c.cap_mps < kSlowest)
    throw ConfigError("the mission cannot be flown safely: the safe speed is " + num(c.cap_mps, 3) +
                      " m/s (below " + num(kSlowest, 1) + "): the vehicle " + c.why);
  return c;
}

std::vector<std::string> applySpeedCap(ExecutiveConfig& config, const SpeedCap& cap) {
  std::vector<std::string> warnings;
  auto lower = [&](double& v, const char* key) {
    if (v <= cap.cap_mps) return;
    warnings.push_back(std::string(key) + " " + num(v) + " m/s lowered to the safe speed " +
                       num(cap.cap_mps) + " m/s: the vehicle " + cap.why + " (docs/reliability.md)");
    v = cap.cap_mps;
  };
  lower(config.controller.max_speed_mps, "controller.max_speed_mps");
  lower(config.escape_speed_mps, "executive.escape_speed_mps");
  if (config.motion.enabled) {
    lower(config.motion.evade_speed_mps, "motion.evade_speed_mps");
    lower(config.motion.planning_speed_mps, "motion.planning_speed_mps");
  }
  return warnings;
}

}  // namespace mavplan::executive

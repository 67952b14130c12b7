#include <mavplan/clock.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mavplan {

ScaledClock::ScaledClock(double real_time_factor, double start_s)
    : factor_(real_time_factor), start_s_(start_s), origin_(std::chrono::steady_clock::now()) {
  if (!(std::isfinite(real_time_factor) && real_time_factor > 0.0))
    throw std::invalid_argument("clock: real-time factor must be a positive number, got " +
                                std::to_string(real_time_factor));
}

double ScaledClock::now_s() const {
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - origin_;
  return start_s_ + factor_ * wall.count();
}

Clock::WallTime ScaledClock::wallTimeAt(double t_s) const {
  const double wall_s = (t_s - start_s_) / factor_;
  // Clamp so absurd times (a wait "forever") cannot overflow the duration type.
  const double clamped = std::min(std::max(wall_s, -1e9), 1e9);
  return origin_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(clamped));
}

}  // namespace mavplan

#pragma once
// The profile search's limits the space-time tests share (test_speed_profile.cpp,
// test_retreat.cpp): forest_moving's controller (1.5 m/s, half of its 2 m/s² for the profile).
#include <mavplan/executive/speed_profile.hpp>

inline mavplan::executive::SpeedProfileLimits testProfileLimits() {
  mavplan::executive::SpeedProfileLimits l;
  l.max_speed_mps = 1.5;
  l.max_accel_mps2 = 1.0;
  l.step_s = 0.2;
  l.margin_m = 0.6;
  l.max_time_s = 10.0;
  return l;
}

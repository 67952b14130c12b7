#pragma once
// OctoMap-style clamped log-odds occupancy: the four parameters the OctoMap and ring-buffer
// maps share, declared, read and checked once.
#include <mavplan/params.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace mavplan::maps {

struct OccupancyParams {
  double prob_hit = 0.7, prob_miss = 0.4, clamp_min = 0.12, clamp_max = 0.97;
};

inline std::vector<ParamSpec> occupancyParamSpecs() {
  return {
      {"prob_hit",
       ParamType::Double,
       "0.7",
       "",
       "occupancy probability of a hit (log-odds update)",
       0.5,
       1.0,
       {}},
      {"prob_miss",
       ParamType::Double,
       "0.4",
       "",
       "occupancy probability of a ray passing through",
       0.0,
       0.5,
       {}},
      {"clamp_min", ParamType::Double, "0.12", "", "lower occupancy clamp", 0.0, 0.5, {}},
      {"clamp_max", ParamType::Double, "0.97", "", "upper occupancy clamp", 0.5, 1.0, {}},
  };
}

// Throws std::invalid_argument naming `map_type` unless prob_hit > 0.5 > prob_miss and
// clamp_min < 0.5 < clamp_max (the specs' ranges are closed; these bounds are open).
inline OccupancyParams readOccupancyParams(const ParamValues& v, const std::string& map_type) {
  OccupancyParams p;
  p.prob_hit = v.getDouble("prob_hit");
  p.prob_miss = v.getDouble("prob_miss");
  p.clamp_min = v.getDouble("clamp_min");
  p.clamp_max = v.getDouble("clamp_max");
  if (p.prob_hit <= 0.5 || p.prob_miss >= 0.5 || p.clamp_min >= 0.5 || p.clamp_max <= 0.5)
    throw std::invalid_argument(map_type +
                                ": need prob_hit > 0.5, prob_miss < 0.5, clamp_min < 0.5 < clamp_max");
  return p;
}

}  // namespace mavplan::maps

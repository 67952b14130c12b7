#pragma once
// JSON has no NaN or infinity: the outputs write such a number as null and read null back as
// NaN. (For the .cpp files that write JSON with nlohmann; not part of the public API.)
#include <nlohmann/json.hpp>

#include <cmath>

namespace mavplan {

inline nlohmann::json jsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
inline double numberFromJson(const nlohmann::json& j) { return j.is_null() ? std::nan("") : j.get<double>(); }

}  // namespace mavplan

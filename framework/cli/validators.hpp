#pragma once
// Option checks with messages a user can act on (CLI11's own print their range as
// "0.000000 to 1797693134862315708145274237317043567981..." and reject 0 as "not in range 0").
#include <CLI/CLI.hpp>

#include <cmath>
#include <string>

namespace mavplan::cli {

// A finite number > 0.
inline const CLI::Validator kPositive(
    [](std::string& value) {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0.0))
        return "must be a finite number > 0, got '" + value + "'";
      return std::string();
    },
    "> 0", "positive");

// A finite number >= 0.
inline const CLI::Validator kNonNegative(
    [](std::string& value) {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !std::isfinite(v) || !(v >= 0.0))
        return "must be a finite number >= 0, got '" + value + "'";
      return std::string();
    },
    ">= 0", "non-negative");

// A whole number >= 0 (CLI11 would wrap "-1" to 2^64 - 1 for an unsigned option).
inline const CLI::Validator kUnsigned(
    [](std::string& value) {
      return value.find_first_not_of("0123456789") == std::string::npos && !value.empty() &&
                     value.size() <= 19
                 ? std::string()
                 : "must be a whole number from 0 to 9999999999999999999, got '" + value + "'";
    },
    "", "unsigned");

}  // namespace mavplan::cli

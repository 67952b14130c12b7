#pragma once
// Declared plugin parameters (for samplers, maps and drones; planners use OMPL's ParamSet) and
// the validated values handed to a plugin factory.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace mavplan {

enum class ParamType { Double, Int, Bool, String };
const char* toString(ParamType type);

// One parameter as a plugin declares it. The framework validates configured values against it
// (type, inclusive range, choices) before the plugin sees them, and fills in defaults.
struct ParamSpec {
  std::string name;  // with its unit as suffix where it has one: radius_m, rate_hz
  ParamType type = ParamType::Double;
  std::string default_value;  // as text, parsed with the same rules as configured values
  std::string unit;           // "m", "s", "" for none; for documentation
  std::string description;
  std::optional<double> min;         // numeric types: inclusive lower bound
  std::optional<double> max;         // numeric types: inclusive upper bound
  std::vector<std::string> choices;  // String: accepted values; empty means any
};

using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

// Validated values, every declared parameter present (configured or default).
class ParamValues {
 public:
  void set(const std::string& name, ParamValue value) { values_[name] = std::move(value); }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  double getDouble(const std::string& name) const;  // accepts Int values too
  std::int64_t getInt(const std::string& name) const;
  bool getBool(const std::string& name) const;
  const std::string& getString(const std::string& name) const;
  const std::map<std::string, ParamValue>& all() const { return values_; }

 private:
  const ParamValue& at(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
};

// Parses `text` as a value of `spec` and checks range and choices. Returns the error (without
// location) on failure, so callers can prefix the file, line and key.
std::variant<ParamValue, std::string> parseParamValue(const ParamSpec& spec, const std::string& text);

// Defaults of every spec; throws std::logic_error if a plugin's own default is invalid.
ParamValues defaultParamValues(const std::vector<ParamSpec>& specs);

std::string toString(const ParamValue& value);

}  // namespace mavplan

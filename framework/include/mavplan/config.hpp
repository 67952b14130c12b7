#pragma once
// Strict YAML reading. Every value is read through a ConfigNode that knows its file, line,
// column and key path, so any error names exactly where it is and what is accepted:
//   config/planners.yaml:7:26: planners.rrtstar.params.rang: unknown key; accepted: range, goal_bias, ...
// Unknown keys are errors, never ignored (MoveIt's silent typos are what we avoid).
#include <mavplan/errors.hpp>
#include <mavplan/geometry.hpp>
#include <mavplan/params.hpp>

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mavplan {

class ConfigNode {
 public:
  // Reads and parses a file. ConfigError if it is missing, unreadable or not valid YAML.
  static ConfigNode loadFile(const std::string& path);
  // Parses text (for tests and inline configs); `name` stands in for the file name in errors.
  static ConfigNode parse(const std::string& text, const std::string& name = "<string>");

  ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string key_path);

  const std::string& file() const { return *file_; }
  const std::string& keyPath() const { return key_path_; }
  // "file:line:col: key.path" (line and column 1-based).
  std::string where() const;
  [[noreturn]] void fail(const std::string& message) const;

  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  bool isScalar() const { return node_.IsScalar(); }
  bool isNull() const { return !node_.IsDefined() || node_.IsNull(); }

  // Map access. `has` is true for a present, non-null key.
  bool has(const std::string& key) const;
  ConfigNode required(const std::string& key) const;  // error if missing
  std::optional<ConfigNode> optional(const std::string& key) const;
  // Error for any key not in `accepted`, listing the accepted ones. Requires a map.
  void allowOnly(std::initializer_list<const char*> accepted) const;
  void allowOnly(const std::vector<std::string>& accepted) const;
  std::vector<std::pair<std::string, ConfigNode>> items() const;  // map entries in file order

  // Sequence access.
  std::vector<ConfigNode> elements() const;

  // Scalars with type and range checks (bounds inclusive).
  std::string asString() const;
  std::string asChoice(const std::vector<std::string>& choices) const;
  double asDouble(double min = -kInf, double max = kInf) const;
  long long asInt(long long min = kIntMin, long long max = kIntMax) const;
  bool asBool() const;
  std::vector<double> asDoubles(std::size_t count) const;  // a sequence of exactly `count` numbers
  Vec3 asVec3() const;
  // A number (or each of three) that must be > 0: sizes, radii, resolutions.
  double asPositive() const;
  Vec3 asPositiveVec3() const;
  std::vector<Vec3> asVec3List() const;
  // The raw scalar text, as written (for values passed on to OMPL's string parameters).
  std::string scalarText() const;

  // Convenience: optional key with default.
  double getDouble(const std::string& key, double fallback, double min = -kInf, double max = kInf) const;
  long long getInt(const std::string& key, long long fallback, long long min = kIntMin,
                   long long max = kIntMax) const;
  bool getBool(const std::string& key, bool fallback) const;
  std::string getString(const std::string& key, const std::string& fallback) const;

  // A path written in this file, made absolute relative to the file's directory.
  std::string resolvePath(const std::string& path) const;

  const YAML::Node& yaml() const { return node_; }

  static constexpr double kInf = 1e300;
  static constexpr long long kIntMin = -(1LL << 62);
  static constexpr long long kIntMax = (1LL << 62);

 private:
  std::string childPath(const std::string& key) const;
  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string key_path_;
};

// A plugin's `params:` map checked against its declared specs: unknown names list the valid
// ones, values are type- and range-checked, undeclared ones get their defaults. Errors carry
// file:line:col. `params` may be absent (all defaults).
ParamValues readPluginParams(const std::optional<ConfigNode>& params, const std::vector<ParamSpec>& specs);

}  // namespace mavplan

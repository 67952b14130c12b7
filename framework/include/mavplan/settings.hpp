#pragma once
// Framework settings declared once. A config struct's settings are one table of rows, each the
// YAML key, the member that holds it, its unit, the accepted range and a one-line meaning; the
// default is the member's initial value in the struct (or, where that is a placeholder, the
// documented text). From the same table:
//   readSettings()     reads a YAML block: unknown keys, types and ranges named with file:line;
//   checkSettings()    validates a struct built in code (std::invalid_argument naming the key);
//   settingsRows()     writes the block's parameter table for the docs (a test keeps
//                      config/missions/README.md in step with it).
// Plugins declare theirs as ParamSpec lists (params.hpp); these are the framework's own structs.
#include <mavplan/config.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace mavplan {

template <class C>
struct Setting {
  using Member = std::variant<double C::*, int C::*, bool C::*, std::string C::*>;
  std::string key;
  Member member;
  std::string unit;
  double min = -ConfigNode::kInf;  // numbers: the accepted closed range
  double max = ConfigNode::kInf;
  std::string meaning;
  // The documented default when the member's initial value stands for something else (NaN for
  // "the first waypoint's z", a speed that follows the controller's). Such a member may also
  // be left NaN in code.
  std::string default_text = {};
};

template <class C>
using SettingTable = std::vector<Setting<C>>;

namespace detail {
inline std::string numberText(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}
}  // namespace detail

template <class C>
std::vector<std::string> settingKeys(const SettingTable<C>& table) {
  std::vector<std::string> keys;
  for (const Setting<C>& s : table) keys.push_back(s.key);
  return keys;
}

// Reads the keys of `table` present in `node` into `config`; absent keys keep config's values.
// Unknown keys are an error unless listed in `also_allowed` (keys another table of the same
// block reads).
template <class C>
void readSettings(const ConfigNode& node, const SettingTable<C>& table, C& config,
                  const std::vector<std::string>& also_allowed = {}) {
  std::vector<std::string> accepted = settingKeys(table);
  accepted.insert(accepted.end(), also_allowed.begin(), also_allowed.end());
  node.allowOnly(accepted);
  for (const Setting<C>& s : table) {
    if (!node.has(s.key)) continue;
    const ConfigNode value = node.required(s.key);
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(config.*member)>;
          if constexpr (std::is_same_v<T, double>)
            config.*member = value.asDouble(s.min, s.max);
          else if constexpr (std::is_same_v<T, int>)
            config.*member = static_cast<int>(value.asInt(static_cast<long long>(std::ceil(s.min)),
                                                          static_cast<long long>(std::floor(s.max))));
          else if constexpr (std::is_same_v<T, bool>)
            config.*member = value.asBool();
          else
            config.*member = value.asString();
        },
        s.member);
  }
}

// Every number of `config` inside its row's range (NaN allowed where the row documents a
// placeholder default). Throws std::invalid_argument "block: key must be in [min, max], got v".
template <class C>
void checkSettings(const SettingTable<C>& table, const C& config, const std::string& block) {
  for (const Setting<C>& s : table) {
    double v = 0.0;
    bool number = true;
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(config.*member)>;
          if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>)
            v = static_cast<double>(config.*member);
          else
            number = false;
        },
        s.member);
    if (!number || (std::isnan(v) && !s.default_text.empty())) continue;
    if (!(v >= s.min && v <= s.max))
      throw std::invalid_argument(block + ": " + s.key + " must be in [" + detail::numberText(s.min) + ", " +
                                  detail::numberText(s.max) + "], got " + detail::numberText(v));
  }
}

constexpr const char* kSettingsTableHeader =
    "| name | unit | default | meaning |\n| --- | --- | --- | --- |\n";

// The table's rows as markdown ("| `key` | unit | default | meaning |"), defaults from `defaults`.
template <class C>
std::string settingsRows(const SettingTable<C>& table, const C& defaults = C{}) {
  std::ostringstream out;
  for (const Setting<C>& s : table) {
    std::string value = s.default_text;
    if (value.empty())
      std::visit(
          [&](auto member) {
            using T = std::decay_t<decltype(defaults.*member)>;
            if constexpr (std::is_same_v<T, bool>)
              value = defaults.*member ? "true" : "false";
            else if constexpr (std::is_same_v<T, std::string>)
              value = (defaults.*member).empty() ? std::string("`\"\"`") : "`" + defaults.*member + "`";
            else
              value = detail::numberText(static_cast<double>(defaults.*member));
          },
          s.member);
    out << "| `" << s.key << "` | " << s.unit << " | " << value << " | " << s.meaning << " |\n";
  }
  return out.str();
}

}  // namespace mavplan

#include "kind.hpp"

#include "common/common.hpp"

#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>

#include <nlohmann/json.hpp>

#include <functional>
#include <utility>

namespace mavplan::bench {

namespace {

// The kind -> factory map, in the order errors list the kinds. A new kind is one line here.
const std::vector<std::pair<std::string, std::function<const BenchKind&()>>>& factories() {
  static const std::vector<std::pair<std::string, std::function<const BenchKind&()>>> kinds{
      {"planning", planningKind}, {"mapping", mappingKind}, {"mission", missionKind}};
  return kinds;
}

}  // namespace

std::vector<std::string> benchKinds() {
  std::vector<std::string> names;
  for (const auto& [name, make] : factories()) names.push_back(name);
  return names;
}

const BenchKind& findBenchKind(const std::string& kind) {
  for (const auto& [name, make] : factories())
    if (name == kind) return make();
  throw ConfigError("unknown bench kind '" + kind + "'; kinds: " + joinList(benchKinds()));
}

std::string benchFileKind(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  if (!root.isMap()) root.fail("a bench file is a map (name, kind, planners, worlds, ...)");
  if (auto kind = root.optional("kind")) return kind->asChoice(benchKinds());
  return "planning";
}

std::string manifestKind(const std::string& dir) {
  const std::string path = dir + "/manifest.json";
  try {
    return nlohmann::json::parse(readText(path)).value("kind", std::string("planning"));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path + ": not a bench manifest: " + e.what());
  }
}

}  // namespace mavplan::bench

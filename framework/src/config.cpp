#include <mavplan/config.hpp>
#include <mavplan/input_file.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace mavplan {

namespace fs = std::filesystem;

namespace {

std::string locate(const std::string& file, const YAML::Mark& mark) {
  std::ostringstream out;
  out << file;
  if (mark.line >= 0) out << ":" << mark.line + 1 << ":" << mark.column + 1;
  return out.str();
}

const char* nodeTypeName(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  return "a scalar";
}

}  // namespace

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string key_path)
    : node_(std::move(node)), file_(std::move(file)), key_path_(std::move(key_path)) {}

ConfigNode ConfigNode::loadFile(const std::string& path) {
  if (const std::string why = inputFileProblem(path, kMaxConfigFileBytes); !why.empty())
    throw ConfigError(path + ": " + why);
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

ConfigNode ConfigNode::parse(const std::string& text, const std::string& name) {
  auto file = std::make_shared<const std::string>(name);
  try {
    YAML::Node root = YAML::Load(text);
    return ConfigNode(root, file, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(locate(name, e.mark) + ": invalid YAML: " + e.msg);
  }
}

std::string ConfigNode::where() const {
  std::string out = locate(*file_, node_.IsDefined() ? node_.Mark() : YAML::Mark::null_mark());
  if (!key_path_.empty()) out += ": " + key_path_;
  return out;
}

void ConfigNode::fail(const std::string& message) const { throw ConfigError(where() + ": " + message); }

std::string ConfigNode::childPath(const std::string& key) const {
  return key_path_.empty() ? key : key_path_ + "." + key;
}

bool ConfigNode::has(const std::string& key) const {
  if (!node_.IsMap()) return false;
  YAML::Node child = node_[key];
  return child.IsDefined() && !child.IsNull();
}

ConfigNode ConfigNode::required(const std::string& key) const {
  if (!node_.IsMap()) fail(std::string("expected a map with key '") + key + "', got " + nodeTypeName(node_));
  if (!has(key)) fail("missing required key '" + key + "'");
  return ConfigNode(node_[key], file_, childPath(key));
}

std::optional<ConfigNode> ConfigNode::optional(const std::string& key) const {
  if (isNull()) return std::nullopt;
  if (!node_.IsMap()) fail(std::string("expected a map, got ") + nodeTypeName(node_));
  if (!has(key)) return std::nullopt;
  return ConfigNode(node_[key], file_, childPath(key));
}

void ConfigNode::allowOnly(std::initializer_list<const char*> accepted) const {
  allowOnly(std::vector<std::string>(accepted.begin(), accepted.end()));
}

void ConfigNode::allowOnly(const std::vector<std::string>& accepted) const {
  if (isNull()) return;
  if (!node_.IsMap()) fail(std::string("expected a map, got ") + nodeTypeName(node_));
  const std::set<std::string> ok(accepted.begin(), accepted.end());
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    if (!ok.count(key)) {
      throw ConfigError(locate(*file_, kv.first.Mark()) + ": " + childPath(key) +
                        ": unknown key; accepted: " + joinList(accepted));
    }
  }
}

std::vector<std::pair<std::string, ConfigNode>> ConfigNode::items() const {
  std::vector<std::pair<std::string, ConfigNode>> out;
  if (isNull()) return out;
  if (!node_.IsMap()) fail(std::string("expected a map, got ") + nodeTypeName(node_));
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar())
      throw ConfigError(locate(*file_, kv.first.Mark()) + ": keys must be plain names");
    const std::string key = kv.first.Scalar();
    // yaml-cpp keeps duplicate keys silently; a duplicate id is almost always a copy-paste slip.
    if (!seen.insert(key).second)
      throw ConfigError(locate(*file_, kv.first.Mark()) + ": " + childPath(key) + ": duplicate key");
    out.emplace_back(key, ConfigNode(kv.second, file_, childPath(key)));
  }
  return out;
}

std::vector<ConfigNode> ConfigNode::elements() const {
  if (!node_.IsSequence()) fail(std::string("expected a list, got ") + nodeTypeName(node_));
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < node_.size(); ++i)
    out.emplace_back(node_[i], file_, key_path_ + "[" + std::to_string(i) + "]");
  return out;
}

std::string ConfigNode::scalarText() const {
  if (!node_.IsScalar()) fail(std::string("expected a single value, got ") + nodeTypeName(node_));
  return node_.Scalar();
}

std::string ConfigNode::asString() const { return scalarText(); }

std::string ConfigNode::asChoice(const std::vector<std::string>& choices) const {
  const std::string value = scalarText();
  for (const auto& c : choices)
    if (c == value) return value;
  fail("unknown value '" + value + "'; accepted: " + joinList(choices));
}

double ConfigNode::asDouble(double min, double max) const {
  const std::string text = scalarText();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
    fail("expected a number, got '" + text + "'");
  if (v < min || v > max) {
    std::ostringstream range;
    if (min > -kInf && max < kInf)
      range << "[" << min << ", " << max << "]";
    else if (min > -kInf)
      range << ">= " << min;
    else
      range << "<= " << max;
    fail("value " + text + " out of range; accepted: " + range.str());
  }
  return v;
}

long long ConfigNode::asInt(long long min, long long max) const {
  const std::string text = scalarText();
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE) fail("expected an integer, got '" + text + "'");
  if (v < min || v > max) {
    std::ostringstream range;
    range << "[" << min << ", " << max << "]";
    fail("value " + text + " out of range; accepted: " + range.str());
  }
  return v;
}

bool ConfigNode::asBool() const {
  const std::string text = scalarText();
  if (text == "true") return true;
  if (text == "false") return false;
  fail("expected true or false, got '" + text + "'");
}

std::vector<double> ConfigNode::asDoubles(std::size_t count) const {
  if (!node_.IsSequence() || node_.size() != count)
    fail("expected a list of " + std::to_string(count) + " numbers, got " +
         (node_.IsSequence() ? "a list of " + std::to_string(node_.size())
                             : std::string(nodeTypeName(node_))));
  std::vector<double> out;
  for (const auto& e : elements()) out.push_back(e.asDouble());
  return out;
}

Vec3 ConfigNode::asVec3() const {
  const auto v = asDoubles(3);
  return Vec3(v[0], v[1], v[2]);
}

double ConfigNode::asPositive() const {
  const double v = asDouble();
  if (!(v > 0.0)) fail("must be > 0, got " + scalarText());
  return v;
}

Vec3 ConfigNode::asPositiveVec3() const {
  asVec3();  // shape and number checks, with the list's own message
  const auto parts = elements();
  return Vec3(parts[0].asPositive(), parts[1].asPositive(), parts[2].asPositive());
}

std::vector<Vec3> ConfigNode::asVec3List() const {
  std::vector<Vec3> out;
  for (const auto& e : elements()) out.push_back(e.asVec3());
  return out;
}

double ConfigNode::getDouble(const std::string& key, double fallback, double min, double max) const {
  auto n = optional(key);
  return n ? n->asDouble(min, max) : fallback;
}

long long ConfigNode::getInt(const std::string& key, long long fallback, long long min, long long max) const {
  auto n = optional(key);
  return n ? n->asInt(min, max) : fallback;
}

bool ConfigNode::getBool(const std::string& key, bool fallback) const {
  auto n = optional(key);
  return n ? n->asBool() : fallback;
}

std::string ConfigNode::getString(const std::string& key, const std::string& fallback) const {
  auto n = optional(key);
  return n ? n->asString() : fallback;
}

std::string ConfigNode::resolvePath(const std::string& path) const {
  fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  fs::path base = fs::path(*file_).parent_path();
  if (file_->empty() || (*file_)[0] == '<') base = fs::current_path();
  return (base / p).lexically_normal().string();
}

ParamValues readPluginParams(const std::optional<ConfigNode>& params, const std::vector<ParamSpec>& specs) {
  ParamValues values = defaultParamValues(specs);
  if (!params) return values;
  std::vector<std::string> names;
  for (const auto& spec : specs) names.push_back(spec.name);
  params->allowOnly(names);
  for (const auto& [key, value] : params->items()) {
    for (const auto& spec : specs) {
      if (spec.name != key) continue;
      auto parsed = parseParamValue(spec, value.scalarText());
      if (auto error = std::get_if<std::string>(&parsed)) value.fail(*error);
      values.set(key, std::get<ParamValue>(parsed));
    }
  }
  return values;
}

}  // namespace mavplan

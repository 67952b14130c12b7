#include <mavplan/params.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace mavplan {

const char* toString(ParamType type) {
  switch (type) {
    case ParamType::Double:
      return "double";
    case ParamType::Int:
      return "int";
    case ParamType::Bool:
      return "bool";
    case ParamType::String:
      return "string";
  }
  return "?";
}

std::string toString(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      char text[32];  // shortest text that parses back to `d` (ostream's 6 digits would round)
      return std::string(text, std::to_chars(text, text + sizeof text, d).ptr);
    }
    std::string operator()(const std::string& s) const { return s; }
  };
  return std::visit(Visitor{}, value);
}

const ParamValue& ParamValues::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw std::logic_error("plugin asked for undeclared parameter '" + name + "'");
  return it->second;
}

double ParamValues::getDouble(const std::string& name) const {
  const ParamValue& v = at(name);
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  throw std::logic_error("parameter '" + name + "' is not a number");
}

std::int64_t ParamValues::getInt(const std::string& name) const {
  if (auto i = std::get_if<std::int64_t>(&at(name))) return *i;
  throw std::logic_error("parameter '" + name + "' is not an integer");
}

bool ParamValues::getBool(const std::string& name) const {
  if (auto b = std::get_if<bool>(&at(name))) return *b;
  throw std::logic_error("parameter '" + name + "' is not a bool");
}

const std::string& ParamValues::getString(const std::string& name) const {
  if (auto s = std::get_if<std::string>(&at(name))) return *s;
  throw std::logic_error("parameter '" + name + "' is not a string");
}

namespace {

std::string rangeText(const ParamSpec& spec) {
  std::ostringstream out;
  if (spec.min && spec.max)
    out << "[" << *spec.min << ", " << *spec.max << "]";
  else if (spec.min)
    out << ">= " << *spec.min;
  else if (spec.max)
    out << "<= " << *spec.max;
  return out.str();
}

std::string checkRange(const ParamSpec& spec, double v) {
  if ((spec.min && v < *spec.min) || (spec.max && v > *spec.max))
    return "value " + toString(ParamValue{v}) + " out of range; accepted: " + rangeText(spec);
  return "";
}

}  // namespace

std::variant<ParamValue, std::string> parseParamValue(const ParamSpec& spec, const std::string& text) {
  const std::string expected = std::string("expected ") + toString(spec.type);
  switch (spec.type) {
    case ParamType::Double: {
      char* end = nullptr;
      errno = 0;
      double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
        return expected + " (a finite number), got '" + text + "'";
      if (auto err = checkRange(spec, v); !err.empty()) return err;
      return ParamValue{v};
    }
    case ParamType::Int: {
      char* end = nullptr;
      errno = 0;
      long long v = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno == ERANGE)
        return expected + " (an integer), got '" + text + "'";
      if (auto err = checkRange(spec, static_cast<double>(v)); !err.empty()) return err;
      return ParamValue{static_cast<std::int64_t>(v)};
    }
    case ParamType::Bool:
      if (text == "true" || text == "1") return ParamValue{true};
      if (text == "false" || text == "0") return ParamValue{false};
      return expected + " (true or false), got '" + text + "'";
    case ParamType::String: {
      if (spec.choices.empty()) return ParamValue{text};
      for (const auto& c : spec.choices)
        if (c == text) return ParamValue{text};
      std::string list;
      for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
      return "unknown value '" + text + "'; accepted: " + list;
    }
  }
  return std::string("unknown parameter type");
}

ParamValues defaultParamValues(const std::vector<ParamSpec>& specs) {
  ParamValues values;
  for (const auto& spec : specs) {
    auto parsed = parseParamValue(spec, spec.default_value);
    if (auto err = std::get_if<std::string>(&parsed))
      throw std::logic_error("plugin parameter '" + spec.name + "' has an invalid default: " + *err);
    values.set(spec.name, std::get<ParamValue>(parsed));
  }
  return values;
}

}  // namespace mavplan

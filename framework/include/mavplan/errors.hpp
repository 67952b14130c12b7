#pragma once
// Error types users can cause. Each carries one message that names the file, key or value at
// fault and what would be accepted; callers print what() as it is.
#include <stdexcept>
#include <string>
#include <vector>

namespace mavplan {

// "a, b, c" ("(none)" when empty): the accepted values an error message lists.
inline std::string joinList(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
  return out.empty() ? "(none)" : out;
}

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad configuration: unknown key, wrong type, out-of-range value, unknown id, missing file.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// Plugin loading. One subclass per cause so callers and tests can tell them apart; pluginlib's
// single "failed to load" message is what we avoid.
class PluginError : public Error {
 public:
  using Error::Error;
};
class PluginFileNotFoundError : public PluginError {
 public:
  using PluginError::PluginError;
};
class NotAPluginError : public PluginError {
 public:
  using PluginError::PluginError;
};
class PluginUndefinedSymbolError : public PluginError {
 public:
  using PluginError::PluginError;
};
class PluginVersionMismatchError : public PluginError {
 public:
  using PluginError::PluginError;
};
class UnknownPluginTypeError : public PluginError {
 public:
  using PluginError::PluginError;
};
class DuplicatePluginTypeError : public PluginError {
 public:
  using PluginError::PluginError;
};
// dlopen failed for a reason other than the ones above (bad ELF, missing dependency library…).
class PluginOpenError : public PluginError {
 public:
  using PluginError::PluginError;
};

// A planning query that cannot be attempted (Nav2-style typed failures).
class PlanningQueryError : public Error {
 public:
  enum class Code { StartOutOfBounds, GoalOutOfBounds, StartOccupied, GoalOccupied, InvalidQuery };
  PlanningQueryError(Code code, const std::string& message) : Error(message), code_(code) {}
  Code code() const { return code_; }

 private:
  Code code_;
};

}  // namespace mavplan

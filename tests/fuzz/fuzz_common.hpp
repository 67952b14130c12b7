#pragma once
// Shared by the libFuzzer targets (tools/fuzz.sh builds and runs them): the input as text, and
// a scratch tree that mirrors config/ (symlinks), so a fuzzed file's relative references
// (../sim_worlds/..., ../worlds/...) resolve as they do for the shipped configs.
#include <mavplan/errors.hpp>

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace mavplan::fuzz {

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// <tmp>/mavplan-fuzz-<pid>/ with every entry of the source config/ linked in, and `subdir`
// (e.g. "missions") a real directory to write fuzzed files into.
inline std::filesystem::path scratchDir(const std::string& subdir) {
  namespace fs = std::filesystem;
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path() / ("mavplan-fuzz-" + std::to_string(getpid()));
    fs::create_directories(r);
    for (const auto& e : fs::directory_iterator(MAVPLAN_SOURCE_DIR "/config")) {
      std::error_code ec;
      fs::create_directory_symlink(e.path(), r / e.path().filename(), ec);
    }
    return r;
  }();
  const fs::path dir = root / ("fuzzed-" + subdir);
  fs::create_directories(dir);
  return dir;
}

inline std::string writeScratch(const std::string& subdir, const std::string& name, const std::string& body) {
  const std::filesystem::path p = scratchDir(subdir) / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc) << body;
  return p.string();
}

}  // namespace mavplan::fuzz

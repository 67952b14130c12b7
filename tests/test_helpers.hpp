#pragma once
// Small helpers shared by the tests.
#include <mavplan/errors.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace mavplan::test {

// Writes `text` to MAVPLAN_TEST_DATA_DIR/<name> (making its folders) and returns the path.
// Written whole, then renamed into place: tests in parallel processes write the same shared
// files (a planner registry, a world), and a reader must never see one half-written.
inline std::string writeTestFile(const std::string& name, const std::string& text) {
  const std::string path = std::string(MAVPLAN_TEST_DATA_DIR) + "/" + name;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::ofstream(tmp) << text;
  std::rename(tmp.c_str(), path.c_str());
  return path;
}

// Runs `f`, expecting an exception of type E; returns its message.
template <class E, class F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a different exception type, got: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

inline std::string sourceConfig(const std::string& rel) {
  return std::string(MAVPLAN_SOURCE_DIR) + "/config/" + rel;
}

// One run of the built `mavplan` CLI.
struct CliRun {
  int status = -1;  // exit status, -1 if it did not exit normally
  std::string out, err;
  std::string all() const { return out + "\n" + err; }
};

inline CliRun runCli(const std::string& args) {
  const std::string err_file =
      std::string(MAVPLAN_TEST_DATA_DIR) + "/cli_stderr_" + std::to_string(::getpid()) + ".txt";
  const std::string cmd = std::string(MAVPLAN_BINARY_DIR) + "/bin/mavplan " + args + " 2>" + err_file;
  CliRun run;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return run;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), pipe)) > 0;) run.out.append(buf.data(), n);
  const int raw = pclose(pipe);
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream err(err_file);
  run.err.assign(std::istreambuf_iterator<char>(err), {});
  return run;
}

// A problem whose goal (8, 8, 8) sits inside a closed box shell: unreachable from the start.
inline std::string enclosedGoalProblem(double resolution_m = 0.1) {
  return "world:\n  bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n  resolution_m: " +
         std::to_string(resolution_m) +
         "\n  obstacles:\n"
         "    - {type: box, center: [8, 8, 6.9], size: [2.4, 2.4, 0.2]}\n"
         "    - {type: box, center: [8, 8, 9.1], size: [2.4, 2.4, 0.2]}\n"
         "    - {type: box, center: [6.9, 8, 8], size: [0.2, 2.4, 2.4]}\n"
         "    - {type: box, center: [9.1, 8, 8], size: [0.2, 2.4, 2.4]}\n"
         "    - {type: box, center: [8, 6.9, 8], size: [2.4, 0.2, 2.4]}\n"
         "    - {type: box, center: [8, 9.1, 8], size: [2.4, 0.2, 2.4]}\n"
         "robot: {shape: sphere, radius_m: 0.2}\nstart: [1, 1, 1]\ngoal: [8, 8, 8]\n";
}

}  // namespace mavplan::test

#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "missing '" << (needle) << "' in: " << (haystack)

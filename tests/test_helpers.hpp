#pragma once
// Small helpers shared by the tests.
#include <mavplan/errors.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace mavplan::test {

// Writes `text` to MAVPLAN_TEST_DATA_DIR/<name> and returns the path.
inline std::string writeTestFile(const std::string& name, const std::string& text) {
  const std::string path = std::string(MAVPLAN_TEST_DATA_DIR) + "/" + name;
  std::ofstream(path) << text;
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

}  // namespace mavplan::test

#define EXPECT_CONTAINS(haystack, needle)                          \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) \
      << "missing '" << (needle) << "' in: " << (haystack)

// Strict config reading: every error names file, line, key path and what is accepted.
#include <mavplan/config.hpp>

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>

using mavplan::ConfigError;
using mavplan::ConfigNode;

namespace {

// Runs `f` and returns the ConfigError message (fails the test if none is thrown).
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return "";
}

const char* kText =
    "robot:\n"
    "  shape: sphere\n"
    "  radius_m: 0.3\n"
    "start: [0, 1, 2]\n"
    "name: forest\n"
    "flag: true\n"
    "count: 7\n";

}  // namespace

TEST(Config, ReadsTypedValues) {
  const ConfigNode root = ConfigNode::parse(kText, "problem.yaml");
  EXPECT_DOUBLE_EQ(root.required("robot").required("radius_m").asDouble(0.0, 10.0), 0.3);
  EXPECT_EQ(root.required("start").asVec3(), mavplan::Vec3(0, 1, 2));
  EXPECT_EQ(root.required("name").asString(), "forest");
  EXPECT_TRUE(root.required("flag").asBool());
  EXPECT_EQ(root.required("count").asInt(), 7);
  EXPECT_EQ(root.getDouble("missing", 4.5), 4.5);
}

TEST(Config, UnknownKeyNamesFileLineKeyPathAndAcceptedKeys) {
  const ConfigNode root = ConfigNode::parse(kText, "problem.yaml");
  const std::string msg = errorOf([&] { root.required("robot").allowOnly({"shape", "size_m"}); });
  EXPECT_NE(msg.find("problem.yaml:3:3"), std::string::npos) << msg;  // line of radius_m
  EXPECT_NE(msg.find("robot.radius_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("shape, size_m"), std::string::npos) << msg;
}

TEST(Config, WrongTypeNamesKeyAndValue) {
  const ConfigNode root = ConfigNode::parse(kText, "problem.yaml");
  std::string msg = errorOf([&] { root.required("name").asDouble(); });
  EXPECT_NE(msg.find("problem.yaml:5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("name: expected a number, got 'forest'"), std::string::npos) << msg;
  msg = errorOf([&] { root.required("start").asDouble(); });
  EXPECT_NE(msg.find("expected a single value, got a list"), std::string::npos) << msg;
  msg = errorOf([&] { root.required("robot").asVec3(); });
  EXPECT_NE(msg.find("expected a list of 3 numbers"), std::string::npos) << msg;
  msg = errorOf([&] { root.required("count").asBool(); });
  EXPECT_NE(msg.find("expected true or false"), std::string::npos) << msg;
}

TEST(Config, OutOfRangeNamesAcceptedRange) {
  const ConfigNode root = ConfigNode::parse(kText, "problem.yaml");
  const std::string msg = errorOf([&] { root.required("robot").required("radius_m").asDouble(1.0, 2.0); });
  EXPECT_NE(msg.find("robot.radius_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("out of range; accepted: [1, 2]"), std::string::npos) << msg;
  EXPECT_NE(errorOf([&] { root.required("count").asInt(0, 5); }).find("[0, 5]"), std::string::npos);
}

TEST(Config, MissingKeyAndBadChoice) {
  const ConfigNode root = ConfigNode::parse(kText, "problem.yaml");
  EXPECT_NE(errorOf([&] { root.required("goal"); }).find("missing required key 'goal'"), std::string::npos);
  const std::string msg = errorOf([&] {
    root.required("robot").required("shape").asChoice({"box", "capsule"});
  });
  EXPECT_NE(msg.find("unknown value 'sphere'; accepted: box, capsule"), std::string::npos) << msg;
}

TEST(Config, MissingFileAndInvalidYaml) {
  std::string msg = errorOf([] { ConfigNode::loadFile("/nonexistent/planners.yaml"); });
  EXPECT_NE(msg.find("/nonexistent/planners.yaml: file not found"), std::string::npos) << msg;
  msg = errorOf([] { ConfigNode::parse("a: [1, 2\nb: 3\n", "broken.yaml"); });
  EXPECT_NE(msg.find("broken.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("invalid YAML"), std::string::npos) << msg;
}

TEST(Config, DuplicateKeysAreErrors) {
  const ConfigNode root = ConfigNode::parse("planners:\n  a: 1\n  a: 2\n", "dup.yaml");
  const std::string msg = errorOf([&] { root.required("planners").items(); });
  EXPECT_NE(msg.find("dup.yaml:3:3: planners.a: duplicate key"), std::string::npos) << msg;
}

TEST(Config, PathsResolveRelativeToTheFile) {
  const std::string path = std::string(MAVPLAN_TEST_DATA_DIR) + "/config_paths.yaml";
  std::ofstream(path) << "world: worlds/forest.yaml\n";
  const ConfigNode root = ConfigNode::loadFile(path);
  EXPECT_EQ(root.resolvePath(root.required("world").asString()),
            std::string(MAVPLAN_TEST_DATA_DIR) + "/worlds/forest.yaml");
  EXPECT_EQ(root.resolvePath("/abs/x.bt"), "/abs/x.bt");
}

TEST(Config, ListElementsCarryTheirIndexInTheKeyPath) {
  const ConfigNode root = ConfigNode::parse("obstacles:\n  - {radius: 1}\n  - {radius: oops}\n", "w.yaml");
  const auto elements = root.required("obstacles").elements();
  ASSERT_EQ(elements.size(), 2u);
  const std::string msg = errorOf([&] { elements[1].required("radius").asDouble(); });
  EXPECT_NE(msg.find("w.yaml:3:14: obstacles[1].radius: expected a number, got 'oops'"), std::string::npos)
      << msg;
}

// Input files are checked before they are read (input_file.hpp): a FIFO would block the read
// for good, /dev/zero would never end, a huge file would exhaust memory.
TEST(InputFiles, OnlyRegularFilesWithinTheirSizeCapAreRead) {
  const std::string dir = std::string(MAVPLAN_TEST_DATA_DIR) + "/input_files";
  std::filesystem::create_directories(dir);
  const std::string fifo = dir + "/fifo.yaml";
  std::filesystem::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string huge = dir + "/huge.yaml";
  {
    std::ofstream out(huge, std::ios::binary | std::ios::trunc);
    out.seekp((std::streamoff(17) << 20) - 1);  // sparse: 17 MiB, nothing written
    out.put('\n');
  }
  const std::pair<std::string, std::string> cases[] = {
      {fifo, "is a FIFO, expected a regular file"},
      {"/dev/zero", "is a device, expected a regular file"},
      {dir, "is a directory, expected a regular file"},
      {dir + "/missing.yaml", "file not found"},
      {huge, "is 17.0 MiB, more than the 16.0 MiB such an input may be"},
  };
  for (const auto& [path, why] : cases) {
    try {
      mavplan::ConfigNode::loadFile(path);
      ADD_FAILURE() << path << " was read";
    } catch (const mavplan::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
}

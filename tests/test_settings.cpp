// Framework settings declared once (settings.hpp, mission_settings.hpp): the reader, the
// validators and the docs all come from one table per block, and the docs cannot drift.
#include <mavplan/executive/mission_settings.hpp>

#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

using namespace mavplan;
using namespace mavplan::executive;
using mavplan::test::messageOf;

namespace {

struct Toy {
  double speed_mps = 2.0;
  int count = 3;
  bool on = false;
  std::string name = "a";
  double altitude_m = std::nan("");  // a placeholder: "where it starts"
};

const SettingTable<Toy>& toySettings() {
  static const SettingTable<Toy> t{
      {"speed_mps", &Toy::speed_mps, "m/s", 0.1, 10, "how fast"},
      {"count", &Toy::count, "", 1, 5, "how many"},
      {"on", &Toy::on, "", -ConfigNode::kInf, ConfigNode::kInf, "whether"},
      {"name", &Toy::name, "", -ConfigNode::kInf, ConfigNode::kInf, "what"},
      {"altitude_m", &Toy::altitude_m, "m", 0.0, 100, "how high", "where it starts"},
  };
  return t;
}

std::string readme() {
  std::ifstream in(std::string(MAVPLAN_SOURCE_DIR) + "/config/missions/README.md");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST(Settings, ReadsEveryTypeAndKeepsWhatIsAbsent) {
  Toy t;
  readSettings(ConfigNode::parse("{speed_mps: 4.5, on: true, name: b}"), toySettings(), t);
  EXPECT_DOUBLE_EQ(t.speed_mps, 4.5);
  EXPECT_EQ(t.count, 3);
  EXPECT_TRUE(t.on);
  EXPECT_EQ(t.name, "b");
  EXPECT_TRUE(std::isnan(t.altitude_m));
}

TEST(Settings, BadValuesNameTheKeyAndWhatIsAccepted) {
  Toy t;
  const std::string range = messageOf<ConfigError>(
      [&] { readSettings(ConfigNode::parse("{speed_mps: 20}", "m.yaml"), toySettings(), t); });
  EXPECT_NE(range.find("m.yaml:1"), std::string::npos) << range;
  EXPECT_NE(range.find("speed_mps"), std::string::npos) << range;
  EXPECT_NE(range.find("10"), std::string::npos) << range;
  const std::string type =
      messageOf<ConfigError>([&] { readSettings(ConfigNode::parse("{count: many}"), toySettings(), t); });
  EXPECT_NE(type.find("count"), std::string::npos) << type;
  const std::string unknown =
      messageOf<ConfigError>([&] { readSettings(ConfigNode::parse("{sped_mps: 1}"), toySettings(), t); });
  EXPECT_NE(unknown.find("sped_mps"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("speed_mps"), std::string::npos) << unknown;  // the accepted keys are listed
  // Keys another table of the same block reads are allowed.
  EXPECT_NO_THROW(readSettings(ConfigNode::parse("{other: 1}"), toySettings(), t, {"other"}));
}

TEST(Settings, CheckingAStructBuiltInCodeUsesTheSameRanges) {
  Toy t;
  EXPECT_NO_THROW(checkSettings(toySettings(), t, "toy"));  // NaN: a documented placeholder
  t.count = 9;
  try {
    checkSettings(toySettings(), t, "toy");
    FAIL() << "accepted count 9";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "toy: count must be in [1, 5], got 9");
  }
  t.count = 3;
  t.speed_mps = std::nan("");
  EXPECT_THROW(checkSettings(toySettings(), t, "toy"), std::invalid_argument);
}

TEST(Settings, MarkdownRowsShowTheStructsDefaults) {
  const std::string rows = settingsRows(toySettings());
  EXPECT_NE(rows.find("| `speed_mps` | m/s | 2 | how fast |"), std::string::npos) << rows;
  EXPECT_NE(rows.find("| `on` |  | false | whether |"), std::string::npos) << rows;
  EXPECT_NE(rows.find("| `name` |  | `a` | what |"), std::string::npos) << rows;
  EXPECT_NE(rows.find("| `altitude_m` | m | where it starts | how high |"), std::string::npos) << rows;
}

TEST(MissionSettings, KeysAreUniqueInEachBlock) {
  auto unique = [](std::vector<std::string> keys) {
    return std::set<std::string>(keys.begin(), keys.end()).size() == keys.size();
  };
  EXPECT_TRUE(unique(settingKeys(estimatorSettings())));
  EXPECT_TRUE(unique(settingKeys(controllerSettings())));
  std::vector<std::string> executive = settingKeys(executiveSettings());
  for (const auto& k : settingKeys(replannerSettings())) executive.push_back(k);  // one block
  EXPECT_TRUE(unique(executive));
  EXPECT_TRUE(unique(settingKeys(motionSettings())));
  EXPECT_TRUE(unique(settingKeys(timeoutSettings())));
}

TEST(MissionSettings, TheDefaultsPassTheirOwnChecks) {
  EXPECT_NO_THROW(ExecutiveConfig{}.validate());
  ExecutiveConfig c;
  c.estimator.delta_m = 0.0;  // outside [0.01, 100]
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// config/missions/README.md holds each block's table verbatim; regenerate with
// `build/bin/mavplan settings --markdown` when a table changes.
TEST(MissionSettings, TheMissionReadmeHasEveryBlocksTableAsDeclared) {
  const std::string doc = readme();
  for (const std::string& block : settingsBlocks()) {
    const std::string begin = "<!-- settings: " + block + " -->\n";
    const std::size_t a = doc.find(begin);
    ASSERT_NE(a, std::string::npos) << "config/missions/README.md has no marker " << begin;
    const std::size_t b = doc.find("<!-- /settings -->", a);
    ASSERT_NE(b, std::string::npos) << "no end marker after " << begin;
    const std::string written = doc.substr(a + begin.size(), b - a - begin.size());
    EXPECT_EQ(written, missionSettingsMarkdown(block))
        << "config/missions/README.md's " << block
        << " table differs from framework/executive/mission_settings.cpp";
  }
}

TEST(MissionSettings, ASpaceTimeModeOtherThanItsThreeIsRefusedByName) {
  ExecutiveConfig c;
  c.motion.space_time = "sometimes";
  EXPECT_EQ(messageOf<std::invalid_argument>([&] { c.validate(); }),
            "motion: space_time must be off, fallback or first, not 'sometimes'");
  for (const char* ok : {"off", "fallback", "first"}) {
    c.motion.space_time = ok;
    EXPECT_NO_THROW(c.validate()) << ok;
  }
}

TEST(MissionSettings, TheTrackersNewKeysRefuseValuesOutOfRangeByName) {
  const auto refused = [](auto set, const std::string& key) {
    ExecutiveConfig c;
    set(c.motion);
    const std::string message = messageOf<std::invalid_argument>([&] { c.validate(); });
    EXPECT_NE(message.find(key), std::string::npos) << message;
  };
  refused([](MotionConfig& m) { m.vertical_link_m = 0.0; }, "vertical_link_m");
  refused([](MotionConfig& m) { m.coast_s = -1.0; }, "coast_s");
  refused([](MotionConfig& m) { m.blind_range_m = std::nan(""); }, "blind_range_m");
  refused([](MotionConfig& m) { m.coast_spread_mps = -0.1; }, "coast_spread_mps");
}

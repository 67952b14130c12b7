#pragma once
// The framework's own settings of a mission, declared once (settings.hpp): one table per
// block of the mission file. The config structs keep their defaults; these tables add the key,
// unit, range and meaning, and the reader, the validators and the docs all use them.
//
//   estimator:  EstimatorConfig          controller: ControllerConfig
//   executive:  ExecutiveConfig + ReplannerConfig (one block, two tables)
//   motion:     MotionConfig             timeouts:   ExecutiveConfig (the *_timeout_s members)
#include <mavplan/executive/executive.hpp>
#include <mavplan/executive/replanner.hpp>
#include <mavplan/settings.hpp>

#include <string>
#include <vector>

namespace mavplan::executive {

const SettingTable<EstimatorConfig>& estimatorSettings();
const SettingTable<ControllerConfig>& controllerSettings();
const SettingTable<ExecutiveConfig>& executiveSettings();
const SettingTable<ReplannerConfig>& replannerSettings();  // in the executive: block
const SettingTable<MotionConfig>& motionSettings();
const SettingTable<ExecutiveConfig>& timeoutSettings();

// The mission file's blocks of framework settings, in file order.
std::vector<std::string> settingsBlocks();
// The markdown parameter table of one block (config/missions/README.md holds them verbatim).
std::string missionSettingsMarkdown(const std::string& block);

}  // namespace mavplan::executive

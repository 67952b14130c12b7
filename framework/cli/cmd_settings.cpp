// `mavplan settings`: the framework's own mission settings (estimator, controller, executive,
// motion, timeouts), each with unit, default, accepted range and meaning, from the one table
// that the mission reader and the validators use (framework/executive/mission_settings.cpp).
#include "commands.hpp"

#include <mavplan/errors.hpp>
#include <mavplan/executive/mission_settings.hpp>

#include <iostream>
#include <memory>

namespace mavplan::cli {

namespace {

template <class C>
void printRanges(const SettingTable<C>& table) {
  for (const Setting<C>& s : table) {
    std::cout << "  " << s.key;
    if (!s.unit.empty()) std::cout << " [" << s.unit << "]";
    if (s.min > -ConfigNode::kInf || s.max < ConfigNode::kInf)
      std::cout << "  in [" << detail::numberText(s.min) << ", " << detail::numberText(s.max) << "]";
    std::cout << "\n      " << s.meaning << "\n";
  }
}

void printBlock(const std::string& block) {
  using namespace executive;
  std::cout << block << ":\n";
  if (block == "estimator") printRanges(estimatorSettings());
  if (block == "controller") printRanges(controllerSettings());
  if (block == "executive") printRanges(executiveSettings()), printRanges(replannerSettings());
  if (block == "motion") printRanges(motionSettings());
  if (block == "timeouts") printRanges(timeoutSettings());
}

}  // namespace

void addSettingsCommand(CLI::App& app, Action& action) {
  auto block = std::make_shared<std::string>();
  auto markdown = std::make_shared<bool>(false);
  CLI::App* cmd =
      app.add_subcommand("settings", "List the framework's mission settings: unit, range, meaning");
  cmd->add_option("block", *block, "One block: estimator, controller, executive, motion or timeouts");
  cmd->add_flag("--markdown", *markdown, "The block's table as config/missions/README.md has it");
  cmd->callback([block, markdown, &action] {
    action = [block, markdown] {
      std::vector<std::string> blocks = executive::settingsBlocks();
      if (!block->empty()) {
        bool known = false;
        for (const auto& b : blocks) known = known || b == *block;
        if (!known) throw ConfigError("unknown settings block '" + *block + "'; blocks: " + joinList(blocks));
        blocks = {*block};
      }
      for (const auto& b : blocks) {
        if (*markdown)
          std::cout << "`" << b << ":`\n\n" << executive::missionSettingsMarkdown(b) << "\n";
        else
          printBlock(b);
      }
      return 0;
    };
  });
}

}  // namespace mavplan::cli

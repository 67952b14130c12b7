#pragma once
// The CLI's subcommands. Each registers itself on the app and sets `run` to its action; the
// action returns the process exit status (0 ok, 1 not solved, 2 bad input).
#include <CLI/CLI.hpp>

#include <functional>

namespace mavplan::cli {

using Action = std::function<int()>;

void addPluginsCommand(CLI::App& app, Action& run);
void addPlannersCommand(CLI::App& app, Action& run);
void addPlanCommand(CLI::App& app, Action& run);
void addGenerateCommand(CLI::App& app, Action& run);
void addBenchCommand(CLI::App& app, Action& run);
void addFlyCommand(CLI::App& app, Action& run);
void addSettingsCommand(CLI::App& app, Action& run);

}  // namespace mavplan::cli

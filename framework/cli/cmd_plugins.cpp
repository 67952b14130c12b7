// `mavplan plugins`: every plugin found, or a check of one library.
#include "commands.hpp"
#include "json_output.hpp"

#include <mavplan/plugin_description.hpp>

#include <ompl/util/Console.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

namespace mavplan::cli {

namespace {

struct PluginsOptions {
  bool json = false;
  std::vector<std::string> dirs;
  std::string check;
};

void printHuman(const std::vector<PluginDescription>& plugins) {
  for (const auto& p : plugins) {
    std::cout << p.kind << "  " << p.type << "\n    " << p.description << "\n    library: " << p.library
              << "\n";
    for (const auto& q : p.params) {
      std::cout << "    - " << q.name << " = " << q.default_value;
      if (!q.unit.empty()) std::cout << " " << q.unit;
      if (!q.range.empty()) std::cout << "  (" << q.range << ")";
      if (!q.description.empty()) std::cout << "  " << q.description;
      std::cout << "\n";
    }
  }
}

// Each directory of the search path with where it came from, whether it exists and how many
// libraries were loaded from it: the first thing to look at when a plugin is not found.
void printSearchPath(const PluginCatalog& catalog, std::size_t from_option) {
  namespace fs = std::filesystem;
  const auto& dirs = catalog.searchedDirectories();
  const std::string fallback = PluginCatalog::defaultPluginDir();
  std::cout << "search path (in order; the first directory holding a file name wins):\n";
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const std::string origin = i < from_option ? "--plugin-path"
                               : (i + 1 == dirs.size() && dirs[i] == fallback)
                                   ? "default, next to libmavplan_framework"
                                   : "$MAVPLAN_PLUGIN_PATH";
    std::error_code ec;
    fs::path dir = fs::absolute(dirs[i], ec).lexically_normal();
    if (!dir.has_filename()) dir = dir.parent_path();  // "plugins/" -> "plugins"
    std::set<std::string> libraries;
    for (const auto& entry : catalog.entries())
      if (fs::path(entry.library->path()).parent_path() == dir) libraries.insert(entry.library->path());
    std::cout << "  " << dirs[i] << "  [" << origin << "]";
    if (!fs::is_directory(dirs[i], ec))
      std::cout << "  (missing)";
    else
      std::cout << "  " << libraries.size() << (libraries.size() == 1 ? " library" : " libraries");
    std::cout << "\n";
  }
  std::cout << "\n";
}

int check(const std::string& path) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  try {
    auto library = PluginLibrary::open(path);
    std::cout << "ok: " << library->path() << " (" << library->manifest().library << ", plugin ABI "
              << library->abi().abi_version << ", mavplan " << library->abi().framework_version << ", OMPL "
              << library->abi().ompl_version << ")\n";
    for (const auto& cls : library->manifest().classes) {
      PluginDescription d = describePlugin(PluginEntry{library, &cls});
      std::cout << "  " << d.kind << "  " << d.type << ": " << d.params.size() << " parameters\n";
    }
    return 0;
  } catch (const PluginError& e) {
    std::cerr << "mavplan: error: " << e.what() << "\n";
    return 2;
  }
}

int run(const PluginsOptions& options) {
  // Describing a planner reads every OMPL parameter, and OMPL warns about its deprecated ones.
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  if (!options.check.empty()) return check(options.check);
  PluginCatalog catalog(PluginCatalog::searchPath(options.dirs));
  std::vector<PluginDescription> plugins;
  for (const auto& entry : catalog.entries()) plugins.push_back(describePlugin(entry));
  if (options.json) {
    std::cout << pluginsJson(plugins) << "\n";
  } else {
    printSearchPath(catalog, options.dirs.size());
    printHuman(plugins);
    if (plugins.empty()) std::cout << "no plugins found\n";
  }
  for (const auto& failure : catalog.failures())
    std::cerr << "warning: not loaded: " << failure.error << "\n";
  return 0;
}

}  // namespace

void addPluginsCommand(CLI::App& app, Action& action) {
  auto options = std::make_shared<PluginsOptions>();
  CLI::App* cmd = app.add_subcommand("plugins", "List every plugin found: kind, type, library, parameters");
  cmd->add_flag("--json", options->json, "Print a JSON array of {kind, type, library, description, params}");
  cmd->add_option("--plugin-path", options->dirs, "Extra plugin directory, searched first (repeatable)");
  cmd->add_option("--check", options->check,
                  "Load one plugin library and report what is wrong with it, if anything");
  cmd->callback([options, &action] { action = [options] { return run(*options); }; });
}

}  // namespace mavplan::cli

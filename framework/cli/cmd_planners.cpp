// `mavplan planners`: the configured planner and sampler instances of a registry file.
#include "commands.hpp"

#include <mavplan/registry.hpp>

#include <ompl/util/Console.h>

#include <iostream>
#include <memory>

namespace mavplan::cli {

void addPlannersCommand(CLI::App& app, Action& action) {
  auto file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("planners", "List the planner instances of a registry file, by id");
  cmd->add_option("--planners", *file, "Planner registry YAML (default: config/planners.yaml)");
  cmd->callback([file, &action] {
    action = [file] {
      ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
      const std::string path = file->empty() ? PlannerRegistry::defaultFile() : *file;
      const PlannerRegistry registry = PlannerRegistry::fromFile(path);
      std::cout << "registry " << path << " (default planner: " << registry.defaultPlannerId() << ")\n";
      for (const auto& id : registry.plannerIds()) {
        const PlannerInstance& p = registry.planner(id);
        std::cout << "  " << id << "  " << p.type;
        if (!p.sampler_id.empty()) std::cout << " + sampler " << p.sampler_id;
        std::cout << (p.termination == Termination::FirstSolution ? "  [first solution]" : "  [time limit]")
                  << "\n";
        for (const auto& [k, v] : p.params) std::cout << "      " << k << ": " << v << "\n";
      }
      for (const auto& id : registry.samplerIds())
        std::cout << "  sampler " << id << "  " << registry.sampler(id).type << "\n";
      return 0;
    };
  });
}

}  // namespace mavplan::cli

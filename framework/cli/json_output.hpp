#pragma once
// JSON renderings for --json outputs (nlohmann/json is included only in json_output.cpp).
#include <mavplan/planning.hpp>
#include <mavplan/plugin_description.hpp>

#include <string>
#include <vector>

namespace mavplan::cli {

std::string pluginsJson(const std::vector<PluginDescription>& plugins);
std::string planResultJson(const PlanResult& result, const PlanningProblem& problem);
std::string errorJson(const std::string& kind, const std::string& message);

}  // namespace mavplan::cli

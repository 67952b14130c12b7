#pragma once
// Planner and sampler instances by id, Nav2-style: each id names one configured instance with
// a `type`, so one type can run as several differently tuned instances.
//
//   plugin_path: [../build/lib/mavplan/plugins]      # optional, relative to this file
//   default_planner: rrtconnect                      # optional; else the first planner
//   samplers:
//     uniform: {type: mavplan::UniformSampler, params: {...}}
//   planners:
//     rrtstar: {type: ompl::geometric::RRTstar, sampler: uniform, params: {range: 1.0},
//               termination: first_solution, smooth: bspline, description: "..."}
//
// Everything is validated when the file is loaded (types exist, parameter names, types and
// ranges, sampler ids), so a typo fails before any planning starts, with file:line.
#include <mavplan/planner_options.hpp>  // Termination, Smoothing
#include <mavplan/plugin_loader.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace mavplan {

class ConfigNode;

struct SamplerInstance {
  std::string id;
  std::string type;
  ParamValues params;
  PluginEntry entry;
};

struct PlannerInstance {
  std::string id;
  std::string type;
  std::string description;
  std::string sampler_id;                     // empty: the space's default sampler
  std::map<std::string, std::string> params;  // OMPL ParamSet names -> values as text
  Termination termination = Termination::FirstSolution;
  Smoothing smoothing = Smoothing::BSpline;  // `smooth:` bspline | shortcut | shortcut_bspline | none
  PluginEntry entry;
};

// Counts samples drawn by a configured sampler, so callers can verify the configured sampler
// really is the one the planner draws from.
struct SamplerUsage {
  std::string sampler_id;
  std::shared_ptr<std::uint64_t> samples;  // updated by the planner's thread only
};

struct ConfiguredPlanner {
  std::shared_ptr<ompl::base::Planner> planner;
  const PlannerInstance* instance = nullptr;
  SamplerUsage sampler_usage;
};

class PlannerRegistry {
 public:
  // Loads and validates a registry file. Plugins come from `catalog` when given, otherwise
  // from a catalog over the file's plugin_path, $MAVPLAN_PLUGIN_PATH and the default path.
  static PlannerRegistry fromFile(const std::string& path,
                                  std::shared_ptr<const PluginCatalog> catalog = nullptr);
  static PlannerRegistry fromNode(const ConfigNode& root,
                                  std::shared_ptr<const PluginCatalog> catalog = nullptr);
  // The default registry file: $MAVPLAN_PLANNERS, else config/planners.yaml of the build or
  // install tree.
  static std::string defaultFile();

  std::vector<std::string> plannerIds() const;
  std::vector<std::string> samplerIds() const;
  const std::string& defaultPlannerId() const { return default_planner_; }
  // Throws ConfigError listing the valid ids.
  const PlannerInstance& planner(const std::string& id) const;
  const SamplerInstance& sampler(const std::string& id) const;
  const PluginCatalog& catalog() const { return *catalog_; }

  // Creates the planner for `si`, installing its sampler on si's state space first.
  ConfiguredPlanner makePlanner(const std::string& id,
                                const std::shared_ptr<ompl::base::SpaceInformation>& si,
                                const PlanningContext& context) const;

 private:
  std::shared_ptr<const PluginCatalog> catalog_;
  std::string source_;
  std::string default_planner_;
  std::vector<PlannerInstance> planners_;  // file order
  std::vector<SamplerInstance> samplers_;
};

// Applies `params` to an OMPL planner's ParamSet. Returns an error text naming the first bad
// key (with the valid names) or value (with the accepted range), or "" on success.
std::string applyOmplParams(ompl::base::Planner& planner, const std::map<std::string, std::string>& params);

}  // namespace mavplan

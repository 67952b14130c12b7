// Planners that misbehave on purpose, for the bench's failure handling: one whose solve()
// aborts the process, one that allocates far beyond any memory cap the tests set.
#include <mavplan/plugin.hpp>

#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <cstdlib>
#include <vector>

namespace {

class AbortPlanner : public ompl::geometric::RRTConnect {
 public:
  explicit AbortPlanner(const ompl::base::SpaceInformationPtr& si) : RRTConnect(si) {
    setName("AbortPlanner");
  }
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition&) override { std::abort(); }
};

class MemoryHogPlanner : public ompl::geometric::RRTConnect {
 public:
  explicit MemoryHogPlanner(const ompl::base::SpaceInformationPtr& si) : RRTConnect(si) {
    setName("MemoryHogPlanner");
  }
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override {
    std::vector<char> hog(std::size_t(8) << 30, 1);  // 8 GB: throws std::bad_alloc under a cap
    if (!hog.back()) return {ompl::base::PlannerStatus::CRASH};
    return RRTConnect::solve(ptc);
  }
};

mavplan::PluginManifest makeManifest() {
  mavplan::PluginManifest manifest;
  manifest.library = "mavplan test plugin (aborting planner)";
  mavplan::PluginClass planner;
  planner.kind = mavplan::PluginKind::Planner;
  planner.type = "test::AbortPlanner";
  planner.description = "RRTConnect whose solve() calls std::abort()";
  planner.make_planner = [](const ompl::base::SpaceInformationPtr& si, const mavplan::PlanningContext&) {
    return std::make_shared<AbortPlanner>(si);
  };
  manifest.classes.push_back(planner);
  planner.type = "test::MemoryHogPlanner";
  planner.description = "RRTConnect that first allocates 8 GB";
  planner.make_planner = [](const ompl::base::SpaceInformationPtr& si, const mavplan::PlanningContext&) {
    return std::make_shared<MemoryHogPlanner>(si);
  };
  manifest.classes.push_back(std::move(planner));
  return manifest;
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)

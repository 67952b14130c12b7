// Planners that misbehave the ways a third-party plugin can, for the executive's and plan()'s
// defences (issue 16): each subclasses RRTConnect so it configures like a stock planner.
//   test::ThrowPlanner      solve() throws std::runtime_error
//   test::NanPathPlanner    an "exact" path with a NaN waypoint
//   test::StraightPlanner   an "exact" straight line start -> goal, through whatever is there
//   test::WrongStartPlanner an "exact" path that starts 5 m off the start
//   test::NoPathPlanner     reports an exact solution and gives no path
//   test::FailPlanner       never finds anything (returns TIMEOUT at once)
//   test::SlowPlanner       ignores its termination condition for 3 s, then fails
//   test::HangPlanner       ignores its termination condition for good
#include <mavplan/plugin.hpp>

#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

enum class Misdeed { Throw, NanPath, Straight, WrongStart, NoPath, Fail, Slow, Hang };

class MisbehavingPlanner : public og::RRTConnect {
 public:
  MisbehavingPlanner(const ob::SpaceInformationPtr& si, Misdeed misdeed, const char* name)
      : RRTConnect(si), misdeed_(misdeed) {
    setName(name);
  }

  ob::PlannerStatus solve(const ob::PlannerTerminationCondition&) override {
    checkValidity();
    switch (misdeed_) {
      case Misdeed::Throw:
        throw std::runtime_error("a plugin's own failure");
      case Misdeed::Fail:
        return ob::PlannerStatus::TIMEOUT;
      case Misdeed::NoPath:
        return ob::PlannerStatus::EXACT_SOLUTION;
      case Misdeed::Slow:
        std::this_thread::sleep_for(std::chrono::seconds(3));
        return ob::PlannerStatus::TIMEOUT;
      case Misdeed::Hang:
        while (true) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      default:
        break;
    }
    const ob::State* start = pdef_->getStartState(0);
    const ob::State* goal = pdef_->getGoal()->as<ob::GoalState>()->getState();
    auto path = std::make_shared<og::PathGeometric>(si_, start, goal);
    ob::State* middle = si_->allocState();
    si_->getStateSpace()->interpolate(start, goal, 0.5, middle);
    double* v = middle->as<ob::RealVectorStateSpace::StateType>()->values;
    if (misdeed_ == Misdeed::NanPath) v[1] = std::nan("");
    if (misdeed_ == Misdeed::WrongStart) {
      ob::State* off = si_->cloneState(start);
      off->as<ob::RealVectorStateSpace::StateType>()->values[0] += 5.0;
      path = std::make_shared<og::PathGeometric>(si_, off, goal);
      si_->freeState(off);
    } else {
      path = std::make_shared<og::PathGeometric>(si_, start, middle);
      path->append(goal);
    }
    si_->freeState(middle);
    pdef_->addSolutionPath(path, false, 0.0, getName());
    return ob::PlannerStatus::EXACT_SOLUTION;
  }

 private:
  Misdeed misdeed_;
};

mavplan::PluginManifest makeManifest() {
  mavplan::PluginManifest manifest;
  manifest.library = "mavplan test plugin (misbehaving planners)";
  auto add = [&](const char* type, Misdeed misdeed, const char* description) {
    mavplan::PluginClass planner;
    planner.kind = mavplan::PluginKind::Planner;
    planner.type = type;
    planner.description = description;
    planner.make_planner = [misdeed, type](const ob::SpaceInformationPtr& si,
                                           const mavplan::PlanningContext&) {
      return std::make_shared<MisbehavingPlanner>(si, misdeed, type);
    };
    manifest.classes.push_back(std::move(planner));
  };
  add("test::ThrowPlanner", Misdeed::Throw, "solve() throws");
  add("test::NanPathPlanner", Misdeed::NanPath, "an exact path with a NaN waypoint");
  add("test::StraightPlanner", Misdeed::Straight, "an exact straight line start -> goal, through anything");
  add("test::WrongStartPlanner", Misdeed::WrongStart, "an exact path starting 5 m off the start");
  add("test::NoPathPlanner", Misdeed::NoPath, "an exact solution without a path");
  add("test::FailPlanner", Misdeed::Fail, "never solves");
  add("test::SlowPlanner", Misdeed::Slow, "ignores its termination condition for 3 s");
  add("test::HangPlanner", Misdeed::Hang, "ignores its termination condition for good");
  return manifest;
}

}  // namespace

MAVPLAN_DECLARE_PLUGIN(makeManifest)

#pragma once
// The stock registry (config/planners.yaml), loaded once per test process, OMPL's chatter off.
#include <mavplan/registry.hpp>

#include <ompl/util/Console.h>

#include "test_helpers.hpp"

namespace mavplan::test {

inline const PlannerRegistry& stockRegistry() {
  static const PlannerRegistry r = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    return PlannerRegistry::fromFile(sourceConfig("planners.yaml"));
  }();
  return r;
}

}  // namespace mavplan::test

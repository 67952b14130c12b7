#pragma once
// Optional interface a planner plugin may implement (alongside ompl::base::Planner) to explain
// a failure in words: OMPL's PlannerStatus says only "Timeout" or "Aborted". plan() reports
// the reason in PlanResult::message when the planner implements it.
#include <string>

namespace mavplan {

class PlannerReport {
 public:
  virtual ~PlannerReport();
  // Why the last solve() failed ("expansion limit of 1000000 reached after ..."), or "".
  virtual std::string failureReason() const = 0;
};

}  // namespace mavplan

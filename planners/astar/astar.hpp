#pragma once
// A* (g + h) over the voxel lattice of the world: nodes at voxel centres, 26-connected, no
// corner cutting, every returned edge swept-volume checked. Optimal over the lattice graph of
// valid edges, which is not the continuous-space optimum (see README.md).
//
// Unlike the sampling planners it is deterministic and complete on the lattice: when it fails,
// failureReason() says whether the goal is unreachable at this resolution or a limit was hit.
#include <mavplan/planner_report.hpp>
#include <mavplan/planning_context.hpp>

#include <ompl/base/Planner.h>
#include <ompl/geometric/PathGeometric.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace mavplan {

class AStar : public ompl::base::Planner, public PlannerReport {
 public:
  AStar(const ompl::base::SpaceInformationPtr& si, const PlanningContext& context);

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void setup() override;
  // The last solution path only (A* keeps no roadmap worth exporting).
  void getPlannerData(ompl::base::PlannerData& data) const override;
  std::string failureReason() const override { return failure_reason_; }

  // Lattice spacing; 0 uses the world's resolution_m().
  void setResolution(double resolution_m) { resolution_m_ = resolution_m; }
  double getResolution() const { return resolution_m_; }
  void setMaxExpansions(unsigned long n) { max_expansions_ = n; }
  unsigned long getMaxExpansions() const { return max_expansions_; }

  // Counters of the last solve() (also progress properties).
  std::uint64_t expansions() const { return expansions_; }
  std::uint64_t edgeChecks() const { return edge_checks_; }

 private:
  ompl::base::PlannerStatus fail(ompl::base::PlannerStatus::StatusType status, std::string reason);

  PlanningContext context_;
  double resolution_m_ = 0.0;
  unsigned long max_expansions_ = 5'000'000;
  // Atomic: progress properties may be read from another thread while solve() runs.
  std::atomic<std::uint64_t> expansions_{0};
  std::atomic<std::uint64_t> edge_checks_{0};
  std::string failure_reason_;
  std::shared_ptr<ompl::geometric::PathGeometric> solution_;  // owns the states getPlannerData hands out
};

}  // namespace mavplan

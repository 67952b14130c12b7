#pragma once
// GreedyRRT: an RRT that tries to connect every new vertex straight to the goal. A planner
// mavplan does not ship, written against OMPL's planner API (ompl::base::Planner) only.
//
// Each iteration draws one sample from the space's sampler (so a configured mavplan sampler
// plugin shapes the tree), steers the nearest vertex up to `range` towards it, and, if the new
// vertex is within `connect_range` of the goal, checks the straight motion to the goal. In open
// spaces this finds a path after a handful of samples; in cluttered ones the connection checks
// are the price. Not optimising: it returns the first path it finds.
#include <ompl/base/Planner.h>
#include <ompl/datastructures/NearestNeighbors.h>

#include <memory>

namespace example {

class GreedyRRT : public ompl::base::Planner {
 public:
  explicit GreedyRRT(const ompl::base::SpaceInformationPtr& si);
  ~GreedyRRT() override;

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void setup() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  // Maximum length of one tree edge (0: OMPL's default, 20 % of the space's extent).
  void setRange(double range) { range_ = range; }
  double getRange() const { return range_; }
  // Maximum distance from a new vertex to the goal for trying the straight connection
  // (0: always try).
  void setConnectRange(double range) { connect_range_ = range; }
  double getConnectRange() const { return connect_range_; }

 private:
  struct Motion {
    ompl::base::State* state = nullptr;
    Motion* parent = nullptr;
  };

  Motion* addMotion(const ompl::base::State* state, Motion* parent);
  void freeMemory();

  ompl::base::StateSamplerPtr sampler_;
  std::shared_ptr<ompl::NearestNeighbors<Motion*>> tree_;
  double range_ = 0.0;
  double connect_range_ = 0.0;
};

}  // namespace example

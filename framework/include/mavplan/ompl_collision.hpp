#pragma once
// OMPL glue: a 3-D real vector space over the world bounds whose state validity and motion
// validity are answered by an ObstacleQuery for a given robot body.
#include <mavplan/obstacle_query.hpp>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>

namespace mavplan {

Vec3 toVec3(const ompl::base::State* state);
void fromVec3(const Vec3& p, ompl::base::State* state);

class ObstacleValidityChecker : public ompl::base::StateValidityChecker {
 public:
  ObstacleValidityChecker(const ompl::base::SpaceInformationPtr& si, ObstacleQueryPtr obstacles,
                          const RobotBody& body);
  bool isValid(const ompl::base::State* state) const override;
  double clearance(const ompl::base::State* state) const override;

 private:
  ObstacleQueryPtr obstacles_;
  RobotBody body_;
};

// Checks the whole swept volume of each motion via ObstacleQuery::isSegmentFree instead of
// OMPL's discrete check points, so thin obstacles between check points are never missed.
class SweptMotionValidator : public ompl::base::MotionValidator {
 public:
  SweptMotionValidator(const ompl::base::SpaceInformationPtr& si, ObstacleQueryPtr obstacles,
                       const RobotBody& body);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  // Bisects for the last valid fraction to within the world resolution.
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;

 private:
  ObstacleQueryPtr obstacles_;
  RobotBody body_;
};

// A set-up SpaceInformation over `bounds` with the two checkers above.
ompl::base::SpaceInformationPtr makeSpaceInformation(const Aabb& bounds, ObstacleQueryPtr obstacles,
                                                     const RobotBody& body);

}  // namespace mavplan

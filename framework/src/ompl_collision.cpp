#include <mavplan/ompl_collision.hpp>

#include <ompl/base/spaces/RealVectorStateSpace.h>

#include <algorithm>
#include <stdexcept>

namespace mavplan {

namespace ob = ompl::base;

Vec3 toVec3(const ob::State* state) {
  const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  return Vec3(v[0], v[1], v[2]);
}

void fromVec3(const Vec3& p, ob::State* state) {
  double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
  v[0] = p.x();
  v[1] = p.y();
  v[2] = p.z();
}

ObstacleValidityChecker::ObstacleValidityChecker(const ob::SpaceInformationPtr& si,
                                                 ObstacleQueryPtr obstacles, const RobotBody& body)
    : ob::StateValidityChecker(si), obstacles_(std::move(obstacles)), body_(body) {
  if (!obstacles_) throw std::invalid_argument("ObstacleValidityChecker: null obstacles");
  specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
}

bool ObstacleValidityChecker::isValid(const ob::State* state) const {
  return si_->satisfiesBounds(state) && obstacles_->isFree(toVec3(state), body_);
}

double ObstacleValidityChecker::clearance(const ob::State* state) const {
  return obstacles_->clearance(toVec3(state), body_);
}

SweptMotionValidator::SweptMotionValidator(const ob::SpaceInformationPtr& si, ObstacleQueryPtr obstacles,
                                           const RobotBody& body)
    : ob::MotionValidator(si), obstacles_(std::move(obstacles)), body_(body) {
  if (!obstacles_) throw std::invalid_argument("SweptMotionValidator: null obstacles");
}

// As in OMPL's DiscreteMotionValidator, s1 is assumed valid. The bounds are a box, so with s1
// inside, the whole segment is inside exactly when s2 is.
bool SweptMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  const bool ok = si_->satisfiesBounds(s2) && obstacles_->isSegmentFree(toVec3(s1), toVec3(s2), body_);
  if (ok)
    ++valid_;
  else
    ++invalid_;
  return ok;
}

bool SweptMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                       std::pair<ob::State*, double>& last_valid) const {
  if (checkMotion(s1, s2)) return true;  // counts the motion as valid or invalid

  // Bisect for the largest fraction t with [s1, s(t)] free. Invariant: [s1, s(lo)] is free (s1
  // is assumed valid) and [s1, s(hi)] is not; only the new piece [s(lo), s(mid)] is checked.
  const Vec3 a = toVec3(s1);
  const Vec3 d = toVec3(s2) - a;
  const double length = d.norm();
  const double tolerance = std::max(obstacles_->resolution_m() / 4.0, 1e-9);
  ob::State* probe = si_->allocState();
  double lo = 0.0, hi = 1.0;
  while ((hi - lo) * length > tolerance) {
    const double mid = 0.5 * (lo + hi);
    fromVec3(a + mid * d, probe);
    const bool free =
        si_->satisfiesBounds(probe) && obstacles_->isSegmentFree(a + lo * d, a + mid * d, body_);
    (free ? lo : hi) = mid;
  }
  si_->freeState(probe);

  last_valid.second = lo;
  if (last_valid.first != nullptr) si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
  return false;
}

ob::SpaceInformationPtr makeSpaceInformation(const Aabb& bounds, ObstacleQueryPtr obstacles,
                                             const RobotBody& body) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds b(3);
  for (int i = 0; i < 3; ++i) {
    b.setLow(i, bounds.min[i]);
    b.setHigh(i, bounds.max[i]);
  }
  space->setBounds(b);       // OMPL checks low < high and throws otherwise
  obstacles->prepare(body);  // per-body structures now, not in the first timed query
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<ObstacleValidityChecker>(si, obstacles, body));
  si->setMotionValidator(std::make_shared<SweptMotionValidator>(si, obstacles, body));
  si->setup();
  return si;
}

}  // namespace mavplan

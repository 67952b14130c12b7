#pragma once
// Ground-truth contact between the vehicle body (a sphere) and every obstacle of a World:
// the ground, static primitives and moving obstacles at the current time. Plain value type.
#include <mavplan/drone.hpp>
#include <mavplan/sim/world.hpp>
#include <mavplan/simulation_truth.hpp>

#include <vector>

namespace mavplan::sim {

class CollisionMonitor {
 public:
  CollisionMonitor(const World& world, double body_radius_m);

  // Checks the body centred at `position` at simulated time `t_s`. A collision is counted each
  // time the body enters an obstacle it was not touching at the previous update (one per
  // obstacle per entry). `include_ground` false skips the ground (take-off and landing touch
  // it on purpose). Returns the current clearance (body surface to nearest obstacle, < 0 when
  // penetrating).
  double update(const Vec3& position, double t_s, bool include_ground = true);

  // Clearance of the body at `position` at `t_s`, without recording anything.
  double clearance(const Vec3& position, double t_s, bool include_ground = true) const;

  const GroundTruth& truth() const { return truth_; }

 private:
  std::string obstacleName(std::size_t index) const;  // in_contact_ index -> GroundTruth::Contact name
  World world_;
  double radius_m_;
  std::vector<char> in_contact_;  // ground, then static, then moving obstacles
  GroundTruth truth_;
};

}  // namespace mavplan::sim

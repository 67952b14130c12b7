#pragma once
// The same obstacles twice: in FclWorld (what planners and smoothing check) and in the
// independent analytic oracle (what tests check them against).
#include <mavplan/world.hpp>

#include "analytic_world.hpp"

#include <memory>

namespace mavplan::test {

struct Scene {
  explicit Scene(const Aabb& b = Aabb{Vec3::Zero(), Vec3::Constant(10)})
      : world(std::make_shared<FclWorld>(0.1)), bounds(b) {
    truth.bounds = b;
  }
  void addBox(const Vec3& c, const Vec3& s) {
    world->addBox(c, s);
    truth.addBox(c, s);
  }
  void addSphere(const Vec3& c, double r) {
    world->addSphere(c, r);
    truth.addSphere(c, r);
  }
  void addCylinder(const Vec3& c, double r, double h) {
    world->addCylinder(c, r, h);
    truth.addCylinder(c, r, h);
  }
  std::shared_ptr<FclWorld> world;
  AnalyticWorld truth;
  Aabb bounds;
};

}  // namespace mavplan::test

// The closed-form body-vs-voxel tests the voxel map backends use (plugins/map_common) against
// FCL (through FclWorld, a single box obstacle) and against brute-force sampling.
#include <mavplan/world.hpp>

#include <gtest/gtest.h>

#include <random>

#include <mavplan/voxel_geometry.hpp>

using namespace mavplan;
using namespace mavplan::maps;

namespace {

constexpr double kHalf = 0.1;  // a 0.2 m voxel

TEST(VoxelGeometry, SegmentBoxDistanceMatchesDenseSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  const Vec3 lo = Vec3::Constant(-kHalf), hi = Vec3::Constant(kHalf);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    double sampled = 1e9;
    for (int k = 0; k <= 4000; ++k)
      sampled = std::min(sampled, sqDistPointAabb(a + (b - a) * (k / 4000.0), lo, hi));
    const double exact = sqDistSegmentAabb(a, b, lo, hi);
    ASSERT_LE(exact, sampled + 1e-12);                        // never above any sample
    ASSERT_NEAR(std::sqrt(exact), std::sqrt(sampled), 1e-3);  // and as low as the samples go
  }
  EXPECT_DOUBLE_EQ(sqDistSegmentAabb(Vec3(-1, 0, 0), Vec3(1, 0, 0), lo, hi), 0.0);  // through it
  EXPECT_NEAR(sqDistSegmentAabb(Vec3(-1, 0.3, 0), Vec3(1, 0.3, 0), lo, hi), 0.04, 1e-12);
}

TEST(VoxelGeometry, SphereCapsuleAndBoxAgreeWithFcl) {
  const Vec3 c(0.3, -0.1, 0.5);
  FclWorld world(0.2);
  world.addBox(c, Vec3::Constant(2 * kHalf));
  const VoxelBox v = voxelBox(c, kHalf);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.7, 0.7), ur(0.02, 0.5);
  int hits = 0, misses = 0;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p = c + Vec3(u(rng), u(rng), u(rng)), q = c + Vec3(u(rng), u(rng), u(rng));
    const double r = ur(rng);
    // Skip near-ties: FCL's GJK decides those within its tolerance either way.
    if (std::abs(std::sqrt(sqDistPointAabb(p, v.lo, v.hi)) - r) > 1e-4) {
      const bool hit = sphereHitsVoxel(p, r, c, kHalf);
      ASSERT_EQ(!hit, world.isFree(p, RobotBody::sphere(r))) << p.transpose() << " r " << r;
      (hit ? hits : misses)++;
    }
    if (std::abs(std::sqrt(sqDistSegmentAabb(p, q, v.lo, v.hi)) - r) > 1e-4) {
      ASSERT_EQ(!capsuleHitsVoxel(p, q, r, c, kHalf), world.isSegmentFree(p, q, RobotBody::sphere(r)))
          << p.transpose() << " -> " << q.transpose() << " r " << r;
    }
    const Vec3 size(2 * ur(rng), 2 * ur(rng), 2 * ur(rng));
    const Vec3 gap = ((p - c).cwiseAbs() - 0.5 * size - Vec3::Constant(kHalf));
    if (gap.cwiseAbs().minCoeff() > 1e-6) {
      ASSERT_EQ(!boxHitsVoxel(p, 0.5 * size, c, kHalf), world.isFree(p, RobotBody::box(size)))
          << p.transpose();
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_GT(misses, 100);
}

}  // namespace

// mavplan_collision_bench: isFree, 1 m isSegmentFree and nearest-obstacle queries on one world,
// the voxel grid collider against FCL's OcTree checks on the same voxels, side by side in one
// process (Google Benchmark); and the one-off build of the grid's distance field.
//   mavplan_collision_bench PROBLEM.yaml [--benchmark_repetitions=5 ...]
// The queries are 4,096 fixed random points / 1 m segments inside the world bounds (seed 1);
// each benchmark cycles through them, so the figure is the mean over free and blocked queries.
#include <mavplan/errors.hpp>
#include <mavplan/world_loader.hpp>

#include <benchmark/benchmark.h>

#include <iostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace mavplan;

struct Fixture {
  LoadedWorld grid, fcl;
  std::vector<Vec3> points, ends;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// One query per iteration, cycling through the fixed points (and 1 m ends for segments).
void queries(benchmark::State& state, VoxelCollision mode, RobotBody body, bool segments) {
  const Fixture& f = fixture();
  const FclWorld& world = mode == VoxelCollision::Grid ? *f.grid.obstacles : *f.fcl.obstacles;
  world.prepare(body);
  std::size_t i = 0, free = 0;
  for (auto _ : state) {
    const bool ok =
        segments ? world.isSegmentFree(f.points[i], f.ends[i], body) : world.isFree(f.points[i], body);
    benchmark::DoNotOptimize(ok);
    free += ok;
    i = (i + 1) & 4095;
  }
  state.counters["free_fraction"] = static_cast<double>(free) / static_cast<double>(state.iterations());
}

// nearestObstacle (exact), or roughNearestObstacle within the distance field's bound.
void nearest(benchmark::State& state, VoxelCollision mode, bool rough) {
  const Fixture& f = fixture();
  const FclWorld& world = mode == VoxelCollision::Grid ? *f.grid.obstacles : *f.fcl.obstacles;
  const double slack = 2.6 * world.resolution_m();
  (void)world.roughNearestObstacle(f.points[0], slack);  // builds the field outside the loop
  std::size_t i = 0;
  for (auto _ : state) {
    const auto n =
        rough ? world.roughNearestObstacle(f.points[i], slack) : world.nearestObstacle(f.points[i]);
    benchmark::DoNotOptimize(n);
    i = (i + 1) & 4095;
  }
}

// The first roughNearestObstacle on a freshly loaded world: the feature transform's build.
void fieldBuild(benchmark::State& state, const std::string& problem_file) {
  for (auto _ : state) {
    state.PauseTiming();
    const LoadedWorld world = loadProblem(problem_file).world;
    world.obstacles->isFree(fixture().points[0], RobotBody::sphere(0.0));  // the grid, not the field
    state.ResumeTiming();
    benchmark::DoNotOptimize(world.obstacles->roughNearestObstacle(fixture().points[0], 1.0));
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (argc != 2) {
    std::cerr << "usage: mavplan_collision_bench PROBLEM.yaml [Google Benchmark flags]\n";
    return 2;
  }
  Fixture& f = fixture();
  PlanningProblem problem;
  try {
    problem = loadProblem(argv[1]);
    f.grid = problem.world;
    f.fcl = loadProblem(argv[1]).world;
  } catch (const std::exception& e) {
    std::cerr << "mavplan_collision_bench: " << e.what() << "\n";
    return 2;
  }
  f.fcl.obstacles->setVoxelCollision(VoxelCollision::Fcl);
  std::mt19937 rng(1);
  const Aabb& b = problem.world.bounds;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 4096; ++i) {
    const Vec3 p = b.min + (b.max - b.min).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
    f.points.push_back(p);
    f.ends.push_back(p + Vec3(n(rng), n(rng), n(rng)).normalized());  // 1 m away
  }
  const RobotBody sphere = RobotBody::sphere(0.3), robot = problem.robot;
  // The 1 m sphere is the trajectory-aware sampler's default trigger ball.
  std::vector<std::pair<std::string, RobotBody>> bodies = {{"sphere_0.3", sphere},
                                                           {"sphere_1.0", RobotBody::sphere(1.0)}};
  if (robot.shape == RobotBody::Shape::Box) bodies.emplace_back("problem_box", robot);
  for (const auto& [name, body] : bodies)
    for (const bool segments : {false, true})
      for (const VoxelCollision mode : {VoxelCollision::Grid, VoxelCollision::Fcl})
        benchmark::RegisterBenchmark(((segments ? "isSegmentFree_1m/" : "isFree/") + name +
                                      (mode == VoxelCollision::Grid ? "/grid" : "/fcl"))
                                         .c_str(),
                                     queries, mode, body, segments);
  for (const bool rough : {false, true})
    for (const VoxelCollision mode : {VoxelCollision::Grid, VoxelCollision::Fcl})
      if (!(rough && mode == VoxelCollision::Fcl))  // FCL keeps no field
        benchmark::RegisterBenchmark(((rough ? "roughNearestObstacle/" : "nearestObstacle/") +
                                      std::string(mode == VoxelCollision::Grid ? "grid" : "fcl"))
                                         .c_str(),
                                     nearest, mode, rough);
  benchmark::RegisterBenchmark("distanceFieldBuild/grid", fieldBuild, std::string(argv[1]))
      ->Unit(benchmark::kMillisecond)
      ->Iterations(3);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

// mavplan_sim_bench: times full lidar scans (and the per-scan moving-obstacle update).
//
//   mavplan_sim_bench [WORLD.yaml] [--scans N] [--seed N] [--azimuth-resolution DEG]
//
// Without a world file it builds a 500-tree forest (50 x 20 m, 0.5 trees/m^2, trunks 0.1-0.3 m,
// 4-10 m tall) with 5 moving spheres, and scans from inside it at 2 m altitude.
#include <mavplan/errors.hpp>
#include <mavplan/sim/lidar.hpp>
#include <mavplan/sim/world.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <time.h>

using namespace mavplan;
using namespace mavplan::sim;

namespace {
// CPU time of this thread: unlike wall time, not inflated when other processes share the cores.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

World defaultForest(std::uint64_t seed) {
  World w;
  w.bounds = {Vec3(-5, -15, 0), Vec3(55, 15, 12)};
  ForestSpec f;
  f.min_x = 0;
  f.max_x = 50;
  f.min_y = -10;
  f.max_y = 10;
  f.density_per_m2 = 0.5;
  f.min_radius_m = 0.1;
  f.max_radius_m = 0.3;
  f.min_height_m = 4;
  f.max_height_m = 10;
  f.keep_out = {{25, 0, 1.5}};
  w.static_obstacles = generateForest(f, seed);
  for (int i = 0; i < 5; ++i) {
    MovingObstacle m;
    m.shape.type = Shape::Type::Sphere;
    m.shape.radius_m = 0.5;
    m.motion.pattern = Motion::Pattern::Line;
    m.motion.points = {Vec3(20 + 2 * i, -8, 2), Vec3(20 + 2 * i, 8, 2)};
    m.motion.speed_mps = 1.0 + i;
    w.moving_obstacles.push_back(m);
  }
  return w;
}
}  // namespace

int main(int argc, char** argv) {
  std::string world_file;
  int scans = 200;
  std::uint64_t seed = 1;
  LidarConfig config;
  config.range_noise_m = 0.02;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "mavplan_sim_bench: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scans")
      scans = std::max(1, std::atoi(value().c_str()));
    else if (a == "--seed")
      seed = std::strtoull(value().c_str(), nullptr, 10);
    else if (a == "--azimuth-resolution")
      config.azimuth_resolution_deg = std::atof(value().c_str());
    else if (a == "-h" || a == "--help") {
      std::cout
          << "usage: mavplan_sim_bench [WORLD.yaml] [--scans N] [--seed N] [--azimuth-resolution DEG]\n";
      return 0;
    } else
      world_file = a;
  }
  try {
    const World world = world_file.empty() ? defaultForest(seed) : loadWorldFile(world_file, seed);
    const auto t_build = std::chrono::steady_clock::now();
    Lidar lidar(world, config, seed);
    const double build_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_build).count();
    Pose pose;
    pose.position = world_file.empty() ? Vec3(25, 0, 2)
                                       : Vec3(0.5 * (world.bounds.min + world.bounds.max).x(),
                                              0.5 * (world.bounds.min + world.bounds.max).y(), 2.0);
    std::vector<double> scan_ms, scan_cpu_ms, update_ms;
    std::size_t points = 0;
    for (int s = 0; s < scans; ++s) {
      const auto t0 = std::chrono::steady_clock::now();
      lidar.setTime(0.1 * s);
      const auto t1 = std::chrono::steady_clock::now();
      const double cpu0 = threadCpuMs();
      const PointCloud cloud = lidar.scan(pose, 0.1 * s);
      scan_cpu_ms.push_back(threadCpuMs() - cpu0);
      const auto t2 = std::chrono::steady_clock::now();
      points += cloud.points.size();
      update_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      scan_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    auto stats = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      double sum = 0;
      for (double x : v) sum += x;
      char buf[160];
      std::snprintf(buf, sizeof buf, "mean %.3f  p50 %.3f  p99 %.3f  max %.3f ms", sum / v.size(),
                    v[v.size() / 2], v[std::min(v.size() - 1, std::size_t(0.99 * v.size()))], v.back());
      return std::string(buf);
    };
    std::cout << "world: " << (world_file.empty() ? "built-in 500-tree forest" : world_file) << ": "
              << world.static_obstacles.size() << " static, " << world.moving_obstacles.size() << " moving\n"
              << "scene build: " << build_ms << " ms\n"
              << "rays per scan: " << lidar.raysPerScan() << " (" << lidar.config().rings << " rings x "
              << lidar.azimuthCount() << " azimuths), mean returns " << points / scans << "\n"
              << "scan wall (" << scans << "x): " << stats(scan_ms) << "\n"
              << "scan thread CPU: " << stats(scan_cpu_ms) << "\n"
              << "moving-obstacle update: " << stats(update_ms) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "mavplan_sim_bench: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

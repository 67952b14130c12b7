// The textbook OMPL setup, as a reference for mavplan's planning times (docs/bench/voxel).
//
// What a user would write without mavplan, on the same problem files: the world rasterised once
// into an occupancy grid on the planning lattice (anchored at the bounds' min corner), dilated
// once by the robot body (the cells whose centre puts the body on an occupied cell), a state
// validity checker that reads one cell, OMPL's DiscreteMotionValidator checking states one voxel
// apart, stock planners with default parameters, and a plain binary-heap A* on the 26-connected
// lattice (no corner cutting). Nothing here uses mavplan's collision code: it is the baseline.
// Its motion checks can miss obstacles between check points and its dilation is exact only at
// cell centres; mavplan's are exact (docs/collision.md), which is what the comparison prices.
//
//   mavplan_textbook_ompl [--runs N] [--time-limit S] [--planners a,b] [--seed K] [--process-per-run]
//                         --out F.csv P.yaml...
// Planners: rrtconnect, rrtstar, bitstar, astar. Each (problem, planner) gets one untimed warm-up
// solve, then N timed runs to the first exact solution or the time limit. With
// --process-per-run each timed run is instead a child process forked after loading, which
// solves once untimed and then once timed: the way `mavplan bench` runs (a fresh process per
// run, one warm-up solve), so the two can be compared that way too.
#include <malloc.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>
#include <ompl/base/DiscreteMotionValidator.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <queue>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;
namespace fs = std::filesystem;
using V3 = Eigen::Vector3d;

namespace {

struct Body {
  bool sphere = true;
  double radius = 0.3;
  V3 half = V3::Constant(0.3);
};

// Occupancy and its dilation on the lattice: cell (i, j, k) is centred at min + (i + 0.5) r.
struct Grid {
  V3 min, max;
  double r = 0.1;
  int n[3] = {0, 0, 0};
  std::vector<unsigned char> occupied, blocked;
  std::size_t index(int i, int j, int k) const { return (static_cast<std::size_t>(k) * n[1] + j) * n[0] + i; }
  V3 centre(int i, int j, int k) const { return min + (V3(i, j, k).array() + 0.5).matrix() * r; }
  bool cellOf(const V3& p, int c[3]) const {
    for (int a = 0; a < 3; ++a) {
      c[a] = static_cast<int>(std::floor((p[a] - min[a]) / r));
      if (c[a] < 0 || c[a] >= n[a]) return false;
    }
    return true;
  }
  bool freeAt(const V3& p) const {
    int c[3];
    return cellOf(p, c) && !blocked[index(c[0], c[1], c[2])];
  }
  // Marks every cell whose box meets the axis-aligned box [lo, hi].
  void markBox(const V3& lo, const V3& hi) {
    int a[3], b[3];
    for (int d = 0; d < 3; ++d) {
      a[d] = std::max(0, static_cast<int>(std::floor((lo[d] - min[d]) / r)));
      b[d] = std::min(n[d] - 1, static_cast<int>(std::floor((hi[d] - min[d]) / r)));
    }
    for (int k = a[2]; k <= b[2]; ++k)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int i = a[0]; i <= b[0]; ++i) occupied[index(i, j, k)] = 1;
  }
};

// The configuration-space grid: a cell is blocked when the body at its centre overlaps an
// occupied cell (a stencil of offsets applied to every occupied cell, once).
void dilate(Grid& g, const Body& body) {
  std::vector<std::array<int, 3>> stencil;
  const int reach[3] = {static_cast<int>(std::ceil((body.sphere ? body.radius : body.half[0]) / g.r + 0.5)),
                        static_cast<int>(std::ceil((body.sphere ? body.radius : body.half[1]) / g.r + 0.5)),
                        static_cast<int>(std::ceil((body.sphere ? body.radius : body.half[2]) / g.r + 0.5))};
  for (int dz = -reach[2]; dz <= reach[2]; ++dz)
    for (int dy = -reach[1]; dy <= reach[1]; ++dy)
      for (int dx = -reach[0]; dx <= reach[0]; ++dx) {
        const int d[3] = {dx, dy, dz};
        bool hit = true;
        if (body.sphere) {
          // Distance from the cell centre to the other cell's box, against the radius.
          double s = 0.0;
          for (int a = 0; a < 3; ++a) {
            const double v = std::max(0.0, std::abs(d[a]) * g.r - 0.5 * g.r);
            s += v * v;
          }
          hit = s < body.radius * body.radius;
        } else {
          for (int a = 0; a < 3; ++a) hit = hit && std::abs(d[a]) * g.r < body.half[a] + 0.5 * g.r;
        }
        if (hit) stencil.push_back({dx, dy, dz});
      }
  g.blocked.assign(g.occupied.size(), 0);
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        if (!g.occupied[g.index(i, j, k)]) continue;
        for (const auto& s : stencil) {
          const int x = i + s[0], y = j + s[1], z = k + s[2];
          if (x < 0 || y < 0 || z < 0 || x >= g.n[0] || y >= g.n[1] || z >= g.n[2]) continue;
          g.blocked[g.index(x, y, z)] = 1;
        }
      }
}

V3 vec(const YAML::Node& n) { return V3(n[0].as<double>(), n[1].as<double>(), n[2].as<double>()); }

struct Problem {
  std::string name;
  Grid grid;
  Body body;
  V3 start, goal;
};

Problem load(const std::string& path) {
  const YAML::Node root = YAML::LoadFile(path);
  YAML::Node world = root["world"];
  fs::path base = fs::path(path).parent_path();
  if (world.IsScalar()) {
    const fs::path file = base / world.as<std::string>();
    world = YAML::LoadFile(file.string());
    base = file.parent_path();
  }
  Problem p;
  p.name = fs::path(path).stem().string();
  Grid& g = p.grid;
  g.min = vec(world["bounds"]["min"]);
  g.max = vec(world["bounds"]["max"]);
  std::unique_ptr<octomap::OcTree> tree;
  if (world["octomap"]) {
    const std::string file = (base / world["octomap"].as<std::string>()).string();
    if (fs::path(file).extension() == ".bt") {
      tree = std::make_unique<octomap::OcTree>(0.1);  // readBinary takes the file's resolution
      if (!tree->readBinary(file)) tree.reset();
    } else {
      tree.reset(dynamic_cast<octomap::OcTree*>(octomap::AbstractOcTree::read(file)));
    }
    if (!tree) throw std::runtime_error("cannot read OctoMap " + file);
  }
  g.r = world["resolution_m"] ? world["resolution_m"].as<double>() : tree ? tree->getResolution() : 0.1;
  for (int a = 0; a < 3; ++a) g.n[a] = static_cast<int>(std::ceil((g.max[a] - g.min[a]) / g.r - 1e-9));
  g.occupied.assign(static_cast<std::size_t>(g.n[0]) * g.n[1] * g.n[2], 0);
  if (tree) {
    const double shrink = 1e-9;  // a leaf's faces lie on cell borders: do not mark the neighbours
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      if (!tree->isNodeOccupied(*it)) continue;
      const double h = 0.5 * it.getSize() - shrink;
      const V3 c(it.getX(), it.getY(), it.getZ());
      g.markBox(c.array() - h, c.array() + h);
    }
  }
  if (world["obstacles"])
    for (const auto& o : world["obstacles"]) {
      const std::string type = o["type"].as<std::string>();
      const V3 c = vec(o["center"]);
      if (type == "box") {
        const V3 h = 0.5 * vec(o["size"]);
        g.markBox(c - h, c + h);
      } else {
        // Spheres and vertical cylinders: the cells whose box comes within the radius.
        const double rad = o["radius"].as<double>();
        const double hz = type == "cylinder" ? 0.5 * o["height"].as<double>() : rad;
        for (int k = 0; k < g.n[2]; ++k)
          for (int j = 0; j < g.n[1]; ++j)
            for (int i = 0; i < g.n[0]; ++i) {
              const V3 q = g.centre(i, j, k);
              const V3 gap = ((q - c).cwiseAbs().array() - 0.5 * g.r).max(0.0).matrix();
              const bool in = type == "cylinder" ? gap.head<2>().squaredNorm() <= rad * rad && gap.z() <= hz
                                                 : gap.squaredNorm() <= rad * rad;
              if (in) g.occupied[g.index(i, j, k)] = 1;
            }
      }
    }
  if (root["robot"] && root["robot"]["shape"] && root["robot"]["shape"].as<std::string>() == "box") {
    p.body.sphere = false;
    p.body.half = 0.5 * vec(root["robot"]["size_m"]);
  } else {
    p.body.radius = root["robot"] ? root["robot"]["radius_m"].as<double>() : 0.3;
  }
  p.start = vec(root["start"]);
  p.goal = vec(root["goal"]);
  dilate(g, p.body);
  return p;
}

// Plain A*: binary heap (std::priority_queue) with lazy deletion, Euclidean heuristic, 26
// neighbours, a diagonal move only when its whole bounding cube of cells is free.
struct AStarResult {
  bool solved = false;
  double length = 0.0;
};

AStarResult astar(const Grid& g, const V3& start, const V3& goal) {
  int s[3], t[3];
  AStarResult out;
  if (!g.cellOf(start, s) || !g.cellOf(goal, t)) return out;
  const std::size_t n = g.blocked.size();
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<unsigned char> closed(n, 0);
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const std::size_t si = g.index(s[0], s[1], s[2]), ti = g.index(t[0], t[1], t[2]);
  if (g.blocked[si] || g.blocked[ti]) return out;
  auto h = [&](int i, int j, int k) {
    return std::sqrt(double((i - t[0]) * (i - t[0]) + (j - t[1]) * (j - t[1]) + (k - t[2]) * (k - t[2]))) *
           g.r;
  };
  cost[si] = 0.0;
  open.emplace(h(s[0], s[1], s[2]), si);
  while (!open.empty()) {
    const std::size_t c = open.top().second;
    open.pop();
    if (closed[c]) continue;
    closed[c] = 1;
    if (c == ti) {
      out.solved = true;
      out.length =
          cost[c] + (start - g.centre(s[0], s[1], s[2])).norm() + (goal - g.centre(t[0], t[1], t[2])).norm();
      return out;
    }
    const int i = static_cast<int>(c % g.n[0]), j = static_cast<int>((c / g.n[0]) % g.n[1]),
              k = static_cast<int>(c / (static_cast<std::size_t>(g.n[0]) * g.n[1]));
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          const int x = i + dx, y = j + dy, z = k + dz;
          if (x < 0 || y < 0 || z < 0 || x >= g.n[0] || y >= g.n[1] || z >= g.n[2]) continue;
          bool ok = true;  // no corner cutting: every cell of the move's bounding cube is free
          for (int cz = std::min(k, z); ok && cz <= std::max(k, z); ++cz)
            for (int cy = std::min(j, y); ok && cy <= std::max(j, y); ++cy)
              for (int cx = std::min(i, x); ok && cx <= std::max(i, x); ++cx)
                ok = !g.blocked[g.index(cx, cy, cz)];
          if (!ok) continue;
          const std::size_t m = g.index(x, y, z);
          const double next = cost[c] + std::sqrt(double(dx * dx + dy * dy + dz * dz)) * g.r;
          if (next < cost[m]) {
            cost[m] = next;
            open.emplace(next + h(x, y, z), m);
          }
        }
  }
  return out;
}

struct Run {
  bool solved = false;
  double time_s = 0.0, length = 0.0;
};

Run solveOmpl(const Problem& p, const std::string& planner, double limit) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds b(3);
  for (int a = 0; a < 3; ++a) {
    b.setLow(a, p.grid.min[a]);
    b.setHigh(a, p.grid.max[a]);
  }
  space->setBounds(b);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const Grid& g = p.grid;
  si->setStateValidityChecker([&g](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
    return g.freeAt(V3(v[0], v[1], v[2]));
  });
  si->setStateValidityCheckingResolution(g.r / space->getMaximumExtent());  // one voxel apart
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space), goal(space);
  for (int a = 0; a < 3; ++a) {
    start[a] = p.start[a];
    goal[a] = p.goal[a];
  }
  pdef->setStartAndGoalStates(start, goal);
  // Any solution satisfies the objective: the optimising planners stop at their first one.
  auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
  objective->setCostThreshold(objective->infiniteCost());
  pdef->setOptimizationObjective(objective);
  ob::PlannerPtr pl;
  if (planner == "rrtconnect")
    pl = std::make_shared<og::RRTConnect>(si);
  else if (planner == "rrtstar")
    pl = std::make_shared<og::RRTstar>(si);
  else
    pl = std::make_shared<og::BITstar>(si);
  pl->setProblemDefinition(pdef);
  pl->setup();
  const auto ptc = ob::plannerOrTerminationCondition(ob::timedPlannerTerminationCondition(limit),
                                                     ob::exactSolnPlannerTerminationCondition(pdef));
  Run r;
  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = pl->solve(ptc);
  r.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (r.solved) r.length = pdef->getSolutionPath()->as<og::PathGeometric>()->length();
  return r;
}

Run solve(const Problem& p, const std::string& planner, double limit) {
  if (planner != "astar") return solveOmpl(p, planner, limit);
  Run r;
  const auto t0 = std::chrono::steady_clock::now();
  const AStarResult a = astar(p.grid, p.start, p.goal);
  r.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.solved = a.solved;
  r.length = a.length;
  return r;
}

// One timed run in a child process (after an untimed warm-up there); the parent gets the result
// through a pipe. A child that dies reports an unsolved run at the time limit.
Run solveInChild(const Problem& p, const std::string& planner, double limit) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  // OMPL seeds each new generator from one process-wide sequence: advance it here, so every
  // child draws differently (and reproducibly from --seed).
  { ompl::RNG advance; }
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fds[0]);
    // As `mavplan bench-run` does (framework/bench/planning/run.cpp): the warm-up's pages stay.
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    solve(p, planner, limit);
    const Run r = solve(p, planner, limit);
    const double out[3] = {r.solved ? 1.0 : 0.0, r.time_s, r.length};
    const bool ok = write(fds[1], out, sizeof out) == static_cast<ssize_t>(sizeof out);
    _exit(ok ? 0 : 1);
  }
  close(fds[1]);
  double in[3] = {0.0, limit, 0.0};
  const bool got = read(fds[0], in, sizeof in) == static_cast<ssize_t>(sizeof in);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  Run r;
  r.solved = got && in[0] > 0.5;
  r.time_s = got ? in[1] : limit;
  r.length = in[2];
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("The textbook OMPL setup on mavplan problem files (reference timings)");
  int runs = 3;
  double limit = 1.0;
  unsigned seed = 1;
  std::string out, planner_list = "rrtconnect,rrtstar,bitstar,astar";
  std::vector<std::string> files;
  bool process_per_run = false;
  app.add_option("--runs", runs, "Timed runs per problem and planner")->check(CLI::PositiveNumber);
  app.add_option("--time-limit", limit, "Seconds per run")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "OMPL's random seed");
  app.add_option("--planners", planner_list, "Comma-separated: rrtconnect, rrtstar, bitstar, astar");
  app.add_flag("--process-per-run", process_per_run,
               "Each timed run in a fresh child process, after a warm-up solve there");
  app.add_option("--out", out, "CSV file to write")->required();
  app.add_option("problems", files, "Problem YAML files")->required()->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  std::vector<std::string> planners;
  for (std::stringstream in(planner_list); in.good();) {
    std::string name;
    std::getline(in, name, ',');
    if (name != "rrtconnect" && name != "rrtstar" && name != "bitstar" && name != "astar") {
      std::cerr << "unknown planner '" << name << "' (rrtconnect, rrtstar, bitstar, astar)\n";
      return 2;
    }
    planners.push_back(name);
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  ompl::RNG::setSeed(seed);
  std::ofstream csv(out);
  csv << "problem,planner,run,solved,time_s,length_m\n";
  for (std::size_t f = 0; f < files.size(); ++f) {
    Problem p;
    try {
      p = load(files[f]);
    } catch (const std::exception& e) {
      std::cerr << files[f] << ": " << e.what() << "\n";
      return 2;
    }
    std::fprintf(stderr, "[%zu/%zu] %s\n", f + 1, files.size(), p.name.c_str());
    for (const std::string& planner : planners) {
      if (!process_per_run) solve(p, planner, limit);  // warm-up, untimed
      for (int run = 0; run < runs; ++run) {
        const Run r = process_per_run ? solveInChild(p, planner, limit) : solve(p, planner, limit);
        csv << p.name << ',' << planner << ',' << run << ',' << (r.solved ? 1 : 0) << ',' << r.time_s << ','
            << r.length << '\n';
      }
    }
  }
  return csv.good() ? 0 : 1;
}

#include "astar.hpp"

#include <mavplan/ompl_collision.hpp>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <unordered_map>
#include <vector>

namespace mavplan {

namespace ob = ompl::base;

namespace {

// Path costs are integers: lengths in units of 2^-28 lattice cells, each move's length rounded
// once (error < 2^-29 cells a move, so among paths of n moves the one returned is at most
// n * 2^-28 cells longer than the real optimum: 4e-7 cells for 100 moves). Integer costs make
// ties exact (the heuristic's f-plateaus are real plateaus) and let the open list be a radix
// queue. 2^28 leaves 2^35 moves of headroom in 64 bits, beyond any expansion limit.
using Cost = std::uint64_t;
constexpr double kCostUnitsPerCell = 268435456.0;  // 2^28
constexpr Cost kInfCost = std::numeric_limits<Cost>::max();
constexpr Cost kStraight = 268435456;  // 1 cell
const Cost kFaceDiagonal = static_cast<Cost>(std::llround(std::sqrt(2.0) * kCostUnitsPerCell));
const Cost kCubeDiagonal = static_cast<Cost>(std::llround(std::sqrt(3.0) * kCostUnitsPerCell));
// Up to this many lattice nodes the per-node data is one dense array (16 bytes a node: 64 MiB
// at the limit, a 10 m cube at 0.1 m takes 16 MiB); above it, a hash map of the nodes touched.
constexpr std::uint64_t kDenseNodeLimit = std::uint64_t{1} << 22;
constexpr std::uint64_t kMaxNodes = std::uint64_t{1} << 50;  // keeps indices far from overflow

using Cell = std::array<std::int64_t, 3>;

Cell plus(const Cell& a, const Cell& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Cell minus(const Cell& a, const Cell& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// The 26 moves, ordered so that the opposite of move d is move 25 - d.
struct Moves {
  std::array<Cell, 26> offset;
  std::array<Cost, 26> cost;  // 1, sqrt 2 or sqrt 3 cells, in Cost units
  // The voxels of the move's bounding cube (2 for a straight move, 4 or 8 for a diagonal),
  // endpoints included, as bits (x+1) + 3 (y+1) + 9 (z+1) of the 3x3x3 block around the
  // source. All must be free: no corner cutting.
  std::array<std::uint32_t, 26> cube;

  Moves() {
    int d = 0;
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
          if (x == 0 && y == 0 && z == 0) continue;
          offset[d] = {x, y, z};
          const int axes = std::abs(x) + std::abs(y) + std::abs(z);
          cost[d] = axes == 1 ? kStraight : axes == 2 ? kFaceDiagonal : kCubeDiagonal;
          std::uint32_t bits = 0;
          for (int cz = std::min(0, z); cz <= std::max(0, z); ++cz)
            for (int cy = std::min(0, y); cy <= std::max(0, y); ++cy)
              for (int cx = std::min(0, x); cx <= std::max(0, x); ++cx)
                bits |= 1u << ((cx + 1) + 3 * (cy + 1) + 9 * (cz + 1));
          cube[d] = bits;
          ++d;
        }
  }
};

const Moves& moves() {
  static const Moves m;
  return m;
}

// Voxel centres over the bounds, anchored at the min corner: centre_i = min + (i + 0.5) res.
struct Lattice {
  Vec3 origin = Vec3::Zero();
  double res = 0.0;
  Cell size{0, 0, 0};

  Lattice(const Aabb& bounds, double resolution) : origin(bounds.min), res(resolution) {
    for (int a = 0; a < 3; ++a) {
      // Cells whose centre lies inside the bounds (the epsilon absorbs 10 / 0.1 = 99.999...).
      const double cells = (bounds.max[a] - bounds.min[a]) / res;
      size[a] = cells >= 0.5 - 1e-9 ? static_cast<std::int64_t>(std::floor(cells - 0.5 + 1e-9)) + 1 : 0;
    }
  }
  double nodes() const { return static_cast<double>(size[0]) * size[1] * size[2]; }
  bool contains(const Cell& c) const {
    return c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && c[0] < size[0] && c[1] < size[1] && c[2] < size[2];
  }
  std::uint64_t index(const Cell& c) const {
    return static_cast<std::uint64_t>(c[0] + size[0] * (c[1] + size[1] * c[2]));
  }
  Cell cell(std::uint64_t i) const {
    const auto nx = static_cast<std::uint64_t>(size[0]), ny = static_cast<std::uint64_t>(size[1]);
    return {static_cast<std::int64_t>(i % nx), static_cast<std::int64_t>((i / nx) % ny),
            static_cast<std::int64_t>(i / (nx * ny))};
  }
  Vec3 centre(const Cell& c) const { return origin + res * Vec3(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5); }
  // The voxel holding p, clamped into the lattice.
  Cell cellOf(const Vec3& p) const {
    Cell c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((p[a] - origin[a]) / res)), 0,
                                      size[a] - 1);
    return c;
  }
  // The exact 26-connected lattice distance without obstacles, in the same integer move costs:
  // admissible and consistent (it is the shortest-path metric of a supergraph: with these
  // costs, cube diagonals first, then face diagonals, then straight moves is a shortest
  // obstacle-free path), and tighter than the Euclidean distance.
  static Cost heuristic(const Cell& a, const Cell& b) {
    const std::int64_t x = std::abs(a[0] - b[0]), y = std::abs(a[1] - b[1]), z = std::abs(a[2] - b[2]);
    const std::int64_t hi = std::max({x, y, z}), lo = std::min({x, y, z}), mid = x + y + z - hi - lo;
    return kCubeDiagonal * static_cast<Cost>(lo) + kFaceDiagonal * static_cast<Cost>(mid - lo) +
           kStraight * static_cast<Cost>(hi - mid);
  }
};

enum : std::uint8_t { kKnown = 1, kFree = 2, kClosed = 4, kEdgeValid = 8 };

// The 3x3x3 block around a node, one bit per cell as in Moves::cube.
struct Block {
  std::uint32_t free = 0;   // the node there is free (outside the lattice: not)
  std::uint32_t clear = 0;  // the body anywhere in that voxel is free (BodyOccupancyGrid::clear)
};

// The obstacle query's occupancy grid, when its cells are exactly the lattice's voxels: lattice
// cell c is grid cell c + offset.
struct GridView {
  BodyOccupancyGrid grid;
  Cell offset{0, 0, 0};
};

// A grid view usable for `lattice`: same spacing and voxel borders to well within the grid's
// 1 µm "maybe" margin, so "clear" for a grid cell holds for the whole lattice voxel.
std::optional<GridView> alignedView(const Lattice& lattice, const ObstacleQuery& obstacles,
                                    const RobotBody& body) {
  std::optional<BodyOccupancyGrid> grid = obstacles.occupancyGrid(body);
  if (!grid || std::abs(grid->resolution_m - lattice.res) > 1e-12 * lattice.res) return std::nullopt;
  GridView view{*grid, {0, 0, 0}};
  for (int a = 0; a < 3; ++a) {
    const double cells = (lattice.origin[a] - grid->origin_m[a]) / lattice.res;
    const double whole = std::round(cells);
    if (std::abs(cells - whole) * lattice.res > 1e-9 || std::abs(whole) > 1e15) return std::nullopt;
    view.offset[a] = static_cast<std::int64_t>(whole);
  }
  return view;
}

struct Node {
  Cost g = kInfCost;
  std::int8_t parent = -1;  // the move from the parent to this node
  std::uint8_t flags = 0;   // freeness cache (kKnown, kFree) and search state
};
static_assert(std::is_trivially_destructible_v<Node>, "dense nodes are released with free()");

// The open list: a radix heap (Ahuja, Mehlhorn, Orlin, Tarjan 1990) on f, which a consistent
// heuristic with exact integer costs makes monotone (no entry is ever pushed below the last f
// popped). Bucket 0 holds the entries whose f equals the last popped f, taken last in first
// out: among equal f the most recently reached node, which on a plateau walks on towards the
// goal instead of widening the whole plateau. Push is O(1); an entry moves down at most 64
// buckets over its life. Stale entries stay in (lazy deletion) and are skipped when popped.
class RadixQueue {
 public:
  struct Entry {
    Cost f;
    std::uint64_t index;
  };
  bool empty() const { return size_ == 0; }
  void push(Cost f, std::uint64_t index) {
    // f >= last_ always holds (see above); were it ever broken, the entry would go to bucket 0
    // (popped next) rather than break the buckets' invariant, which redistribution relies on.
    buckets_[bucketOf(std::max(f, last_))].push_back({f, index});
    ++size_;
  }
  Entry pop() {
    if (buckets_[0].empty()) {
      std::size_t b = 1;
      while (buckets_[b].empty()) ++b;
      std::vector<Entry>& from = buckets_[b];
      last_ = from.front().f;
      for (const Entry& e : from) last_ = std::min(last_, e.f);
      for (const Entry& e : from) buckets_[bucketOf(e.f)].push_back(e);  // all into lower buckets
      from.clear();
    }
    const Entry e = buckets_[0].back();
    buckets_[0].pop_back();
    --size_;
    return e;
  }

 private:
  std::size_t bucketOf(Cost f) const {
    return f == last_ ? 0 : 64 - static_cast<std::size_t>(__builtin_clzll(f ^ last_));
  }
  std::array<std::vector<Entry>, 65> buckets_;
  Cost last_ = 0;
  std::size_t size_ = 0;
};

enum class Outcome { Found, NoPath, ExpansionLimit, Timeout };

class LatticeSearch {
 public:
  LatticeSearch(const Lattice& lattice, const ObstacleQuery& obstacles, const RobotBody& body,
                std::atomic<std::uint64_t>& expansions, std::atomic<std::uint64_t>& edge_checks)
      : lattice_(lattice),
        obstacles_(obstacles),
        body_(body),
        view_(alignedView(lattice, obstacles, body)),
        expansions_(expansions),
        edge_checks_(edge_checks) {
    if (lattice.nodes() <= kDenseNodeLimit) {
      const auto count = static_cast<std::size_t>(lattice.nodes());
      dense_.reset(static_cast<Node*>(std::malloc(count * sizeof(Node))));
      if (!dense_) throw std::bad_alloc();
      dense_initialised_.assign((count + 63) / 64, 0);
    }
  }

  // The voxel for an exact endpoint: its own voxel, else the nearest of its 26 neighbours,
  // that is free and joined to `p` by a free straight segment.
  std::optional<Cell> snap(const Vec3& p) {
    const Cell own = lattice_.cellOf(p);
    std::vector<std::pair<double, Cell>> candidates;
    for (const Cell& o : moves().offset)
      if (const Cell c = plus(own, o); lattice_.contains(c))
        candidates.emplace_back((lattice_.centre(c) - p).norm(), c);
    std::sort(candidates.begin(), candidates.end());
    candidates.insert(candidates.begin(), {(lattice_.centre(own) - p).norm(), own});  // own voxel first
    for (const auto& [distance, c] : candidates)
      if (nodeFree(c) && (distance < 1e-9 || segmentFree(p, lattice_.centre(c)))) return c;
    return std::nullopt;
  }

  // A* from `start` to `goal` (both free). On Found, centres() gives the path.
  //
  // Edges are validated lazily (as in Lazy Weighted A*): expanding a node relaxes its
  // neighbours with the optimistic step cost without a swept-volume check; the edge to a
  // node's parent is checked with isSegmentFree only when the node is popped. If it fails, the
  // node is re-parented to its best closed neighbour whose edge is valid (closed nodes already
  // have optimal g) and pushed again with that cost, rather than closed: a neighbour still
  // open may yet offer it a cheaper valid edge. A node is therefore closed only with a
  // validated parent edge and the minimum key, so with the consistent heuristic the result is
  // optimal over the lattice graph of valid edges, while a plain expansion costs one
  // swept-volume check instead of up to 26.
  Outcome run(const Cell& start, const Cell& goal, unsigned long max_expansions,
              const ob::PlannerTerminationCondition& ptc) {
    const Moves& mv = moves();
    RadixQueue open;
    const std::uint64_t start_index = lattice_.index(start), goal_index = lattice_.index(goal);
    Node& s = node(start_index);
    s.g = 0;
    s.flags |= kEdgeValid;
    open.push(Lattice::heuristic(start, goal), start_index);
    std::uint64_t pops = 0;
    while (!open.empty()) {
      if (pops++ % 1024 == 0 && ptc()) return Outcome::Timeout;
      const RadixQueue::Entry top = open.pop();
      Node& n = node(top.index);
      if (n.flags & kClosed) continue;
      const Cell c = lattice_.cell(top.index);
      const Cost h = Lattice::heuristic(c, goal);
      if (top.f != n.g + h) continue;  // a stale entry (lazy deletion): g has changed since
      if (!(n.flags & kEdgeValid)) {
        const Cell p = minus(c, mv.offset[n.parent]);
        if (segmentFree(lattice_.centre(p), lattice_.centre(c))) {
          n.flags |= kEdgeValid;
        } else {
          if (reparent(c, n, lattice_.index(p))) open.push(n.g + h, top.index);
          continue;
        }
      }
      n.flags |= kClosed;
      ++expansions_;
      if (top.index == goal_index) {
        tracePath(start_index, goal_index);
        return Outcome::Found;
      }
      if (expansions_ >= max_expansions) return Outcome::ExpansionLimit;
      const Block block = freeBlock(c);
      for (int d = 0; d < 26; ++d) {
        if (mv.cube[d] & ~block.free) continue;
        const Cell v = plus(c, mv.offset[d]);
        const std::uint64_t vi = lattice_.index(v);
        Node& m = node(vi);
        if (m.flags & kClosed) continue;
        const Cost g = n.g + mv.cost[d];
        if (g < m.g) {
          m.g = g;
          m.parent = static_cast<std::int8_t>(d);
          // A move inside clear voxels needs no swept-volume check: the segment between the
          // two centres lies in the move's bounding cube, where the body is free everywhere.
          if (mv.cube[d] & ~block.clear)
            m.flags &= ~kEdgeValid;
          else
            m.flags |= kEdgeValid;
          open.push(g + Lattice::heuristic(v, goal), vi);
        }
      }
    }
    return Outcome::NoPath;
  }

  // Voxel centres along the path. A straight run of equal moves becomes one segment when that
  // segment is itself free by isSegmentFree (geometrically it is the union of its steps'
  // swept volumes; the check keeps "every edge passed isSegmentFree" literally true).
  Path3 centres() {
    Path3 out{lattice_.centre(path_.front())};
    for (std::size_t a = 0; a + 1 < path_.size();) {
      const Cell step = minus(path_[a + 1], path_[a]);
      std::size_t b = a + 1;
      while (b + 1 < path_.size() && minus(path_[b + 1], path_[b]) == step) ++b;
      if (b - a >= 2 && segmentFree(lattice_.centre(path_[a]), lattice_.centre(path_[b]))) {
        out.push_back(lattice_.centre(path_[b]));
      } else {
        for (std::size_t i = a + 1; i <= b; ++i) out.push_back(lattice_.centre(path_[i]));
      }
      a = b;
    }
    return out;
  }

  bool segmentFree(const Vec3& a, const Vec3& b) {
    ++edge_checks_;
    return obstacles_.isSegmentFree(a, b, body_);
  }

 private:
  // Dense storage comes from malloc, uninitialised, and each node is initialised on first use
  // (the bitmap), so a search touches only the memory pages of the nodes it reaches:
  // value-initialising the whole lattice (16 MB at 100^3) page-faulted every page on every
  // solve, which cost 20x the search itself in a fresh process (each benchmark run is one).
  // Not calloc: when the block comes from memory the process already has (a heap that keeps
  // its pages), calloc zeroes all of it, 16 ms at 10^6 nodes, for nodes never reached.
  Node& node(std::uint64_t i) {
    if (!dense_) return sparse_[i];
    std::uint64_t& word = dense_initialised_[i >> 6];
    const std::uint64_t bit = std::uint64_t{1} << (i & 63);
    if (!(word & bit)) {
      word |= bit;
      new (&dense_[i]) Node{};
    }
    return dense_[i];
  }

  bool nodeFree(const Cell& c) {
    Node& n = node(lattice_.index(c));
    if (!(n.flags & kKnown)) n.flags |= kKnown | (queryFree(c) ? kFree : 0);
    return n.flags & kFree;
  }

  bool queryFree(const Cell& c) const {
    if (view_) {
      const Cell g = plus(c, view_->offset);
      if (view_->grid.clear(g[0], g[1], g[2])) return true;
      if (view_->grid.blocked(g[0], g[1], g[2])) return false;
    }
    return obstacles_.isFree(lattice_.centre(c), body_);
  }

  // The 3x3x3 block around c (outside the lattice counts as occupied). With a grid view most
  // cells are answered by its bits, without touching the node store.
  Block freeBlock(const Cell& c) {
    Block b;
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
          const Cell v = plus(c, {x, y, z});
          if (!lattice_.contains(v)) continue;
          const std::uint32_t bit = 1u << ((x + 1) + 3 * (y + 1) + 9 * (z + 1));
          if (view_) {
            const Cell g = plus(v, view_->offset);
            if (view_->grid.clear(g[0], g[1], g[2])) {
              b.free |= bit;
              b.clear |= bit;
              continue;
            }
            if (view_->grid.blocked(g[0], g[1], g[2])) continue;
          }
          if (nodeFree(v)) b.free |= bit;
        }
    return b;
  }

  // After the edge from `failed` to c proved blocked: the cheapest closed neighbour with an
  // allowed move and a free edge becomes c's parent. False (g = inf) when there is none yet.
  bool reparent(const Cell& c, Node& n, std::uint64_t failed) {
    const Moves& mv = moves();
    const std::uint32_t free_bits = freeBlock(c).free;
    std::array<std::pair<Cost, int>, 26> candidates;
    std::size_t count = 0;
    for (int d = 0; d < 26; ++d) {
      if (mv.cube[d] & ~free_bits) continue;  // the bounding cube is symmetric: same test both ways
      const std::uint64_t wi = lattice_.index(plus(c, mv.offset[d]));
      const Node& w = node(wi);
      if (wi != failed && (w.flags & kClosed)) candidates[count++] = {w.g + mv.cost[d], d};
    }
    std::sort(candidates.begin(), candidates.begin() + count);
    for (std::size_t k = 0; k < count; ++k) {
      const auto [g, d] = candidates[k];
      if (segmentFree(lattice_.centre(plus(c, mv.offset[d])), lattice_.centre(c))) {
        n.g = g;
        n.parent = static_cast<std::int8_t>(25 - d);  // the move from the neighbour to c
        n.flags |= kEdgeValid;
        return true;
      }
    }
    n.g = kInfCost;
    n.parent = -1;
    n.flags &= ~kEdgeValid;
    return false;
  }

  void tracePath(std::uint64_t start_index, std::uint64_t goal_index) {
    path_.clear();
    for (std::uint64_t i = goal_index;;
         i = lattice_.index(minus(lattice_.cell(i), moves().offset[node(i).parent]))) {
      path_.push_back(lattice_.cell(i));
      if (i == start_index) break;
    }
    std::reverse(path_.begin(), path_.end());
  }

  const Lattice& lattice_;
  const ObstacleQuery& obstacles_;
  const RobotBody& body_;
  const std::optional<GridView> view_;
  std::atomic<std::uint64_t>& expansions_;
  std::atomic<std::uint64_t>& edge_checks_;
  struct FreeDeleter {
    void operator()(Node* p) const { std::free(p); }
  };
  std::unique_ptr<Node[], FreeDeleter> dense_;
  std::vector<std::uint64_t> dense_initialised_;    // one bit per dense node
  std::unordered_map<std::uint64_t, Node> sparse_;  // references stay valid across inserts
  std::vector<Cell> path_;
};

std::string text(const Vec3& p) {
  std::ostringstream out;
  out << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return out.str();
}

}  // namespace

AStar::AStar(const ob::SpaceInformationPtr& si, const PlanningContext& context)
    : ob::Planner(si, "AStar"), context_(context) {
  specs_.approximateSolutions = false;
  // Minimises length over the lattice, whatever the problem's objective; not an anytime
  // optimiser of that objective in OMPL's sense.
  specs_.optimizingPaths = false;
  Planner::declareParam<double>("resolution_m", this, &AStar::setResolution, &AStar::getResolution,
                                "0.:0.01:100.");
  Planner::declareParam<unsigned long>("max_expansions", this, &AStar::setMaxExpansions,
                                       &AStar::getMaxExpansions, "1:1:10000000000");
  addPlannerProgressProperty("expansions INTEGER", [this] { return std::to_string(expansions_.load()); });
  addPlannerProgressProperty("edge checks INTEGER", [this] { return std::to_string(edge_checks_.load()); });
}

void AStar::setup() {
  Planner::setup();
  const auto& space = si_->getStateSpace();
  if (space->getType() != ob::STATE_SPACE_REAL_VECTOR || space->getDimension() != 3)
    throw ompl::Exception(getName(), "needs a 3-D RealVectorStateSpace (x, y, z)");
}

void AStar::clear() {
  Planner::clear();
  solution_.reset();
  failure_reason_.clear();
  expansions_ = 0;
  edge_checks_ = 0;
}

ob::PlannerStatus AStar::fail(ob::PlannerStatus::StatusType status, std::string reason) {
  failure_reason_ = std::move(reason);
  OMPL_INFORM("%s: %s", getName().c_str(), failure_reason_.c_str());
  return status;
}

ob::PlannerStatus AStar::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    std::ostringstream out;
    out.precision(3);
    out << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s";
    return out.str();
  };
  failure_reason_.clear();
  solution_.reset();
  expansions_ = 0;
  edge_checks_ = 0;

  if (!context_.obstacles) return fail(ob::PlannerStatus::ABORT, "no obstacles in the planning context");
  if (pdef_->getStartStateCount() == 0) return fail(ob::PlannerStatus::INVALID_START, "no start state");
  const auto* goal_state = dynamic_cast<const ob::GoalState*>(pdef_->getGoal().get());
  if (!goal_state)
    return fail(
        ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE,
        "the goal must be a single state (ompl::base::GoalState); A* searches towards one goal voxel");
  const Vec3 start = toVec3(pdef_->getStartState(0));
  const Vec3 goal = toVec3(goal_state->getState());

  const double res = resolution_m_ > 0.0 ? resolution_m_ : context_.obstacles->resolution_m();
  std::ostringstream at_res;
  at_res << "resolution " << res << " m";
  if (!(res > 0.0) || !std::isfinite(res))
    return fail(ob::PlannerStatus::ABORT, "invalid lattice " + at_res.str() + "; set resolution_m > 0");
  const Lattice lattice(context_.bounds, res);
  if (lattice.nodes() < 1.0)
    return fail(ob::PlannerStatus::ABORT, "the bounds " + text(context_.bounds.min) + " - " +
                                              text(context_.bounds.max) + " hold no voxel centre at " +
                                              at_res.str());
  if (lattice.nodes() > static_cast<double>(kMaxNodes))
    return fail(ob::PlannerStatus::ABORT,
                "a lattice at " + at_res.str() + " is too large; raise resolution_m");

  const ObstacleQuery& obstacles = *context_.obstacles;
  const RobotBody& body = context_.robot;
  for (const auto& [p, what, status] : {std::tuple{start, "start", ob::PlannerStatus::INVALID_START},
                                        std::tuple{goal, "goal", ob::PlannerStatus::INVALID_GOAL}}) {
    if (!context_.bounds.contains(p))
      return fail(status, std::string(what) + " " + text(p) + " is outside the bounds");
    if (!obstacles.isFree(p, body))
      return fail(status, std::string(what) + " " + text(p) + " is in collision");
  }

  LatticeSearch search(lattice, obstacles, body, expansions_, edge_checks_);
  const std::optional<Cell> start_cell = search.snap(start);
  if (!start_cell)
    return fail(ob::PlannerStatus::INVALID_START,
                "start " + text(start) +
                    ": neither its voxel nor a neighbouring one is free and reachable by a "
                    "free straight segment at " +
                    at_res.str() + "; lower resolution_m");
  const std::optional<Cell> goal_cell = search.snap(goal);
  if (!goal_cell)
    return fail(ob::PlannerStatus::INVALID_GOAL,
                "goal " + text(goal) +
                    ": neither its voxel nor a neighbouring one is free and reachable by a "
                    "free straight segment at " +
                    at_res.str() + "; lower resolution_m");

  switch (search.run(*start_cell, *goal_cell, max_expansions_, ptc)) {
    case Outcome::Found:
      break;
    case Outcome::Timeout:
      return fail(ob::PlannerStatus::TIMEOUT, "stopped (time limit or termination condition) after " +
                                                  std::to_string(expansions_) + " expansions, " + elapsed() +
                                                  ", without reaching the goal");
    case Outcome::ExpansionLimit:
      return fail(ob::PlannerStatus::ABORT, "expansion limit of " + std::to_string(max_expansions_) +
                                                " reached after " + elapsed() +
                                                "; raise max_expansions or the resolution (resolution_m, a "
                                                "coarser lattice)");
    case Outcome::NoPath:
      return fail(ob::PlannerStatus::ABORT, "no lattice path: the goal is not reachable at " + at_res.str() +
                                                " (" + std::to_string(expansions_) + " voxels expanded, " +
                                                elapsed() + ")");
  }

  // Exact start -> snapped start -> ... -> snapped goal -> exact goal, without repeated points.
  Path3 points{start};
  for (const Vec3& p : search.centres())
    if ((p - points.back()).norm() > 1e-9) points.push_back(p);
  if ((goal - points.back()).norm() > 1e-9 || points.size() < 2) points.push_back(goal);

  solution_ = std::make_shared<ompl::geometric::PathGeometric>(si_);
  ob::State* state = si_->allocState();
  for (const Vec3& p : points) {
    fromVec3(p, state);
    solution_->append(state);
  }
  si_->freeState(state);
  pdef_->addSolutionPath(solution_, false, 0.0, getName());
  OMPL_INFORM("%s: %zu waypoints, %.3f m, %llu expansions, %llu edge checks, %s", getName().c_str(),
              points.size(), solution_->length(), static_cast<unsigned long long>(expansions_.load()),
              static_cast<unsigned long long>(edge_checks_.load()), elapsed().c_str());
  return ob::PlannerStatus::EXACT_SOLUTION;
}

void AStar::getPlannerData(ob::PlannerData& data) const {
  Planner::getPlannerData(data);
  if (!solution_) return;
  const auto& states = solution_->getStates();
  data.addStartVertex(ob::PlannerDataVertex(states.front()));
  data.addGoalVertex(ob::PlannerDataVertex(states.back()));
  for (std::size_t i = 1; i < states.size(); ++i)
    data.addEdge(ob::PlannerDataVertex(states[i - 1]), ob::PlannerDataVertex(states[i]));
}

}  // namespace mavplan

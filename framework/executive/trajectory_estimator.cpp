#include <mavplan/bspline.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/executive/trajectory_estimator.hpp>
#include <mavplan/input_file.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mavplan::executive {

namespace {

void requirePositive(double value, const char* name) {
  if (!(std::isfinite(value) && value > 0.0))
    throw std::invalid_argument(std::string("estimator: ") + name + " must be a positive number, got " +
                                std::to_string(value));
}

}  // namespace

Path3 splitWaypoints(const Path3& waypoints, double split_distance_m) {
  requirePositive(split_distance_m, "split_distance_m");
  if (waypoints.empty()) return {};
  Path3 out{waypoints.front()};
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    Vec3 p1 = out.back();
    const Vec3 p2 = waypoints[i];
    // Eq. 1, repeated: step split_distance_m from p1 along the spherical direction of p2 - p1.
    while ((p2 - p1).norm() > split_distance_m) {
      const Vec3 p = p2 - p1;
      const double theta = std::atan2(p.y(), p.x());
      const double phi = std::atan2(std::hypot(p.x(), p.y()), p.z());
      const Vec3 inter(split_distance_m * std::sin(phi) * std::cos(theta) + p1.x(),
                       split_distance_m * std::sin(phi) * std::sin(theta) + p1.y(),
                       split_distance_m * std::cos(phi) + p1.z());
      out.push_back(inter);
      p1 = inter;
    }
    if ((p2 - p1).norm() > 1e-9) out.push_back(p2);
  }
  return out;
}

Path3 readWaypointsCsv(const std::string& path) {
  checkInputFile(path, kMaxConfigFileBytes, "waypoint file");
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open waypoint file");
  Path3 out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r,") == std::string::npos) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double x, y, z;
    std::string extra;
    if (!(fields >> x >> y >> z)) {
      if (out.empty() && line_no == 1) continue;  // a header row
      throw ConfigError(path + ":" + std::to_string(line_no) + ": expected 'x,y,z' numbers");
    }
    if (fields >> extra)
      throw ConfigError(path + ":" + std::to_string(line_no) + ": more than three values ('" + extra + "')");
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      throw ConfigError(path + ":" + std::to_string(line_no) + ": waypoint is not finite");
    out.emplace_back(x, y, z);
  }
  if (out.empty()) throw ConfigError(path + ": no waypoints");
  return out;
}

TrajectoryEstimator::TrajectoryEstimator(const Path3& waypoints, const EstimatorConfig& config)
    : config_(config) {
  config_.validate();
  if (waypoints.empty()) throw std::invalid_argument("estimator: no waypoints");
  for (const Vec3& w : waypoints)
    if (!w.allFinite()) throw std::invalid_argument("estimator: a waypoint is not finite");
  const Path3 split = splitWaypoints(waypoints, config_.split_distance_m);
  if (split.size() < 2) {
    target_ = split;
  } else {
    const BSpline spline(split, config_.spline_degree);
    const double length = pathLength(split);
    const auto count = static_cast<std::size_t>(std::ceil(length / config_.spline_step_m)) + 1;
    target_ = spline.sample(std::max<std::size_t>(count, 2));
  }
  // All of T_target starts in T_rest; the first update fills the window.
  rest_.assign(target_.begin(), target_.end());
}

std::optional<Vec3> TrajectoryEstimator::next() const {
  if (online_.empty()) return std::nullopt;
  return online_.front();
}

std::optional<std::uint64_t> TrajectoryEstimator::pendingId() const {
  if (!pending_) return std::nullopt;
  return pending_->id;
}

double TrajectoryEstimator::distanceToGo(const Vec3& p) const {
  double d = 0.0;
  Vec3 prev = p;
  for (const Vec3& q : online_) d += (q - prev).norm(), prev = q;
  for (const Vec3& q : rest_) d += (q - prev).norm(), prev = q;
  return d;
}

double TrajectoryEstimator::speedLimit(const Vec3& p, const SpeedLimits& limits, const Vec3& velocity) const {
  const double max_speed_mps = limits.max_speed_mps, max_accel_mps2 = limits.max_accel_mps2;
  const double lead_at = max_accel_mps2 * limits.turn_lead_s;
  // The speed from which the vehicle, `dist` before a turn needing at most v_turn^2, still makes
  // it: v t + (v^2 - v_turn^2) / (2 a) = dist, flown at v for the lead time, then braking.
  auto before = [&](double v_turn2, double dist) {
    return std::max(std::sqrt(v_turn2),
                    -lead_at + std::sqrt(lead_at * lead_at + v_turn2 + 2.0 * max_accel_mps2 * dist));
  };
  if (online_.empty()) return 0.0;
  const double to_next = (online_.front() - p).norm();
  const double horizon =
      max_speed_mps * max_speed_mps / (2.0 * max_accel_mps2) + max_speed_mps * limits.turn_lead_s + 2.0;
  // The path through the points passed (popped up to delta_m before the vehicle reached them,
  // so it is among them) and on, as far as braking from max_speed looks ahead.
  Path3 path(passed_.begin(), passed_.end());
  std::size_t known = path.size();  // points up to here are at or behind P_next
  for (const auto* part : {&online_, &rest_})
    for (const Vec3& q : *part) {
      if (path.size() > known && (q - path[known]).norm() > horizon + to_next) break;
      if (!path.empty() && (q - path.back()).norm() < 1e-6) continue;
      path.push_back(q);
    }
  double limit = max_speed_mps;

  // Curvature from the turn between the chords kTurnChordM behind and ahead of each point, every
  // kTurnStepM: 1/R on an arc of radius R whatever the spacing of the path's points (a replan's
  // may be 5 cm apart, T_target's 0.5 m); a corner reads as a turn of radius kTurnChordM / angle.
  constexpr double kTurnChordM = 0.5, kTurnStepM = 0.1;
  std::vector<double> at_m{0.0};
  for (std::size_t i = 1; i < path.size(); ++i) at_m.push_back(at_m.back() + (path[i] - path[i - 1]).norm());
  // Where the vehicle is along it: its closest point (on the stretch before P_next, or the start).
  double here_at = 0.0, closest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i <= std::min(known, path.size() - 1); ++i) {
    const Vec3 ab = path[i] - path[i - 1];
    const double f =
        ab.squaredNorm() > 0.0 ? std::clamp((p - path[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    const double d = (path[i - 1] + f * ab - p).norm();
    if (d < closest) closest = d, here_at = at_m[i - 1] + f * (at_m[i] - at_m[i - 1]);
  }
  auto pointAt = [&](double s) {
    const auto up = std::upper_bound(at_m.begin() + 1, at_m.end() - 1, s);
    const auto i = static_cast<std::size_t>(up - at_m.begin());  // s in [at_m[i - 1], at_m[i]]
    const double len = at_m[i] - at_m[i - 1];
    const double f = len > 0.0 ? std::clamp((s - at_m[i - 1]) / len, 0.0, 1.0) : 0.0;
    return Vec3(path[i - 1] + f * (path[i] - path[i - 1]));
  };
  auto turn = [](const Vec3& a, const Vec3& b) {
    if (a.norm() < 1e-9 || b.norm() < 1e-9) return 0.0;
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
  };
  for (double s = std::max(kTurnChordM, here_at); path.size() >= 2 && s + kTurnChordM <= at_m.back();
       s += kTurnStepM) {
    const Vec3 here = pointAt(s);
    const double curvature =
        turn(here - pointAt(s - kTurnChordM), pointAt(s + kTurnChordM) - here) / kTurnChordM;
    if (curvature < 1e-6) continue;
    limit = std::min(limit, before(limits.max_lateral_accel_mps2 / curvature, s - here_at));
  }

  // Moving: the turn from the direction of travel onto the way to P_next (a new T_online may
  // start at right angles to it, or behind), over that way's length or the chord, if longer.
  constexpr double kMovingMps = 0.1;
  if (velocity.allFinite() && velocity.norm() > kMovingMps && to_next > 1e-6) {
    const double curvature = turn(velocity, online_.front() - p) / std::max(to_next, kTurnChordM);
    if (curvature > 1e-6) limit = std::min(limit, std::sqrt(limits.max_lateral_accel_mps2 / curvature));
  }
  const double to_go = at_m.back() - here_at;
  if (rest_.empty() && to_go <= horizon) limit = std::min(limit, std::sqrt(2.0 * max_accel_mps2 * to_go));
  return limit;
}

double TrajectoryEstimator::crossTrackError(const Vec3& p, double ahead_m) const {
  if (online_.empty()) return std::numeric_limits<double>::quiet_NaN();
  auto toSegment = [&p](const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (a + s * ab - p).norm();
  };
  Vec3 prev = passed_.empty() ? online_.front() : passed_.front();
  double best = (p - prev).norm(), along = 0.0;
  for (const Vec3& q : passed_) best = std::min(best, toSegment(prev, q)), prev = q;
  for (const Vec3& q : online_) {
    best = std::min(best, toSegment(prev, q));
    along += (q - prev).norm();
    if (along >= ahead_m) break;
    prev = q;
  }
  return best;
}

void TrajectoryEstimator::passed(const Vec3& q) {
  passed_.push_back(q);
  auto lengthFrom = [this](std::size_t i) {
    double d = 0.0;
    for (std::size_t k = i + 1; k < passed_.size(); ++k) d += (passed_[k] - passed_[k - 1]).norm();
    return d;
  };
  while (passed_.size() > 2 && lengthFrom(1) >= config_.delta_m + 1.0) passed_.pop_front();
}

void TrajectoryEstimator::refill(const Vec3& p_current) {
  double length = 0.0;
  Vec3 prev = p_current;
  for (const Vec3& q : online_) length += (q - prev).norm(), prev = q;
  while (length < config_.replanning_distance_m && !rest_.empty()) {
    length += (rest_.front() - prev).norm();
    prev = rest_.front();
    online_.push_back(rest_.front());
    rest_.pop_front();
  }
}

EstimatorUpdate TrajectoryEstimator::update(const Vec3& p_current, const ObstacleQuery* snapshot,
                                            const ObstacleQuery* goal_map) {
  EstimatorUpdate out;
  if (online_.empty()) refill(p_current);
  while (!online_.empty() && (p_current - online_.front()).norm() < config_.delta_m) {
    passed(online_.front());
    online_.pop_front();
    ++out.popped;
    refill(p_current);
  }
  refill(p_current);
  out.done = finished();
  if (out.done || !snapshot) return out;

  // The avoid zone: T_online from P_current up to obs_avoid_distance_m along the path.
  const RobotBody body = inflated(config_.body, config_.safety_margin_m);
  // Inside the margin now: the way out is checked with the plain body (see margin_exit_m).
  bool exiting_margin = config_.margin_exit_m > 0.0 && !snapshot->isFree(p_current, body);
  double along = 0.0;
  Vec3 prev = p_current;
  std::optional<Vec3> conflict;
  const double cos_cusp = std::cos(2.0);  // firstCusp's turn
  Vec3 last_dir = Vec3::Zero();
  for (const Vec3& q : online_) {
    const double seg = (q - prev).norm();
    if (config_.avoid_zone_ends_at_cusp && seg > 1e-9) {
      const Vec3 dir = (q - prev) / seg;
      if (last_dir.squaredNorm() > 0.0 && last_dir.dot(dir) < cos_cusp) break;
      last_dir = dir;
    }
    const double remaining = config_.obs_avoid_distance_m - along;
    const Vec3 end = seg > remaining ? Vec3(prev + (q - prev) * (remaining / seg)) : q;
    const bool plain_only = exiting_margin && along < config_.margin_exit_m;
    if (!snapshot->isSegmentFree(prev, end, plain_only ? config_.body : body)) {
      conflict = end;
      out.conflict_from = prev;
      out.conflict_to = end;
      out.conflict_plain_body = plain_only;
      break;
    }
    if (exiting_margin && snapshot->isFree(end, body)) exiting_margin = false;
    along += seg;
    if (along >= config_.obs_avoid_distance_m) break;
    prev = q;
  }
  if (!conflict) return out;
  out.conflict = true;
  out.conflict_distance_m = along;
  if (pending_) return out;  // one request per conflict until it is answered

  // The goal: the end of T_online, moved further along the path while it is occupied.
  while (!snapshot->isFree(online_.back(), body) && !rest_.empty()) {
    online_.push_back(rest_.front());
    rest_.pop_front();
  }
  if (!snapshot->isFree(online_.back(), body) && !(goal_map && goal_map->isFree(online_.back(), body))) {
    out.error = "the end of the trajectory is inside an obstacle";
    return out;
  }
  ReplanRequest request;
  request.id = next_id_++;
  request.start = p_current;
  request.goal = online_.back();
  request.target.push_back(p_current);
  request.target.insert(request.target.end(), online_.begin(), online_.end());
  request.conflict_point = *conflict;
  request.conflict_distance_m = along;
  pending_ = request;
  out.request = request;
  return out;
}

std::size_t firstCusp(const Path3& path, double min_turn_rad) {
  const double cos_min = std::cos(min_turn_rad);
  std::size_t from = 0;  // the start of the last non-zero segment before vertex i
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const Vec3 in = path[i] - path[from], out = path[i + 1] - path[i];
    if (in.norm() < 1e-9) continue;
    if (out.norm() < 1e-9) continue;
    if (in.normalized().dot(out.normalized()) < cos_min) return i;
    from = i;
  }
  return path.size();
}

bool TrajectoryEstimator::applyReplan(std::uint64_t id, const Path3& projected, const Vec3& p_current) {
  if (!pending_ || pending_->id != id) return false;
  const Vec3 goal = pending_->goal;
  pending_.reset();
  if (projected.size() < 2) return false;
  Path3 dense = densify(projected, config_.split_distance_m);
  // Points the vehicle has already passed (it may have kept flying) are dropped: the nearest is
  // looked for before the path's first cusp only, as a point on the way back of a path that
  // turns back may be nearer (it would drop the whole retreat).
  std::size_t closest = 0;
  const std::size_t searched = std::min(dense.size(), firstCusp(dense) + 1);
  for (std::size_t i = 1; i < searched; ++i)
    if ((dense[i] - p_current).norm() < (dense[closest] - p_current).norm()) closest = i;
  // Keep what the window gained after the request's goal (it slid while the planner ran).
  std::deque<Vec3> tail;
  for (std::size_t i = 0; i < online_.size(); ++i)
    if ((online_[i] - goal).norm() < 1e-9) {
      tail.assign(online_.begin() + static_cast<std::ptrdiff_t>(i) + 1, online_.end());
      break;
    }
  const std::size_t first = closest + 1 < dense.size() ? closest + 1 : closest;
  passed_.clear();
  for (std::size_t i = 0; i < first; ++i) passed(dense[i]);
  online_.assign(dense.begin() + static_cast<std::ptrdiff_t>(first), dense.end());
  online_.insert(online_.end(), tail.begin(), tail.end());
  return true;
}

bool TrajectoryEstimator::replanFailed(std::uint64_t id) {
  if (!pending_ || pending_->id != id) return false;
  pending_.reset();
  return true;
}

}  // namespace mavplan::executive

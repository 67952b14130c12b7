#include <mavplan/bspline.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/executive/trajectory_estimator.hpp>
#include <mavplan/input_file.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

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

double TrajectoryEstimator::speedLimit(const Vec3& p, double max_speed_mps, double max_accel_mps2) const {
  const double horizon = max_speed_mps * max_speed_mps / (2.0 * max_accel_mps2) + 2.0;
  Path3 ahead{p};
  double along = 0.0;
  for (const auto* part : {&online_, &rest_}) {
    for (const Vec3& q : *part) {
      if (along > horizon) break;
      if ((q - ahead.back()).norm() < 1e-6) continue;
      along += (q - ahead.back()).norm();
      ahead.push_back(q);
    }
  }
  double limit = max_speed_mps;
  double dist = 0.0;
  for (std::size_t i = 1; i < ahead.size(); ++i) {
    dist += (ahead[i] - ahead[i - 1]).norm();
    if (i + 1 < ahead.size()) {
      const Vec3 a = ahead[i] - ahead[i - 1], b = ahead[i + 1] - ahead[i];
      const double angle = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
      const double curvature = angle / std::max(0.5 * (a.norm() + b.norm()), 0.1);
      if (curvature > 1e-6) {
        const double v_turn = std::sqrt(max_accel_mps2 / curvature);
        limit = std::min(limit, std::sqrt(v_turn * v_turn + 2.0 * max_accel_mps2 * dist));
      }
    }
  }
  if (rest_.empty() && along <= horizon) limit = std::min(limit, std::sqrt(2.0 * max_accel_mps2 * dist));
  return limit;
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

EstimatorUpdate TrajectoryEstimator::update(const Vec3& p_current, const ObstacleQuery* snapshot) {
  EstimatorUpdate out;
  if (online_.empty()) refill(p_current);
  while (!online_.empty() && (p_current - online_.front()).norm() < config_.delta_m) {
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
  for (const Vec3& q : online_) {
    const double seg = (q - prev).norm();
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
  if (!snapshot->isFree(online_.back(), body)) {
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

bool TrajectoryEstimator::applyReplan(std::uint64_t id, const Path3& projected, const Vec3& p_current) {
  if (!pending_ || pending_->id != id) return false;
  const Vec3 goal = pending_->goal;
  pending_.reset();
  if (projected.size() < 2) return false;
  Path3 dense = densify(projected, config_.split_distance_m);
  // Points the vehicle has already passed (it may have kept flying) are dropped.
  std::size_t closest = 0;
  for (std::size_t i = 1; i < dense.size(); ++i)
    if ((dense[i] - p_current).norm() < (dense[closest] - p_current).norm()) closest = i;
  // Keep what the window gained after the request's goal (it slid while the planner ran).
  std::deque<Vec3> tail;
  for (std::size_t i = 0; i < online_.size(); ++i)
    if ((online_[i] - goal).norm() < 1e-9) {
      tail.assign(online_.begin() + static_cast<std::ptrdiff_t>(i) + 1, online_.end());
      break;
    }
  online_.assign(
      dense.begin() + static_cast<std::ptrdiff_t>(closest + 1 < dense.size() ? closest + 1 : closest),
      dense.end());
  online_.insert(online_.end(), tail.begin(), tail.end());
  return true;
}

bool TrajectoryEstimator::replanFailed(std::uint64_t id) {
  if (!pending_ || pending_->id != id) return false;
  pending_.reset();
  return true;
}

}  // namespace mavplan::executive

// A speed profile along a path against the movers' predictions (see speed_profile.hpp).
#include <mavplan/executive/predicted_obstacles.hpp>
#include <mavplan/executive/speed_profile.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace mavplan::executive {

// ------------------------------------------------------------------ SpeedProfile
SpeedProfile::SpeedProfile(Path3 path, std::vector<ProfileSample> samples)
    : path_(std::move(path)), samples_(std::move(samples)) {
  if (path_.empty() || samples_.empty()) throw std::invalid_argument("SpeedProfile: empty path or schedule");
  cumulative_.assign(path_.size(), 0.0);
  for (std::size_t i = 1; i < path_.size(); ++i)
    cumulative_[i] = cumulative_[i - 1] + (path_[i] - path_[i - 1]).norm();
}

namespace {
// Index i of the sample interval [i, i+1] holding t (clamped to the first and last).
std::size_t intervalAt(const std::vector<ProfileSample>& s, double t) {
  const auto it =
      std::upper_bound(s.begin(), s.end(), t, [](double v, const ProfileSample& p) { return v < p.t_s; });
  const std::size_t i = it == s.begin() ? 0 : static_cast<std::size_t>(it - s.begin()) - 1;
  return std::min(i, s.size() >= 2 ? s.size() - 2 : 0);
}
}  // namespace

double SpeedProfile::arcAt(double t) const {
  if (t <= samples_.front().t_s) return samples_.front().s_m;
  if (t >= samples_.back().t_s) return samples_.back().s_m;
  const std::size_t i = intervalAt(samples_, t);
  const ProfileSample &a = samples_[i], &b = samples_[i + 1];
  const double dt = b.t_s - a.t_s, tau = t - a.t_s;
  const double accel = dt > 0.0 ? (b.v_mps - a.v_mps) / dt : 0.0;
  return std::min(b.s_m, a.s_m + a.v_mps * tau + 0.5 * accel * tau * tau);
}

double SpeedProfile::speedAt(double t) const {
  if (t <= samples_.front().t_s) return samples_.front().v_mps;
  if (t >= samples_.back().t_s) return reachesEnd() ? samples_.back().v_mps : 0.0;
  const std::size_t i = intervalAt(samples_, t);
  const ProfileSample &a = samples_[i], &b = samples_[i + 1];
  const double dt = b.t_s - a.t_s;
  return dt > 0.0 ? a.v_mps + (b.v_mps - a.v_mps) * (t - a.t_s) / dt : b.v_mps;
}

Vec3 SpeedProfile::pointAt(double s) const {
  if (s <= 0.0 || path_.size() == 1) return path_.front();
  const auto it = std::lower_bound(cumulative_.begin(), cumulative_.end(), s);
  if (it == cumulative_.end()) return path_.back();
  const std::size_t j = static_cast<std::size_t>(it - cumulative_.begin());
  if (j == 0) return path_.front();
  const double seg = cumulative_[j] - cumulative_[j - 1];
  const double f = seg > 0.0 ? (s - cumulative_[j - 1]) / seg : 0.0;
  return path_[j - 1] + f * (path_[j] - path_[j - 1]);
}

double SpeedProfile::project(const Vec3& p, double* distance_m) const {
  double best_d = (p - path_.front()).norm(), best_s = 0.0;
  for (std::size_t i = 1; i < path_.size(); ++i) {
    const Vec3 ab = path_[i] - path_[i - 1];
    const double len2 = ab.squaredNorm();
    const double f = len2 > 0.0 ? std::clamp((p - path_[i - 1]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (p - (path_[i - 1] + f * ab)).norm();
    if (d < best_d) best_d = d, best_s = cumulative_[i - 1] + f * std::sqrt(len2);
  }
  if (distance_m) *distance_m = best_d;
  return best_s;
}

double SpeedProfile::enterTime(double s) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (s <= samples_.front().s_m) return samples_.front().t_s;
  for (std::size_t i = 0; i + 1 < samples_.size(); ++i) {
    const ProfileSample &a = samples_[i], &b = samples_[i + 1];
    if (b.s_m < s) continue;
    // Solve a.s + a.v tau + accel tau^2 / 2 = s on [0, dt].
    const double dt = b.t_s - a.t_s, ds = s - a.s_m, accel = dt > 0.0 ? (b.v_mps - a.v_mps) / dt : 0.0;
    double tau = dt;
    if (std::abs(accel) < 1e-9)
      tau = a.v_mps > 1e-9 ? ds / a.v_mps : 0.0;
    else {
      const double disc = a.v_mps * a.v_mps + 2.0 * accel * ds;
      tau = (-a.v_mps + std::sqrt(std::max(0.0, disc))) / accel;
    }
    return a.t_s + std::clamp(tau, 0.0, dt);
  }
  return kInf;
}

double SpeedProfile::leaveTime(double s) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (enterTime(s) == kInf) return -kInf;
  if (!reachesEnd() && s >= samples_.back().s_m - 1e-6) return kInf;  // it waits there for good
  // The last time the schedule is at s: the first sample beyond s, walked back over its step.
  for (std::size_t i = 0; i + 1 < samples_.size(); ++i)
    if (samples_[i + 1].s_m > s + 1e-9) {
      if (samples_[i].s_m >= s - 1e-9) return samples_[i].t_s;  // stood at s until here
      return enterTime(s);                                      // passed through within the step
    }
  return samples_.back().t_s;
}

double SpeedProfile::plannedWaitS() const {
  double wait = 0.0;
  for (std::size_t i = 0; i + 1 < samples_.size(); ++i)
    if (samples_[i].v_mps < 0.05 && samples_[i + 1].v_mps < 0.05)
      wait += samples_[i + 1].t_s - samples_[i].t_s;
  return wait;
}

double fastestTimeS(double length_m, double v0, const SpeedProfileLimits& l) {
  const double a = l.max_accel_mps2, vmax = l.max_speed_mps;
  v0 = std::clamp(v0, 0.0, vmax);
  const double ramp_m = (vmax * vmax - v0 * v0) / (2.0 * a);
  if (length_m >= ramp_m) return (vmax - v0) / a + (length_m - ramp_m) / vmax;
  return (std::sqrt(v0 * v0 + 2.0 * a * length_m) - v0) / a;  // still accelerating at the end
}

// ------------------------------------------------------------------ the search
namespace {
class Search {
 public:
  Search(const SpeedProfile& geometry, const std::vector<MovingObstacle>& movers, double now_s, double body_r,
         const MotionConfig& motion, const SpeedProfileLimits& limits, double dt, int steps)
      : geometry_(geometry),
        movers_(movers),
        now_(now_s),
        body_r_(body_r),
        motion_(motion),
        limits_(limits),
        dt_(dt),
        cells_(static_cast<int>(std::ceil(geometry.length() / limits.cell_m)) + 1),
        blocked_(static_cast<std::size_t>(cells_) * (steps + 1), kUnknown) {}

  // Arc-length cell c is within reach of a predicted mover at some time of step k (from k·dt to
  // (k + 1)·dt).
  bool blocked(int cell, int k) {
    std::int8_t& b = blocked_[static_cast<std::size_t>(k) * cells_ + cell];
    if (b == kUnknown) b = compute(cell, k) ? 1 : 0;
    return b == 1;
  }

 private:
  static constexpr std::int8_t kUnknown = -1;
  bool compute(int cell, int k) const {
    // The cell's middle, with half a cell more reach: covers every point of the cell.
    const Vec3 p = geometry_.pointAt(std::min(geometry_.length(), (cell + 0.5) * limits_.cell_m));
    const double reach = body_r_ + limits_.margin_m + 0.5 * limits_.cell_m;
    const double t_a = k * dt_, t_b = (k + 1) * dt_, h = motion_.prediction_horizon_s;
    // The conflict check's window over the whole step (it times a point from when the vehicle
    // first reaches it to when it last is there, each with its slack), clipped to the horizon
    // from both ends: a mover predicted no further than the horizon is held there
    // (speed_profile.hpp).
    const double t0 = std::min(h, std::max(0.0, t_a - motion_.early_slack_s - motion_.slack_growth * t_a));
    const double t1 = std::min(h, t_b + motion_.late_slack_s + motion_.slack_growth * t_b);
    for (const MovingObstacle& m : movers_) {
      if (p.z() < m.z_min - reach || p.z() > m.z_max + reach) continue;
      if (sweepDistance2d(m, now_, t0, t1, p) < m.radius_m + reach) return true;
    }
    return false;
  }
  const SpeedProfile& geometry_;
  const std::vector<MovingObstacle>& movers_;
  double now_, body_r_;
  const MotionConfig& motion_;
  const SpeedProfileLimits& limits_;
  double dt_;
  int cells_;
  std::vector<std::int8_t> blocked_;
};
}  // namespace

namespace {
// The lattice search of planSpeedProfile and planStopProfile. With stop_at_end, the end of the
// path is entered only at rest and nothing passes it; the answer is then always the furthest
// standstill at the last step (the end itself when the vehicle can get there and stay).
std::optional<SpeedProfile> searchProfile(const Path3& path, const std::vector<MovingObstacle>& movers,
                                          double now_s, double start_speed_mps, double body_radius_m,
                                          const MotionConfig& motion, const SpeedProfileLimits& limits,
                                          std::string* why, bool stop_at_end) {
  auto fail = [&](const std::string& reason) -> std::optional<SpeedProfile> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (path.size() < 2) return fail("the path has fewer than two points");
  if (!(limits.max_speed_mps > 0.0) || !(limits.max_accel_mps2 > 0.0) || !(limits.step_s > 0.0) ||
      !(limits.max_time_s > 0.0) || !(limits.cell_m > 0.0))
    return fail("speed profile limits must be positive");
  const SpeedProfile geometry(path, {{now_s, 0.0, 0.0}});
  const double length = geometry.length();
  if (!(length > 0.0)) return fail("the path has zero length");

  // The lattice: speeds v·dv (v = 0..nv), dt = dv / a, arc length in units of dv·dt/2.
  const int nv = std::max(
      1, static_cast<int>(std::ceil(limits.max_speed_mps / (limits.max_accel_mps2 * limits.step_s))));
  const double dv = limits.max_speed_mps / nv, dt = dv / limits.max_accel_mps2, unit = 0.5 * dv * dt;
  const int steps = std::max(1, static_cast<int>(std::ceil(limits.max_time_s / dt)));
  long goal = static_cast<long>(std::ceil(length / unit));
  if (goal > 2'000'000) return fail("the path is too long to time");
  if (nv > 100) return fail("max_speed_mps / (max_accel_mps2 * step_s) must be at most 100");
  const int v0 = std::clamp(static_cast<int>(std::lround(std::max(0.0, start_speed_mps) / dv)), 0, nv);
  // Coming to rest, the arc length covered from the start has v0's parity (s = v0 + v_n +
  // 2·(the speeds between)): a stop at the end needs an end of that parity, a unit (about 2 cm)
  // further at most.
  if (stop_at_end && (goal - v0) % 2 != 0) ++goal;
  const int width = nv + 1;
  Search search(geometry, movers, now_s, body_radius_m, motion, limits, dt, steps);
  auto cellOf = [&](long s) { return static_cast<int>(std::min(length, s * unit) / limits.cell_m); };

  // Three passes over the lattice. Forward: every state reachable from the start without
  // entering a blocked cell (kReached). The end: the earliest arrival at the goal, else the
  // furthest standstill at the last step. Backward: the reachable states from which that end
  // is still reachable (kGood). Forward again: the fastest good successor at every step, so the
  // vehicle gets as far as it can as early as it can (it waits close to the conflict, not back
  // at the start, and is off as soon as the way clears).
  // state[k][s * width + v]; each step holds the arc lengths reachable by then (k·2·nv units).
  constexpr std::int8_t kUnreached = 0, kReached = 1, kGood = 2;
  std::vector<std::vector<std::int8_t>> state(steps + 1);
  std::vector<long> extent(steps + 1, 0);
  state[0].assign(width, kUnreached);
  extent[0] = 1;
  state[0][v0] = kReached;
  // With stop_at_end the lattice holds arc lengths up to the end itself, entered only at rest.
  const long last = stop_at_end ? goal + 1 : goal;
  auto allowed = [&](long ns, int next_v) {
    return !stop_at_end || ns < goal || (ns == goal && next_v == 0);
  };
  // The step from (s, v) at step k to speed next_v stays out of blocked cells: every cell it
  // touches, over the whole step.
  auto stepFree = [&](int k, long s, int v, int next_v) {
    const long ns = s + v + next_v;
    if (!allowed(ns, next_v)) return false;
    for (int c = cellOf(s); c <= cellOf(std::min(ns, goal)); ++c)
      if (search.blocked(c, k)) return false;
    return true;
  };
  int end_k = -1;  // the step of the earliest arrival at the goal
  for (int k = 0; k < steps && end_k < 0; ++k) {
    extent[k + 1] = std::min(last, extent[k] + 2L * nv);
    state[k + 1].assign(static_cast<std::size_t>(extent[k + 1]) * width, kUnreached);
    for (long s = 0; s < extent[k]; ++s)
      for (int v = 0; v <= nv; ++v) {
        if (state[k][s * width + v] == kUnreached) continue;
        for (int next_v = std::max(0, v - 1); next_v <= std::min(nv, v + 1); ++next_v) {
          if (!stepFree(k, s, v, next_v)) continue;
          const long ns = s + v + next_v;
          if (!stop_at_end && ns >= goal)
            end_k = k + 1;
          else
            state[k + 1][ns * width + next_v] = kReached;
        }
      }
  }
  const bool arrives = end_k >= 0;
  long stand = -1;  // without an arrival: the furthest standstill at the last step
  if (!arrives) {
    end_k = steps;
    for (long a = extent[steps] - 1; a >= 0 && stand < 0; --a)
      if (state[steps][a * width] != kUnreached) stand = a;
    if (stand < 0)
      return fail("no safe place to stand along the path within " + std::to_string(limits.max_time_s) + " s");
    state[steps][stand * width] = kGood;
  }
  // (s, v) at step k leads to the end by the step to next_v.
  auto leadsToEnd = [&](int k, long s, int v, int next_v) {
    if (!stepFree(k, s, v, next_v)) return false;
    const long ns = s + v + next_v;
    if (!stop_at_end && ns >= goal) return arrives && k + 1 == end_k;
    return k + 1 <= end_k && state[k + 1][ns * width + next_v] == kGood;
  };
  for (int k = end_k - 1; k >= 0; --k)
    for (long s = 0; s < extent[k]; ++s)
      for (int v = 0; v <= nv; ++v) {
        std::int8_t& here = state[k][s * width + v];
        if (here == kUnreached) continue;
        for (int next_v = std::max(0, v - 1); next_v <= std::min(nv, v + 1) && here != kGood; ++next_v)
          if (leadsToEnd(k, s, v, next_v)) here = kGood;
      }

  std::vector<ProfileSample> samples{{now_s, 0.0, v0 * dv}};
  long s = 0;
  int v = v0;
  for (int k = 0; k < end_k; ++k) {
    int chosen = -1;
    for (int next_v = std::min(nv, v + 1); next_v >= std::max(0, v - 1) && chosen < 0; --next_v)
      if (leadsToEnd(k, s, v, next_v)) chosen = next_v;
    if (chosen < 0)
      return fail("internal: the schedule lost its way (a bug)");  // good states always continue
    s += v + chosen;
    v = chosen;
    samples.push_back({now_s + (k + 1) * dt, std::min(length, s * unit), v * dv});
  }
  return SpeedProfile(path, std::move(samples));
}
}  // namespace

std::optional<SpeedProfile> planSpeedProfile(const Path3& path, const std::vector<MovingObstacle>& movers,
                                             double now_s, double start_speed_mps, double body_radius_m,
                                             const MotionConfig& motion, const SpeedProfileLimits& limits,
                                             std::string* why) {
  return searchProfile(path, movers, now_s, start_speed_mps, body_radius_m, motion, limits, why, false);
}

std::optional<SpeedProfile> planStopProfile(const Path3& path, const std::vector<MovingObstacle>& movers,
                                            double now_s, double start_speed_mps, double body_radius_m,
                                            const MotionConfig& motion, const SpeedProfileLimits& limits,
                                            std::string* why) {
  return searchProfile(path, movers, now_s, start_speed_mps, body_radius_m, motion, limits, why, true);
}

}  // namespace mavplan::executive

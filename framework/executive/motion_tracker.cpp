// Moving-obstacle detection and tracking (see motion_tracker.hpp).
#include <mavplan/executive/motion_tracker.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace mavplan::executive {

// ------------------------------------------------------------------ clustering
std::vector<Cluster> clusterPoints(const std::vector<Eigen::Vector3f>& points, const Vec3& sensor,
                                   const MotionConfig& config) {
  // Voxel key: 21 bits per axis (offset so negative cells pack), enough for +-300 km at 0.3 m.
  auto key = [](long x, long y, long z) {
    const long o = 1L << 20;
    return (static_cast<std::uint64_t>(x + o) << 42) | (static_cast<std::uint64_t>(y + o) << 21) |
           static_cast<std::uint64_t>(z + o);
  };
  std::unordered_map<std::uint64_t, std::vector<Vec3>> cells;
  const double inv = 1.0 / config.voxel_m;
  for (const Eigen::Vector3f& pf : points) {
    if (!pf.allFinite()) continue;
    const Vec3 p = pf.cast<double>();
    if (p.z() < config.min_height_m || (p - sensor).norm() > config.max_range_m) continue;
    cells[key(std::lround(std::floor(p.x() * inv)), std::lround(std::floor(p.y() * inv)),
              std::lround(std::floor(p.z() * inv)))]
        .push_back(p);
  }
  std::vector<Cluster> out;
  const long reach_z = std::max(1L, static_cast<long>(std::floor(config.vertical_link_m * inv + 1e-9)));
  std::unordered_map<std::uint64_t, bool> seen;
  seen.reserve(cells.size());
  for (const auto& [k0, unused] : cells) {
    (void)unused;
    if (seen[k0]) continue;
    seen[k0] = true;
    std::vector<std::uint64_t> stack{k0}, members;
    while (!stack.empty()) {
      const std::uint64_t k = stack.back();
      stack.pop_back();
      members.push_back(k);
      const long mask = (1L << 21) - 1, o = 1L << 20;
      const long x = static_cast<long>(k >> 42) - o, y = static_cast<long>((k >> 21) & mask) - o,
                 z = static_cast<long>(k & mask) - o;
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dz = -reach_z; dz <= reach_z; ++dz) {
            const std::uint64_t n = key(x + dx, y + dy, z + dz);
            if (cells.count(n) && !seen[n]) {
              seen[n] = true;
              stack.push_back(n);
            }
          }
    }
    Cluster c;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::uint64_t k : members)
      for (const Vec3& p : cells.at(k)) {
        c.centroid += p;
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        ++c.points;
      }
    if (static_cast<int>(c.points) < config.min_cluster_points) continue;
    if (std::max(hi.x() - lo.x(), hi.y() - lo.y()) > config.max_cluster_extent_m) continue;
    c.centroid /= static_cast<double>(c.points);
    for (std::uint64_t k : members)
      for (const Vec3& p : cells.at(k)) c.radius_m = std::max(c.radius_m, horizontalNorm(p - c.centroid));
    c.z_min = lo.z();
    c.z_max = hi.z();
    double elev_min = 90.0, elev_max = -90.0;  // degrees, seen from the sensor
    for (std::uint64_t k : members)
      for (const Vec3& p : cells.at(k)) {
        const double e = std::atan2(p.z() - sensor.z(), horizontalNorm(p - sensor)) * 180.0 / M_PI;
        elev_min = std::min(elev_min, e);
        elev_max = std::max(elev_max, e);
      }
    if (elev_max >= config.fov_up_deg - config.fov_edge_deg)
      c.z_max = std::numeric_limits<double>::infinity();
    if (elev_min <= config.fov_down_deg + config.fov_edge_deg)
      c.z_min = -std::numeric_limits<double>::infinity();
    out.push_back(c);
  }
  return out;
}

// ------------------------------------------------------------------ tracking
Vec3 MovingObstacle::centerAt(double t_s) const {
  const double dt = t_s - stamp_s;
  const double turn = yaw_rate_rps * dt;
  if (std::abs(turn) < 1e-6) return center + velocity_mps * dt;
  // The integral of the velocity turned by yaw_rate * tau, tau from 0 to dt.
  const double s = std::sin(turn) / yaw_rate_rps, c = (1.0 - std::cos(turn)) / yaw_rate_rps;
  const Vec3& v = velocity_mps;
  return center + Vec3(s * v.x() - c * v.y(), c * v.x() + s * v.y(), v.z() * dt);
}

MotionTracker::MotionTracker(MotionConfig config) : config_(std::move(config)) { config_.validate(); }

void MotionTracker::fitVelocity(Track& track) const {
  track.velocity_valid = false;
  const double t_last = track.history.back().first;
  // The velocity window is the newest part of the history (the turn fit may keep more), and at
  // least three centroids over min_track_span_s: a mover seen again after coasting behind a
  // trunk has only its new ones in the window, and without a velocity it was no mover for three
  // scans (overtaking seed 42: the evasion called it passed, and it hit the vehicle).
  auto first = track.history.begin();
  while (track.history.end() - first > 3 && t_last - first->first > config_.velocity_window_s &&
         t_last - std::next(first)->first >= config_.min_track_span_s)
    ++first;
  const auto n = track.history.end() - first;
  if (n < 3) return;
  const double span = t_last - first->first;
  if (span < config_.min_track_span_s) return;
  double t_mean = 0.0;
  Vec3 c_mean = Vec3::Zero();
  for (auto it = first; it != track.history.end(); ++it) {
    t_mean += it->first;
    c_mean += horizontal(it->second.centroid);
  }
  t_mean /= static_cast<double>(n);
  c_mean /= static_cast<double>(n);
  double stt = 0.0;
  Vec3 stc = Vec3::Zero();
  for (auto it = first; it != track.history.end(); ++it) {
    stt += (it->first - t_mean) * (it->first - t_mean);
    stc += (it->first - t_mean) * (horizontal(it->second.centroid) - c_mean);
  }
  if (stt <= 0.0) return;
  track.velocity = stc / stt;  // horizontal only: the visible height of a trunk changes with range
  track.velocity_valid = true;
  fitTurnRate(track);
  // The slope is the velocity at the window's mean time; on an arc it has turned since.
  const double turn = track.yaw_rate * (t_last - t_mean);
  const Vec3 v = track.velocity;
  track.velocity = Vec3(std::cos(turn) * v.x() - std::sin(turn) * v.y(),
                        std::sin(turn) * v.x() + std::cos(turn) * v.y(), 0.0);
}

// Least squares c0 + c1 tau + c2 tau^2 through the horizontal centroids of the last
// turn_window_s (tau = t - t_last): velocity c1, acceleration 2 c2 at the last stamp; the turn
// rate is (v x a)_z / |v|^2. Needs half the window's span and five centroids.
void MotionTracker::fitTurnRate(Track& track) const {
  track.yaw_rate = 0.0;
  if (!config_.turn_model) return;
  const double t_last = track.history.back().first;
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 3, 2> atb = Eigen::Matrix<double, 3, 2>::Zero();
  int n = 0;
  double span = 0.0;
  for (const auto& [t, c] : track.history) {
    const double tau = t - t_last;
    if (-tau > config_.turn_window_s) continue;
    const Eigen::Vector3d row(1.0, tau, tau * tau);
    ata += row * row.transpose();
    atb += row * Eigen::RowVector2d(c.centroid.x(), c.centroid.y());
    span = std::max(span, -tau);
    ++n;
  }
  if (n < 5 || span < 0.5 * config_.turn_window_s) return;
  const Eigen::Matrix<double, 3, 2> coef = ata.ldlt().solve(atb);
  if (!coef.allFinite()) return;
  const Eigen::Vector2d v = coef.row(1).transpose(), a = 2.0 * coef.row(2).transpose();
  if (v.squaredNorm() < config_.min_speed_mps * config_.min_speed_mps) return;
  const double rate = (v.x() * a.y() - v.y() * a.x()) / v.squaredNorm();
  track.yaw_rate = std::clamp(rate, -config_.max_turn_rate_rps, config_.max_turn_rate_rps);
}

void MotionTracker::update(const PointCloud& scan, const Vec3& sensor) {
  const double t = scan.stamp_s;
  const std::vector<Cluster> clusters = clusterPoints(scan.points, sensor, config_);
  // Greedy nearest association against each track's predicted centroid.
  struct Pair {
    double d;
    std::size_t track, cluster;
  };
  std::vector<Pair> pairs;
  // The established tracks whose predicted centre lies within each cluster's radius, movers
  // and static ones apart: a cluster covering both is a mover merged with a static object (a
  // mover passing a trunk), its centroid lying between the two.
  std::vector<std::vector<std::size_t>> covered_movers(clusters.size()), covered_static(clusters.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const auto& [t_last, c_last] = tracks_[i].history.back();
    const Vec3 predicted =
        horizontal(c_last.centroid) +
        (tracks_[i].velocity_valid ? Vec3(tracks_[i].velocity * (t - t_last)) : Vec3::Zero());
    // Established: a static track with a few centroids; a mover whose velocity comes from a
    // full window (a young mover's is not worth coasting on: occluded seed 26).
    const auto& h = tracks_[i].history;
    const bool mover = isMover(tracks_[i]);
    const bool established =
        mover ? h.back().first - h.front().first >= config_.velocity_window_s - 1e-9 : h.size() >= 3;
    for (std::size_t j = 0; j < clusters.size(); ++j) {
      const double d = horizontalNorm(horizontal(clusters[j].centroid) - predicted);
      if (d < config_.association_gate_m) pairs.push_back({d, i, j});
      if (d <= clusters[j].radius_m && established) (mover ? covered_movers : covered_static)[j].push_back(i);
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<bool> track_used(tracks_.size(), false), cluster_used(clusters.size(), false);
  for (const Pair& p : pairs) {
    if (track_used[p.track] || cluster_used[p.cluster]) continue;
    track_used[p.track] = cluster_used[p.cluster] = true;
    Track& tr = tracks_[p.track];
    tr.last_seen_s = t;
    // A mover merged with a static object: the merged centroid is neither's. Fed to the
    // static track it made a trunk a phantom mover that then followed the real mover out with
    // a velocity of neither (overtaking seed 49); fed to the mover's it slows the mover down
    // to the pair's drift. Every track the cluster covers counts as seen and keeps its own
    // history (the static one stays put, the mover is coasted along its motion), for up to
    // coast_s since the mover's last own centroid.
    const std::vector<std::size_t>& movers_in = covered_movers[p.cluster];
    const std::vector<std::size_t>& static_in = covered_static[p.cluster];
    if (!movers_in.empty() && !static_in.empty() &&
        std::all_of(movers_in.begin(), movers_in.end(),
                    [&](std::size_t i) { return t - tracks_[i].history.back().first <= config_.coast_s; })) {
      for (const std::vector<std::size_t>* group : {&movers_in, &static_in})
        for (std::size_t i : *group) {
          tracks_[i].last_seen_s = t;
          track_used[i] = true;
        }
      continue;
    }
    tr.history.emplace_back(t, clusters[p.cluster]);
    const double keep_s =
        std::max(config_.velocity_window_s, config_.turn_model ? config_.turn_window_s : 0.0);
    while (tr.history.size() > 2 && t - tr.history.front().first > keep_s) tr.history.pop_front();
    fitVelocity(tr);
  }
  for (std::size_t j = 0; j < clusters.size(); ++j)
    if (!cluster_used[j]) {
      Track tr;
      tr.id = next_id_++;
      tr.last_seen_s = t;
      tr.history.emplace_back(t, clusters[j]);
      tracks_.push_back(std::move(tr));
    }
  for (std::size_t i = 0; i < track_used.size(); ++i)  // the new tracks were just seen
    tracks_[i].hidden =
        !track_used[i] && isMover(tracks_[i]) && hiddenFromLidar(tracks_[i], t, sensor, clusters);
  last_scan_s_ = t;
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& tr) {
                                 const double unseen = t - tr.last_seen_s;
                                 return unseen > (tr.hidden
                                                      ? std::max(config_.coast_s, config_.track_timeout_s)
                                                      : config_.track_timeout_s);
                               }),
                tracks_.end());
}

bool MotionTracker::isMover(const Track& track) const {
  if (!track.velocity_valid) return false;
  const double speed = horizontalNorm(track.velocity);
  return speed >= config_.min_speed_mps && speed <= config_.max_speed_mps;
}

bool MotionTracker::hiddenFromLidar(const Track& track, double t, const Vec3& sensor,
                                    const std::vector<Cluster>& clusters) const {
  const auto& [t_last, last] = track.history.back();
  const Vec3 p = horizontal(last.centroid) + track.velocity * (t - t_last);
  double r = 0.0;
  for (const auto& entry : track.history) r = std::max(r, entry.second.radius_m);
  const Vec3 s = horizontal(sensor);
  const double d = horizontalNorm(p - s);
  if (d - r < config_.blind_range_m) return true;
  // Outside the vertical view: the whole body below its bottom edge (or above its top), seen
  // from the body's nearest or farthest side, whichever is the body's best chance of showing.
  const auto elevation = [&](double dz, double towards_view) {
    return std::atan2(dz, std::max(towards_view, 1e-3)) * 180.0 / M_PI;
  };
  const double dz_top = last.z_max - sensor.z(), dz_bottom = last.z_min - sensor.z();
  if (std::isfinite(dz_top) && elevation(dz_top, dz_top < 0 ? d + r : d - r) < config_.fov_down_deg)
    return true;
  if (std::isfinite(dz_bottom) && elevation(dz_bottom, dz_bottom > 0 ? d + r : d - r) > config_.fov_up_deg)
    return true;
  // Behind or inside another cluster: one that is no farther and reaches the line of sight.
  const Vec3 ray = p - s;
  const double len2 = ray.squaredNorm();
  for (const Cluster& c : clusters) {
    const Vec3 q = horizontal(c.centroid);
    // Merged into a cluster that overlaps where it should be (a mover passing a trunk: their
    // points join one cluster whose centroid sits on the trunk, however far either is).
    if (horizontalNorm(q - p) <= c.radius_m + r) return true;
    if (horizontalNorm(q - s) > d + r) continue;
    const double f = len2 > 0.0 ? std::clamp((q - s).dot(ray) / len2, 0.0, 1.0) : 0.0;
    if (horizontalNorm(q - (s + f * ray)) <= c.radius_m + r) return true;
  }
  return false;
}

std::vector<MovingObstacle> MotionTracker::movers() const {
  std::vector<MovingObstacle> out;
  for (const Track& tr : tracks_) {
    if (!isMover(tr)) continue;
    MovingObstacle m;
    m.id = tr.id;
    m.stamp_s = tr.history.back().first;
    m.center = tr.history.back().second.centroid;
    m.velocity_mps = tr.velocity;
    m.yaw_rate_rps = tr.yaw_rate;
    m.z_min = std::numeric_limits<double>::infinity();
    m.z_max = -m.z_min;
    for (const auto& [t, c] : tr.history) {  // the visible face changes scan to scan: take the widest
      m.radius_m = std::max(m.radius_m, c.radius_m);
      m.z_min = std::min(m.z_min, c.z_min);
      m.z_max = std::max(m.z_max, c.z_max);
    }
    // The lidar sees one face and a few rings of it: widen it, and heighten it as much (a
    // vehicle planned to pass just over the crate's seen top came down onto it).
    m.radius_m += config_.inflation_m;
    // Unseen since: where it is grows less certain (the slack in time covers its own line only).
    m.coasted = m.stamp_s < last_scan_s_;
    if (m.coasted) m.radius_m += config_.coast_spread_mps * (last_scan_s_ - m.stamp_s);
    m.z_min -= config_.inflation_m;
    m.z_max += config_.inflation_m;
    out.push_back(m);
  }
  return out;
}

}  // namespace mavplan::executive

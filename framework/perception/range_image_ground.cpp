#include "range_image_ground.hpp"

#include <algorithm>
#include <cmath>

namespace mavplan::perception::detail {

namespace {
constexpr float kDegToRad = static_cast<float>(M_PI / 180.0);
// tan(60 deg): the next return rising steeper than this sits on the same vertical surface.
constexpr float kFootRise = 1.7320508f;
// atan2 to 3e-7 rad (Abramowitz & Stegun 4.4.49 on [0, 1], then octant symmetry): about 1.6x
// faster than std::atan2, and azimuth is the range image's hottest per-point computation.
inline float fastAtan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float mx = std::max(ax, ay);
  if (mx == 0.0f) return 0.0f;
  const float a = std::min(ax, ay) / mx, s = a * a;
  float r =
      a *
      (1.0f + s * (-0.3333314528f +
                   s * (0.1999355085f +
                        s * (-0.1420889944f +
                             s * (0.1065626393f +
                                  s * (-0.0752896400f +
                                       s * (0.0429096138f + s * (-0.0161657367f + s * 0.0028662257f))))))));
  if (ay > ax) r = static_cast<float>(M_PI / 2) - r;
  if (x < 0.0f) r = static_cast<float>(M_PI) - r;
  return y < 0.0f ? -r : r;
}

}  // namespace

RangeImageGround::RangeImageGround(const PipelineConfig& c)
    : rings_(c.lidar.rings),
      columns_(static_cast<int>(std::ceil(360.0 / c.lidar.azimuth_resolution_deg - 1e-9))),
      min_elevation_rad_(static_cast<float>(c.lidar.min_elevation_deg) * kDegToRad),
      ring_spacing_rad_(c.lidar.rings > 1
                            ? static_cast<float>(c.lidar.max_elevation_deg - c.lidar.min_elevation_deg) *
                                  kDegToRad / static_cast<float>(c.lidar.rings - 1)
                            : 0.0f),
      azimuth_resolution_rad_(static_cast<float>(c.lidar.azimuth_resolution_deg) * kDegToRad),
      tan_max_slope_(static_cast<float>(std::tan(c.range_max_slope_deg * M_PI / 180.0))),
      max_step_m_(static_cast<float>(c.range_max_step_m)),
      representative_(static_cast<std::size_t>(rings_) * columns_, -1),
      representative_range_(representative_.size(), 0.0f),
      cell_ground_(representative_.size(), 0) {}

std::int32_t RangeImageGround::cellOf(const Eigen::Vector3f& p, float range_m) const {
  if (!(range_m > 0.0f)) return -1;
  const float elevation = std::asin(std::clamp(p.z() / range_m, -1.0f, 1.0f));
  int ring = 0;
  if (ring_spacing_rad_ > 0.0f) {
    // Nearest ring; a point more than half a spacing beyond the outer rings is not on any.
    ring = static_cast<int>(std::lround((elevation - min_elevation_rad_) / ring_spacing_rad_));
    if (ring < 0 || ring >= rings_) return -1;
  } else if (std::abs(elevation - min_elevation_rad_) > 2.0f * kDegToRad) {
    return -1;  // a single-ring lidar: accept within 2 deg of its elevation
  }
  const float azimuth = fastAtan2(p.y(), p.x()) + static_cast<float>(M_PI);  // [0, 2 pi]
  int column = static_cast<int>(azimuth / azimuth_resolution_rad_);
  if (column >= columns_) column -= columns_;  // azimuth == 2 pi wraps to column 0
  if (column < 0) column = 0;
  return column * rings_ + ring;
}

void RangeImageGround::label(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<std::int32_t>& cell, const Eigen::Matrix3f& world_from_sensor,
                             std::vector<std::uint8_t>& ground) {
  std::fill(representative_.begin(), representative_.end(), -1);
  std::fill(cell_ground_.begin(), cell_ground_.end(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::int32_t c = cell[i];
    if (c < 0) continue;
    const float r = points[i].squaredNorm();
    if (representative_[c] < 0 || r < representative_range_[c]) {
      representative_[c] = static_cast<std::int32_t>(i);
      representative_range_[c] = r;
    }
  }

  // Slope test against the last ground return of the column, not merely the previous return:
  // after an obstacle occluded part of the column, the ground beyond it is still recognised
  // (with a height step of at most max_step_m from the ground before it).
  auto slopeOk = [this](const Eigen::Vector3f& from, const Eigen::Vector3f& to) {
    const Eigen::Vector3f d = to - from;
    return std::abs(d.z()) <= tan_max_slope_ * std::sqrt(d.x() * d.x() + d.y() * d.y());
  };
  for (int col = 0; col < columns_; ++col) {
    const std::int32_t* rep = &representative_[static_cast<std::size_t>(col) * rings_];
    std::uint8_t* label = &cell_ground_[static_cast<std::size_t>(col) * rings_];
    bool have_ground = false, previous_ground = false;
    Eigen::Vector3f last_ground = Eigen::Vector3f::Zero();
    for (int ring = 0; ring < rings_; ++ring) {
      if (rep[ring] < 0) continue;
      const Eigen::Vector3f q = world_from_sensor * points[rep[ring]];  // levelled, sensor-centred
      bool is_ground = false;
      if (!have_ground) {
        // Start of the ground: the lowest return below the sensor whose next return up the
        // column continues at a ground-like slope (Bogoslavskyi's start condition).
        int next = ring + 1;
        while (next < rings_ && rep[next] < 0) ++next;
        if (q.z() < 0.0f && next < rings_) is_ground = slopeOk(q, world_from_sensor * points[rep[next]]);
      } else {
        is_ground =
            slopeOk(last_ground, q) && (previous_ground || std::abs(q.z() - last_ground.z()) <= max_step_m_);
      }
      if (is_ground) {
        // The foot of a vertical surface (a wall's lowest return a few cm above the ground)
        // continues at a ground-like slope from the ground before it; the return above it
        // on the same surface gives it away.
        int next = ring + 1;
        while (next < rings_ && rep[next] < 0) ++next;
        if (next < rings_) {
          const Eigen::Vector3f d = world_from_sensor * points[rep[next]] - q;
          if (d.z() > kFootRise * std::sqrt(d.x() * d.x() + d.y() * d.y())) is_ground = false;
        }
      }
      if (is_ground) {
        have_ground = true;
        last_ground = q;
        label[ring] = 1;
      }
      previous_ground = is_ground;
    }
  }

  // A real lidar has one return per cell; in a denser cloud the other points of a ground cell
  // are ground only at the representative's height (so a wall point sharing the cell stays).
  const Eigen::RowVector3f up = world_from_sensor.row(2);
  ground.assign(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::int32_t c = cell[i];
    if (c < 0 || !cell_ground_[c]) continue;
    const std::int32_t r = representative_[c];
    ground[i] = r == static_cast<std::int32_t>(i) || std::abs(up.dot(points[i] - points[r])) <= max_step_m_;
  }
}

}  // namespace mavplan::perception::detail

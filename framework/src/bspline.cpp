#include <mavplan/bspline.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mavplan {

BSpline::BSpline(Path3 control_points, int degree) : points_(std::move(control_points)) {
  if (points_.empty()) throw std::invalid_argument("BSpline needs at least one control point");
  if (degree < 1) throw std::invalid_argument("BSpline degree must be >= 1");
  // A spline of degree p needs p + 1 control points; with fewer, lower the degree.
  degree_ = std::min<int>(degree, static_cast<int>(points_.size()) - 1);
  const std::size_t n = points_.size();
  if (degree_ == 0) return;
  // Chord-length parameters, then knots by de Boor's averaging; clamped at both ends.
  std::vector<double> t(n, 0.0);
  double total = 0.0;
  for (std::size_t i = 1; i < n; ++i) t[i] = total += (points_[i] - points_[i - 1]).norm();
  for (std::size_t i = 0; i < n; ++i) t[i] = total > 0.0 ? t[i] / total : static_cast<double>(i) / (n - 1);
  knots_.assign(n + degree_ + 1, 0.0);
  for (std::size_t j = 1; j + degree_ < n; ++j) {
    double sum = 0.0;
    for (int k = 0; k < degree_; ++k) sum += t[j + k];
    knots_[j + degree_] = sum / degree_;
  }
  std::fill(knots_.end() - degree_ - 1, knots_.end(), 1.0);
}

std::size_t BSpline::span(double u) const {
  const std::size_t n = points_.size();
  if (!(u < knots_[n])) return n - 1;  // also NaN: never an out-of-range span
  // The knot span [knots_[k], knots_[k+1]) holding u, for k in [degree, n - 1].
  auto it = std::upper_bound(knots_.begin() + degree_, knots_.begin() + n + 1, u);
  return static_cast<std::size_t>(it - knots_.begin()) - 1;
}

Vec3 BSpline::at(double u) const {
  if (degree_ == 0) return points_.front();
  u = std::clamp(u, 0.0, 1.0);
  const std::size_t k = span(u);
  // de Boor's algorithm: the Cox-de Boor recursion evaluated on the p + 1 active points.
  std::vector<Vec3> d(points_.begin() + (k - degree_), points_.begin() + k + 1);
  for (int r = 1; r <= degree_; ++r) {
    for (int j = degree_; j >= r; --j) {
      const std::size_t i = k - degree_ + j;
      const double denom = knots_[i + degree_ - r + 1] - knots_[i];
      const double alpha = denom > 0.0 ? (u - knots_[i]) / denom : 0.0;
      d[j] = (1.0 - alpha) * d[j - 1] + alpha * d[j];
    }
  }
  return d[degree_];
}

Path3 BSpline::sample(std::size_t count) const {
  count = std::max<std::size_t>(count, 2);
  Path3 out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) out.push_back(at(static_cast<double>(i) / (count - 1)));
  out.front() = points_.front();
  out.back() = points_.back();
  return out;
}

Path3 densify(const Path3& path, double max_segment_m) {
  if (path.size() < 2 || !(max_segment_m > 0.0)) return path;
  Path3 out{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Vec3 a = path[i - 1], b = path[i];
    const auto pieces = static_cast<std::size_t>(std::ceil((b - a).norm() / max_segment_m));
    for (std::size_t k = 1; k < pieces; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / pieces));
    out.push_back(b);
  }
  return out;
}

}  // namespace mavplan

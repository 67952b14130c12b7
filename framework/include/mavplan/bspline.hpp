#pragma once
// The paper's normalised polynomial B-spline (Cox-de Boor recursion), used to smooth planned
// paths and, later, the target trajectory. Clamped (open) knots, so the curve starts at the
// first control point and ends at the last; elsewhere it approximates the control polygon
// (it stays inside the convex hull of each `degree + 1` consecutive control points).
#include <mavplan/geometry.hpp>

#include <vector>

namespace mavplan {

class BSpline {
 public:
  // `degree` 2 is the paper's quadratic spline (its basis q_{j,3} has order 3). Knots are
  // spaced by chord length, so uneven waypoint spacing does not bunch the curve.
  BSpline(Path3 control_points, int degree = 2);

  // Point at parameter u in [0, 1].
  Vec3 at(double u) const;
  // `count` >= 2 points at equal parameter steps, first and last exactly the end points.
  Path3 sample(std::size_t count) const;

  int degree() const { return degree_; }
  const Path3& controlPoints() const { return points_; }
  // The clamped knot vector (controlPoints().size() + degree() + 1 values in [0, 1]); empty
  // for a single control point.
  const std::vector<double>& knots() const { return knots_; }

 private:
  std::size_t span(double u) const;
  Path3 points_;
  std::vector<double> knots_;
  int degree_;
};

// Inserts points so that no segment is longer than `max_segment_m` (each segment split evenly).
Path3 densify(const Path3& path, double max_segment_m);

}  // namespace mavplan

#include <mavplan/geometry.hpp>

namespace mavplan {

double pathLength(const Path3& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

}  // namespace mavplan

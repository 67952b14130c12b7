#include "sphere_voxels.hpp"

namespace mavplan::perception::detail {

bool SphereVoxels::begin(const Eigen::Vector3f& centre, float radius, float leaf) {
  inverse_leaf_ = 1.0f / leaf;
  points_ = 0;
  std::int64_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    // One spare voxel each side: a point that passes the caller's float sphere test may lie an
    // ulp outside centre ± radius, and must still land in its own voxel, not be clamped.
    first_[a] = floorIndex(centre[a] - radius) - 1;
    n_[a] = floorIndex(centre[a] + radius) + 1 - first_[a] + 1;
    cells *= n_[a];
    if (cells > kMaxDenseCells) return false;
  }
  if (slot_of_cell_.size() < static_cast<std::size_t>(cells))
    slot_of_cell_.resize(static_cast<std::size_t>(cells), kUnused);
  return true;
}

void SphereVoxels::addInside(const std::vector<Eigen::Vector3f>& cloud, const Eigen::Vector3f& centre,
                             float radius2) {
  // Consecutive lidar points mostly share a voxel: the voxel's sums are carried in locals while
  // they do, and written back when the voxel changes. Adding to memory instead chained every
  // point on the previous one's store (a store-to-load forward per point). The additions are
  // the same, in the same order, so the sums are bit for bit those of adding one by one.
  // The run's voxel as scaled coordinates [lo, lo + 1): x * inverse leaf lies in it exactly when
  // floorIndex(x) is its index (the same float product, compared with whole floats), so the
  // test costs three compares instead of three floors and the index arithmetic.
  std::uint32_t run_slot = kUnused;
  Eigen::Vector3f run_lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f run_hi = run_lo;
  Sum run{0.0f, 0.0f, 0.0f, 0.0f};
  std::size_t added = 0;
  const float inverse_leaf = inverse_leaf_;
  for (const Eigen::Vector3f& w : cloud) {
    if ((w - centre).squaredNorm() > radius2) continue;
    ++added;
    const Eigen::Vector3f v = w * inverse_leaf;
    if (!(v.x() >= run_lo.x() && v.x() < run_hi.x() && v.y() >= run_lo.y() && v.y() < run_hi.y() &&
          v.z() >= run_lo.z() && v.z() < run_hi.z())) {
      if (run_slot != kUnused) sums_[run_slot] = run;
      const std::int64_t cell = cellOf(w);
      std::uint32_t& slot = slot_of_cell_[static_cast<std::size_t>(cell)];
      if (slot == kUnused) {
        slot = static_cast<std::uint32_t>(sums_.size());
        sums_.push_back({0.0f, 0.0f, 0.0f, 0.0f});
        touched_.push_back(static_cast<std::uint32_t>(cell));
      }
      run_slot = slot;
      run = sums_[slot];
      for (int a = 0; a < 3; ++a) {
        const std::int64_t k = floorIndex(w[a]);
        // Whole floats only while exact (|k| < 2^24); beyond, every point takes this path.
        const bool exact = k > -(std::int64_t{1} << 24) && k < (std::int64_t{1} << 24);
        run_lo[a] = exact ? static_cast<float>(k) : std::numeric_limits<float>::infinity();
        run_hi[a] = exact ? static_cast<float>(k + 1) : -std::numeric_limits<float>::infinity();
      }
    }
    run.x += w.x();
    run.y += w.y();
    run.z += w.z();
    run.count += 1.0f;
  }
  if (run_slot != kUnused) sums_[run_slot] = run;
  points_ += added;
}

void SphereVoxels::finish(Cloud& out) {
  out.clear();
  out.points.reserve(sums_.size());
  for (const Sum& s : sums_) out.points.emplace_back(s.x / s.count, s.y / s.count, s.z / s.count);
  out.width = static_cast<std::uint32_t>(out.points.size());
  out.height = 1;
  out.is_dense = true;
  for (std::uint32_t cell : touched_) slot_of_cell_[cell] = kUnused;
  touched_.clear();
  sums_.clear();
}

}  // namespace mavplan::perception::detail

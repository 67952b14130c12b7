#include <mavplan/errors.hpp>
#include <mavplan/perception/cloud_pipeline.hpp>

#include "pcl_stages.hpp"
#include "range_image_ground.hpp"
#include "sphere_voxels.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

namespace mavplan::perception {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point& t) {
  const Clock::time_point now = Clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - t).count();
  t = now;
  return ms;
}

}  // namespace

struct CloudPipeline::Impl {
  PipelineConfig config;
  std::optional<detail::RangeImageGround> range_ground;

  // The merge buffer: `merge_scans` slots of world-frame points, oldest overwritten first.
  // Slots keep their capacity, so steady-state scans allocate nothing.
  std::vector<std::vector<Eigen::Vector3f>> scans;
  std::size_t next_slot = 0;
  std::size_t buffered = 0;

  // Scratch reused between calls.
  std::vector<std::int32_t> cells;
  std::vector<std::uint8_t> ground_mask;
  detail::Cloud::Ptr cropped = std::make_shared<detail::Cloud>();
  detail::Cloud::Ptr voxels = std::make_shared<detail::Cloud>();
  detail::DenseVoxelScratch dense;
  detail::SphereVoxels sphere;

  explicit Impl(PipelineConfig c) : config(std::move(c)) {
    validate(config);
    if (config.ground == GroundRemoval::RangeImage) range_ground.emplace(config);
    scans.resize(config.merge_scans);
  }
};

CloudPipeline::CloudPipeline(PipelineConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
CloudPipeline::~CloudPipeline() = default;
CloudPipeline::CloudPipeline(CloudPipeline&&) noexcept = default;
CloudPipeline& CloudPipeline::operator=(CloudPipeline&&) noexcept = default;

const PipelineConfig& CloudPipeline::config() const { return impl_->config; }
std::size_t CloudPipeline::bufferedScans() const { return impl_->buffered; }

void CloudPipeline::reset() {
  for (auto& s : impl_->scans) s.clear();
  impl_->next_slot = 0;
  impl_->buffered = 0;
}

PipelineResult CloudPipeline::process(const PointCloud& sensor_frame, const Pose& sensor_pose,
                                      std::optional<Vec3> vehicle_position) {
  Impl& im = *impl_;
  const PipelineConfig& c = im.config;
  const Clock::time_point start = Clock::now();
  Clock::time_point t = start;

  const Vec3 centre = vehicle_position.value_or(sensor_pose.position);
  if (!sensor_pose.position.allFinite() || !sensor_pose.orientation.coeffs().allFinite() ||
      !centre.allFinite() || sensor_pose.orientation.norm() < 1e-9)
    throw Error(
        "CloudPipeline::process: the sensor pose or vehicle position is not finite (or the orientation "
        "quaternion is zero)");

  // Clouds are float: 1e6 m from the origin a float still resolves 6 cm; beyond, voxel indices
  // and distances stop meaning anything.
  constexpr double kMaxCoordinate_m = 1e6;
  if (sensor_pose.position.cwiseAbs().maxCoeff() > kMaxCoordinate_m ||
      centre.cwiseAbs().maxCoeff() > kMaxCoordinate_m)
    throw Error(
        "CloudPipeline::process: the sensor pose or vehicle position is more than 1e6 m from the origin");

  PipelineResult result;
  result.cloud.stamp_s = sensor_frame.stamp_s;
  const std::vector<Eigen::Vector3f>& in = sensor_frame.points;
  result.input_points = in.size();

  const Eigen::Matrix3d rotation = sensor_pose.orientation.normalized().toRotationMatrix();
  // (A huge finite coordinate squares to +inf: not a self hit, and the crop drops it.)
  const float min_range2 = static_cast<float>(c.min_range_m * c.min_range_m);
  const double keep_radius = c.obs_avoid_distance_m + c.merge_margin_m;
  const float keep_radius2 = static_cast<float>(keep_radius * keep_radius);
  const float crop_radius2 = static_cast<float>(c.obs_avoid_distance_m * c.obs_avoid_distance_m);
  // Float arithmetic relative to the crop centre: the numbers stay small (precise), and float
  // is what the clouds store anyway. Only the final world coordinate adds the centre back.
  const Eigen::Matrix3f rotation_f = rotation.cast<float>();
  const Eigen::Vector3f sensor_from_centre = (sensor_pose.position - centre).cast<float>();
  const Eigen::Vector3f centre_f = centre.cast<float>();

  // Crop and downsample fused: each buffered point inside the crop sphere goes straight into
  // the voxel sums, with the same voxels and centroids as cropping first (sphere_voxels.hpp).
  // Not with PCL's filter, nor when the sphere's box holds more voxels than a dense grid may
  // (then crop into a cloud, then filter it).
  const float leaf = static_cast<float>(c.resolution_m);
  const bool fused = c.voxel_filter == VoxelFilter::Dense &&
                     im.sphere.begin(centre_f, static_cast<float>(c.obs_avoid_distance_m), leaf);

  // The slot of the oldest scan is refilled with this one (its capacity is reused).
  std::vector<Eigen::Vector3f>& slot = im.scans[im.next_slot];
  slot.clear();
  auto keep = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3f rel = rotation_f * p + sensor_from_centre;
    if (rel.squaredNorm() > keep_radius2) return;
    slot.push_back(rel + centre_f);
  };

  // --- 1. transform (+ range-image ground, which needs sensor-frame rings and columns) ------
  constexpr std::int32_t kDropped = -2;
  if (im.range_ground) {
    im.cells.resize(in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Eigen::Vector3f& p = in[i];
      if (!p.allFinite()) {
        ++result.nonfinite_dropped;
        im.cells[i] = kDropped;
        continue;
      }
      const float r2 = p.squaredNorm();
      if (r2 < min_range2) {
        ++result.min_range_dropped;
        im.cells[i] = kDropped;
        continue;
      }
      im.cells[i] = im.range_ground->cellOf(p, std::sqrt(r2));
    }
    im.range_ground->label(in, im.cells, rotation.cast<float>(), im.ground_mask);
    result.timings.ground_ms = msSince(t);
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (im.cells[i] == kDropped) continue;
      if (im.ground_mask[i]) {
        ++result.ground_removed;
        continue;
      }
      keep(in[i]);
    }
  } else {
    for (const Eigen::Vector3f& p : in) {
      // One test passes the usual point: a finite r2 at or beyond the minimum range implies
      // finite coordinates (a NaN or an infinity makes r2 NaN or +inf). The rest are sorted out
      // after it, as before: non-finite, then self hits; a finite point whose r2 overflows is
      // kept here and dropped by the keep radius.
      const float r2 = p.squaredNorm();
      if (r2 >= min_range2 && r2 <= std::numeric_limits<float>::max()) {
        keep(p);
      } else if (!p.allFinite()) {
        ++result.nonfinite_dropped;
      } else if (r2 < min_range2) {
        ++result.min_range_dropped;
      } else {
        keep(p);
      }
    }
  }
  result.timings.transform_ms = msSince(t);

  // --- 2. merge: the scan is in its slot; advance the circular buffer -----------------------
  im.next_slot = (im.next_slot + 1) % im.scans.size();
  if (im.buffered < im.scans.size()) ++im.buffered;
  result.timings.merge_ms = msSince(t);

  // --- 3. crop every buffered scan to the sphere around the *current* centre ----------------
  // (the slots that are filled are exactly the `buffered` ones before next_slot, cyclically;
  // k = 0 is this scan)
  auto buffered_scan = [&](std::size_t k) -> const std::vector<Eigen::Vector3f>& {
    return im.scans[(im.next_slot + im.scans.size() - 1 - k) % im.scans.size()];
  };
  if (fused) {
    for (std::size_t k = 0; k < im.buffered; ++k)
      im.sphere.addInside(buffered_scan(k), centre_f, crop_radius2);
    result.merged_points = im.sphere.points();
    result.timings.crop_ms = msSince(t);
    im.sphere.finish(*im.voxels);
    result.timings.downsample_ms = msSince(t);
  } else {
    // --- 4. (unfused) downsample the cropped cloud --------------------------------------
    detail::Cloud& cropped = *im.cropped;
    cropped.clear();
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector3f hi = -lo;
    for (std::size_t k = 0; k < im.buffered; ++k)
      for (const Eigen::Vector3f& w : buffered_scan(k)) {
        if ((w - centre_f).squaredNorm() > crop_radius2) continue;
        cropped.points.emplace_back(w.x(), w.y(), w.z());
        lo = lo.cwiseMin(w);
        hi = hi.cwiseMax(w);
      }
    cropped.width = static_cast<std::uint32_t>(cropped.points.size());
    cropped.height = 1;
    cropped.is_dense = true;  // every point is finite by construction
    result.merged_points = cropped.size();
    result.timings.crop_ms = msSince(t);
    if (c.voxel_filter == VoxelFilter::Pcl ||
        !detail::denseVoxelDownsample(cropped, leaf, lo, hi, im.dense, *im.voxels))
      detail::voxelDownsample(im.cropped, leaf, lo, hi, *im.voxels);
    result.timings.downsample_ms = msSince(t);
  }

  // --- 5. ground (height / ransac work on the voxel cloud) ----------------------------------
  detail::Cloud::Ptr out = im.voxels;
  if (c.ground == GroundRemoval::Height) {
    result.ground_removed = detail::removeBelowHeight(*out, c.ground_height_m);
  } else if (c.ground == GroundRemoval::Ransac) {
    result.ground_removed = detail::removeRansacGround(out, c, sensor_pose.position);
  }
  result.timings.ground_ms += msSince(t);

  // --- 6. outliers --------------------------------------------------------------------------
  if (c.outlier_removal) result.outliers_removed = detail::removeOutliers(out, c);
  result.timings.outlier_ms = msSince(t);

  result.cloud.points.reserve(out->size());
  for (const pcl::PointXYZ& p : out->points) result.cloud.points.emplace_back(p.x, p.y, p.z);
  result.timings.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return result;
}

}  // namespace mavplan::perception

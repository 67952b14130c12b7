// Stage timings of the cloud pipeline on a real scan, for every ground method:
//   build/bin/mavplan_perception_bench [SCAN.dat[.bz2]] [--iterations N] [--merge N] [--config
//   perception.yaml]
// Default scan: liboctomap's example (88,206 points, sensor at the origin). Each iteration
// feeds the scan as seen from one of a few poses (it is re-expressed in that pose's sensor
// frame, so the transform stage does real work) through a pipeline with a full merge buffer.
// Prints median / p90 per stage in ms (a benchmark, not a test: nothing is asserted).
#include <mavplan/config.hpp>
#include <mavplan/map_file.hpp>
#include <mavplan/perception/cloud_pipeline.hpp>
#include <mavplan/stats.hpp>

#include <time.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

using namespace mavplan;  // quantile: mavplan/stats.hpp
using namespace mavplan::perception;

namespace {

// This thread's CPU time: unlike wall time, not inflated when other processes share the cores.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

}  // namespace

int main(int argc, char** argv) try {
  std::string scan_path = "/usr/share/doc/liboctomap-dev/examples/data/scan.dat.bz2";
  std::string config_path;
  int iterations = 200;
  long merge_override = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--iterations" && i + 1 < argc) {
      iterations = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--merge" && i + 1 < argc) {
      merge_override = std::atol(argv[++i]);
    } else if (arg == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (arg == "--help" || arg == "-h" || (!arg.empty() && arg[0] == '-')) {
      std::printf("usage: %s [SCAN.dat[.bz2]] [--iterations N] [--merge N] [--config perception.yaml]\n",
                  argv[0]);
      return arg == "--help" || arg == "-h" ? 0 : 2;
    } else {
      scan_path = arg;
    }
  }
  PipelineConfig base;
  if (!config_path.empty())
    base = readPipelineConfig(ConfigNode::loadFile(config_path).required("perception"));
  if (merge_override > 0) base.merge_scans = static_cast<std::size_t>(merge_override);

  // All scans of the file merged into one world-frame cloud (the example has one).
  PointCloud world;
  for (const Scan& s : readScanDat(scan_path))
    world.points.insert(world.points.end(), s.cloud.points.begin(), s.cloud.points.end());

  // Poses around the original sensor position; the scan re-expressed in each sensor frame.
  std::vector<Pose> poses;
  for (int k = 0; k < 4; ++k) {
    Pose p;
    p.position = Vec3(0.5 * k, -0.3 * k, 0.1 * k);
    p.orientation = Eigen::AngleAxisd(0.4 * k, Vec3::UnitZ()) * Eigen::AngleAxisd(0.02 * k, Vec3::UnitX());
    poses.push_back(p);
  }
  std::vector<PointCloud> sensor_clouds;
  for (const Pose& p : poses) {
    PointCloud c;
    const Eigen::Matrix3f rt = p.orientation.toRotationMatrix().transpose().cast<float>();
    const Eigen::Vector3f t = p.position.cast<float>();
    c.points.reserve(world.points.size());
    for (const auto& w : world.points) c.points.push_back(rt * (w - t));
    sensor_clouds.push_back(std::move(c));
  }

  std::printf("scan %s: %zu points, %d iterations, merge %zu, %.1f m sphere, %.2f m voxels\n\n",
              scan_path.c_str(), world.points.size(), iterations, base.merge_scans, base.obs_avoid_distance_m,
              base.resolution_m);
  std::printf(
      "| ground | cropped points | out points | transform | merge | crop | downsample | ground | outliers | "
      "total (median) | total (p90) | CPU (median) |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (GroundRemoval g :
       {GroundRemoval::None, GroundRemoval::Height, GroundRemoval::Ransac, GroundRemoval::RangeImage}) {
    for (bool outliers : {false, true}) {
      PipelineConfig c = base;
      c.ground = g;
      c.outlier_removal = outliers;
      CloudPipeline pipeline(c);
      std::vector<double> tr, me, cr, ds, gr, ou, to, cpu;
      std::size_t out_points = 0, merged = 0;
      for (int i = 0; i < iterations + static_cast<int>(c.merge_scans); ++i) {
        const std::size_t k = static_cast<std::size_t>(i) % poses.size();
        const double cpu0 = threadCpuMs();
        const PipelineResult r = pipeline.process(sensor_clouds[k], poses[k]);
        const double cpu_ms = threadCpuMs() - cpu0;
        if (i < static_cast<int>(c.merge_scans)) continue;  // buffer filling
        tr.push_back(r.timings.transform_ms);
        me.push_back(r.timings.merge_ms);
        cr.push_back(r.timings.crop_ms);
        ds.push_back(r.timings.downsample_ms);
        gr.push_back(r.timings.ground_ms);
        ou.push_back(r.timings.outlier_ms);
        to.push_back(r.timings.total_ms);
        cpu.push_back(cpu_ms);
        out_points = r.cloud.points.size();
        merged = r.merged_points;
      }
      std::printf("| %s%s | %zu | %zu | %.3f | %.4f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |\n",
                  toString(g), outliers ? " + outliers" : "", merged, out_points, quantile(tr, 0.5),
                  quantile(me, 0.5), quantile(cr, 0.5), quantile(ds, 0.5), quantile(gr, 0.5),
                  quantile(ou, 0.5), quantile(to, 0.5), quantile(to, 0.9), quantile(cpu, 0.5));
    }
  }
  std::printf(
      "\n(stage medians in ms of wall time; CPU: this thread's CPU time per scan, robust to other load;\n"
      "'out points' from the last iteration)\n");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "mavplan_perception_bench: error: %s\n", e.what());
  return 2;
}

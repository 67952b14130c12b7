#include "bench_mapping.hpp"

#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/map.hpp>
#include <mavplan/map_file.hpp>
#include <mavplan/perception/cloud_pipeline.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/svg.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <random>
#include <sstream>

namespace mavplan::bench {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct BackendSpec {
  std::string name;  // label in the output
  std::string type;  // plugin type
  std::optional<ConfigNode> params;
  // false: the pipeline's cropped + downsampled cloud (default). true: the raw scan, only
  // transformed to the world frame (NaN dropped) -- how OctoMap is usually fed, with its own
  // max_range_m and discretisation; its timing then counts that transform instead.
  bool raw_input = false;
};

struct MappingSpec {
  int runs = 5;
  int queries = 10000;
  int query_batch = 32;
  double query_radius_m = 0.3;  // isFree / isSegmentFree sphere
  double segment_length_m = 1.0;
  std::string real_scan_file;
  int real_poses = 20;
  int vlp_scans = 40;
  perception::PipelineConfig pipeline;
  std::vector<BackendSpec> backends;
};

MappingSpec readSpec(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  root.allowOnly({"kind", "runs", "queries", "query_batch", "query_radius_m", "segment_length_m", "scans",
                  "perception", "backends", "description"});
  if (root.required("kind").asString() != "mapping")
    throw ConfigError(root.required("kind").where() + ": this runner handles `kind: mapping` only");
  MappingSpec s;
  s.runs = static_cast<int>(root.required("runs").asInt(1, 1000));
  s.queries = static_cast<int>(root.required("queries").asInt(1, 100000000));
  s.query_batch = static_cast<int>(root.getInt("query_batch", 32, 1, 4096));
  s.query_radius_m = root.getDouble("query_radius_m", 0.3, 0.0, 100.0);
  s.segment_length_m = root.getDouble("segment_length_m", 1.0, 0.0, 100.0);
  const ConfigNode scans = root.required("scans");
  scans.allowOnly({"real", "vlp16"});
  if (auto real = scans.optional("real")) {
    real->allowOnly({"file", "poses"});
    s.real_scan_file = real->resolvePath(real->required("file").asString());
    s.real_poses = static_cast<int>(real->required("poses").asInt(1, 100000));
  }
  if (auto vlp = scans.optional("vlp16")) {
    vlp->allowOnly({"count"});
    s.vlp_scans = static_cast<int>(vlp->required("count").asInt(0, 100000));
  } else {
    s.vlp_scans = 0;
  }
  if (auto p = root.optional("perception")) s.pipeline = perception::readPipelineConfig(*p);
  for (const ConfigNode& b : root.required("backends").elements()) {
    b.allowOnly({"name", "type", "params", "input"});
    BackendSpec backend{b.required("name").asString(), b.required("type").asString(), b.optional("params")};
    if (auto input = b.optional("input")) backend.raw_input = input->asChoice({"pipeline", "raw"}) == "raw";
    s.backends.push_back(std::move(backend));
  }
  if (s.backends.empty())
    throw ConfigError(root.required("backends").where() + ": needs at least one backend");
  return s;
}

// ---- Scans (sensor frame) with their sensor poses -------------------------------------------

struct SensorScan {
  PointCloud cloud;  // sensor frame
  Pose pose;
};

// The real scan from `count` poses: on a 1 m circle, yawing all the way round, slightly tilted.
std::vector<SensorScan> realScans(const std::string& file, int count) {
  const std::vector<Scan> scans = readScanDat(file);
  if (scans.empty()) throw std::runtime_error(file + ": no scan in the file");
  // scan.dat's first scan is taken at the origin, so its world points are sensor-frame points.
  const Eigen::Isometry3d world_to_sensor =
      (Eigen::Translation3d(scans[0].sensor_pose.position) * scans[0].sensor_pose.orientation).inverse();
  PointCloud local;
  for (const auto& p : scans[0].cloud.points)
    local.points.push_back((world_to_sensor * p.cast<double>()).cast<float>());
  std::vector<SensorScan> out;
  for (int i = 0; i < count; ++i) {
    const double a = 2.0 * M_PI * i / count;
    SensorScan s;
    s.cloud = local;
    s.pose.position = Vec3(std::cos(a), std::sin(a), 0.2 * std::sin(3 * a));
    s.pose.orientation = Eigen::AngleAxisd(a, Vec3::UnitZ()) *
                         Eigen::AngleAxisd(0.05 * std::sin(a), Vec3::UnitY()) *
                         Eigen::AngleAxisd(0.05 * std::cos(a), Vec3::UnitX());
    out.push_back(std::move(s));
  }
  return out;
}

// A VLP-16-like scan: 16 rings from -15 to +15 deg, 0.2 deg azimuth (28,800 rays), ray cast
// against a ground plane, boxes and vertical cylinders (trees), 1 cm range noise, 100 m range.
struct SyntheticScene {
  struct Box {
    Vec3 lo, hi;
  };
  struct Cylinder {
    Eigen::Vector2d c;
    double r, z0, z1;
  };
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;

  SyntheticScene() {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 30; ++i) {  // trees either side of a 25 m corridor
      const double x = -3.0 + 31.0 * u(rng), y = (i % 2 ? 1.0 : -1.0) * (1.5 + 4.0 * u(rng));
      cylinders.push_back({Eigen::Vector2d(x, y), 0.15 + 0.25 * u(rng), 0.0, 3.0 + 4.0 * u(rng)});
    }
    for (int i = 0; i < 8; ++i) {
      const Vec3 c(25.0 * u(rng), (i % 2 ? 1.0 : -1.0) * (2.0 + 3.0 * u(rng)), 0.0);
      const Vec3 h(0.3 + u(rng), 0.3 + u(rng), 0.5 + 1.5 * u(rng));
      boxes.push_back({c - Vec3(h.x(), h.y(), 0.0), c + Vec3(h.x(), h.y(), 2.0 * h.z())});
    }
    boxes.push_back({Vec3(10.0, 1.2, 0.0), Vec3(10.4, 6.0, 2.5)});  // a wall across one side
  }

  double cast(const Vec3& o, const Vec3& d, double max_range) const {
    double best = max_range;
    if (d.z() < -1e-9) best = std::min(best, -o.z() / d.z());  // ground z = 0
    for (const Box& b : boxes) {
      double t0 = 0.0, t1 = best;
      for (int i = 0; i < 3 && t0 <= t1; ++i) {
        if (std::abs(d[i]) < 1e-12) {
          if (o[i] < b.lo[i] || o[i] > b.hi[i]) t0 = t1 + 1.0;
          continue;
        }
        double ta = (b.lo[i] - o[i]) / d[i], tb = (b.hi[i] - o[i]) / d[i];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 <= t1 && t0 > 0.0) best = std::min(best, t0);
    }
    for (const Cylinder& c : cylinders) {
      const Eigen::Vector2d oc = o.head<2>() - c.c, dd = d.head<2>();
      const double a = dd.squaredNorm(), b = 2.0 * oc.dot(dd), k = oc.squaredNorm() - c.r * c.r;
      const double disc = b * b - 4.0 * a * k;
      if (a < 1e-12 || disc < 0.0) continue;
      const double t = (-b - std::sqrt(disc)) / (2.0 * a);
      const double z = o.z() + t * d.z();
      if (t > 0.0 && t < best && z >= c.z0 && z <= c.z1) best = t;
    }
    return best;
  }
};

std::vector<SensorScan> vlp16Scans(int count) {
  const SyntheticScene scene;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<SensorScan> out;
  constexpr double kMaxRange = 100.0;
  for (int i = 0; i < count; ++i) {
    SensorScan s;
    s.pose.position = Vec3(0.5 * i, 0.3 * std::sin(0.3 * i), 1.0);
    s.pose.orientation = Eigen::AngleAxisd(0.1 * std::sin(0.2 * i), Vec3::UnitZ());
    const Eigen::Matrix3d rot = s.pose.orientation.toRotationMatrix();
    for (int ring = 0; ring < 16; ++ring) {
      const double el = (-15.0 + 2.0 * ring) * M_PI / 180.0;
      for (int col = 0; col < 1800; ++col) {
        const double az = col * 0.2 * M_PI / 180.0;
        const Vec3 d_sensor(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        const double range = scene.cast(s.pose.position, rot * d_sensor, kMaxRange);
        if (range >= kMaxRange) continue;  // no return
        s.cloud.points.push_back(((range + noise(rng)) * d_sensor).cast<float>());
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

// ---- Statistics and output ------------------------------------------------------------------

struct Summary {
  double median = 0, p90 = 0, p99 = 0;
  std::size_t count = 0;
};

Summary summarize(std::vector<double> v) {
  Summary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
  };
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p90 = at(0.9);
  s.p99 = at(0.99);
  return s;
}

double median(std::vector<double> v) { return summarize(std::move(v)).median; }

// Samples of one metric: metric -> values.
using Samples = std::map<std::string, std::vector<double>>;

// Histogram with a logarithmic time axis: the backends differ by orders of magnitude, and
// preemption outliers on a loaded machine would squash a linear axis.
void histogramSvg(const std::string& path, const std::string& title,
                  const std::map<std::string, std::vector<double>>& series) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (const auto& [name, v] : series)
    for (double x : v)
      if (x > 0.0) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
  if (!(hi > 0.0)) lo = 0.001, hi = 1.0;
  lo = std::pow(10.0, std::floor(std::log10(lo)));
  hi = std::pow(10.0, std::ceil(std::log10(hi)));
  if (hi <= lo) hi = lo * 10.0;
  constexpr int kBins = 60;
  constexpr double W = 760, H = 380, L = 60, R = 20, T = 40, B = 50;
  const double span = std::log(hi / lo);
  const auto bin = [&](double x) {
    return std::clamp(static_cast<int>(std::log(std::max(x, lo) / lo) / span * kBins), 0, kBins - 1);
  };
  SvgDocument svg(W, H);
  svg.rect(0, 0, W, H, R"(fill="white")");
  svg.text(W / 2, 22, title, R"(font-family="sans-serif" font-size="15")", "middle");
  std::map<std::string, std::vector<int>> counts;
  int max_count = 1;
  for (const auto& [name, v] : series) {
    auto& c = counts[name];
    c.assign(kBins, 0);
    for (double x : v) ++c[bin(x)];
    for (int n : c) max_count = std::max(max_count, n);
  }
  const double pw = W - L - R, ph = H - T - B;
  svg.line(L, T + ph, L + pw, T + ph, R"(stroke="black")");
  svg.line(L, T, L, T + ph, R"(stroke="black")");
  for (double decade = lo; decade <= hi * 1.0001; decade *= 10.0)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = decade * m;
      if (v > hi * 1.0001) break;
      const double x = L + pw * std::log(v / lo) / span;
      svg.line(x, T + ph, x, T + ph + (m == 1.0 ? 6 : 3), R"(stroke="black")");
      std::ostringstream label;
      label << v;
      svg.text(x, T + ph + 17, label.str(), R"(font-family="sans-serif" font-size="10")", "middle");
    }
  svg.text(L + pw / 2, H - 12, "per-scan insertion time incl. crop + downsample (ms, log scale)",
           R"(font-family="sans-serif" font-size="12")", "middle");
  svg.beginGroup("transform=\"rotate(-90 16 " + std::to_string(T + ph / 2) + ")\"");
  svg.text(16, T + ph / 2, "scans", R"(font-family="sans-serif" font-size="12")", "middle");
  svg.endGroup();
  svg.text(L - 6, T + 4, std::to_string(max_count), R"(font-family="sans-serif" font-size="11")", "end");
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};
  int k = 0;
  for (const auto& [name, c] : counts) {
    const std::string colour = colours[k % 6];
    for (int i = 0; i < kBins; ++i) {
      if (c[i] == 0) continue;
      const double h = ph * c[i] / max_count;
      svg.rect(L + pw * i / kBins, T + ph - h, pw / kBins, h,
               "fill=\"" + colour + "\" fill-opacity=\"0.5\" stroke=\"" + colour + "\"");
    }
    const Summary s = summarize(series.at(name));
    std::ostringstream legend;
    legend << std::fixed << std::setprecision(3) << name << ": median " << s.median << " ms, p90 " << s.p90
           << ", p99 " << s.p99 << " (n=" << s.count << ")";
    svg.rect(L + pw - 400, T + 8 + 18 * k, 10, 10, "fill=\"" + colour + "\"");
    svg.text(L + pw - 385, T + 17 + 18 * k, legend.str(), R"(font-family="sans-serif" font-size="11")");
    ++k;
  }
  svg.save(path);
}

// Times `queries` calls of f(i) in batches; each sample is a batch's mean per call (ns).
template <class F>
std::vector<double> timeQueries(int queries, int batch, F&& f) {
  std::vector<double> samples;
  volatile std::size_t sink = 0;
  for (int start = 0; start < queries; start += batch) {
    const int end = std::min(queries, start + batch);
    const auto t0 = Clock::now();
    std::size_t acc = 0;
    for (int i = start; i < end; ++i) acc += f(i);
    const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
    sink = sink + acc;
    samples.push_back(ns / (end - start));
  }
  return samples;
}

}  // namespace

int runMappingBench(const std::string& bench_yaml, const std::string& out_dir, std::ostream& log) {
  const MappingSpec spec = readSpec(bench_yaml);
  std::filesystem::create_directories(out_dir);
  const PluginCatalog catalog(PluginCatalog::searchPath());
  std::vector<ParamValues> params;
  for (const BackendSpec& b : spec.backends)
    params.push_back(readPluginParams(b.params, catalog.find(PluginKind::Map, b.type).cls->params));

  std::map<std::string, std::vector<SensorScan>> scenarios;
  if (!spec.real_scan_file.empty()) scenarios["real"] = realScans(spec.real_scan_file, spec.real_poses);
  if (spec.vlp_scans > 0) scenarios["vlp16"] = vlp16Scans(spec.vlp_scans);
  for (const auto& [name, scans] : scenarios)
    log << "scenario " << name << ": " << scans.size() << " scans of " << scans.front().cloud.points.size()
        << " points\n";

  std::ofstream csv(out_dir + "/results.csv");
  csv << "run,scenario,backend,metric,unit,median,p90,p99,count\n";
  std::ofstream per_scan(out_dir + "/scans.csv");
  per_scan << "run,scenario,backend,scan,points_in,points_inserted,prep_ms,map_insert_ms\n";
  // scenario -> backend -> metric -> per-run medians; and all insertion samples for the SVGs.
  std::map<std::string, std::map<std::string, std::map<std::string, std::vector<double>>>> per_run;
  std::map<std::string, std::map<std::string, std::vector<double>>> insert_all;  // backend -> scenario
  std::mt19937 rng(2024);

  for (int run = 0; run < spec.runs; ++run) {
    for (const auto& [scenario, scans] : scenarios) {
      std::vector<std::shared_ptr<ObstacleMap>> maps;
      for (std::size_t b = 0; b < spec.backends.size(); ++b)
        maps.push_back(makeMap(catalog.find(PluginKind::Map, spec.backends[b].type), params[b]));
      // One pipeline per backend, so each backend's per-scan time is its own crop + downsample
      // plus its own insert (noise from other processes is not shared between backends).
      std::vector<perception::CloudPipeline> pipelines;
      for (std::size_t b = 0; b < maps.size(); ++b) pipelines.emplace_back(spec.pipeline);
      std::vector<Samples> samples(maps.size());
      std::size_t processed_points = 0;
      for (std::size_t i = 0; i < scans.size(); ++i) {
        // Rotate the order so no backend always runs first (cache warmth, turbo).
        for (std::size_t k = 0; k < maps.size(); ++k) {
          const std::size_t b = (i + k) % maps.size();
          const auto t0 = Clock::now();
          PointCloud cloud;
          if (spec.backends[b].raw_input) {
            const Eigen::Isometry3f to_world =
                (Eigen::Translation3d(scans[i].pose.position) * scans[i].pose.orientation).cast<float>();
            cloud.points.reserve(scans[i].cloud.points.size());
            for (const auto& p : scans[i].cloud.points)
              if (p.allFinite()) cloud.points.push_back(to_world * p);
          } else {
            cloud = pipelines[b].process(scans[i].cloud, scans[i].pose).cloud;
            if (b == 0) processed_points += cloud.points.size();
          }
          const double prep_ms = msSince(t0);
          const auto t1 = Clock::now();
          maps[b]->insert(cloud, scans[i].pose);
          const double insert_ms = msSince(t1);
          per_scan << run << ',' << scenario << ',' << spec.backends[b].name << ',' << i << ','
                   << scans[i].cloud.points.size() << ',' << cloud.points.size() << ',' << prep_ms << ','
                   << insert_ms << '\n';
          samples[b]["pipeline_ms"].push_back(prep_ms);
          samples[b]["map_insert_ms"].push_back(insert_ms);
          samples[b]["insert_total_ms"].push_back(prep_ms + insert_ms);
        }
      }
      // Queries on the final snapshot, within the crop sphere around the last pose; the same
      // points for every backend.
      const Vec3 centre = scans.back().pose.position;
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      std::vector<Vec3> points, dirs;
      while (static_cast<int>(points.size()) < spec.queries) {
        const Vec3 v(u(rng), u(rng), u(rng));
        if (v.norm() > 1.0) continue;
        points.push_back(centre + spec.pipeline.obs_avoid_distance_m * v);
        Vec3 d(u(rng), u(rng), u(rng));
        dirs.push_back(d.normalized() * spec.segment_length_m);
      }
      const RobotBody body = RobotBody::sphere(spec.query_radius_m);
      for (std::size_t b = 0; b < maps.size(); ++b) {
        const ObstacleQueryPtr q = maps[b]->snapshot();
        samples[b]["isfree_ns"] = timeQueries(spec.queries, spec.query_batch,
                                              [&](int i) { return q->isFree(points[i], body) ? 1u : 0u; });
        samples[b]["segment_ns"] = timeQueries(spec.queries, spec.query_batch, [&](int i) {
          return q->isSegmentFree(points[i], points[i] + dirs[i], body) ? 1u : 0u;
        });
        samples[b]["nearest_ns"] = timeQueries(spec.queries, spec.query_batch, [&](int i) {
          const auto n = q->nearestObstacle(points[i]);
          return n ? 1u : 0u;
        });
        const std::string& name = spec.backends[b].name;
        for (const auto& [metric, values] : samples[b]) {
          const Summary s = summarize(values);
          const std::string unit = metric.substr(metric.rfind('_') + 1);
          csv << run << ',' << scenario << ',' << name << ',' << metric << ',' << unit << ',' << s.median
              << ',' << s.p90 << ',' << s.p99 << ',' << s.count << '\n';
          per_run[scenario][name][metric].push_back(s.median);
        }
        auto& all = insert_all[name][scenario];
        all.insert(all.end(), samples[b]["insert_total_ms"].begin(), samples[b]["insert_total_ms"].end());
      }
      log << "run " << run + 1 << "/" << spec.runs << " " << scenario << ": "
          << processed_points / scans.size() << " points per scan after crop + downsample\n";
    }
  }

  // Summary: medians over runs, and each run's ratios of the first backend (the R-tree map)
  // against the others, then the median ratio.
  std::ofstream sum(out_dir + "/summary.csv");
  sum << "scenario,backend,metric,median_over_runs,min_run,max_run,runs\n";
  log << std::fixed;
  for (const auto& [scenario, backends] : per_run) {
    log << "\n== " << scenario << " (median over " << spec.runs << " runs of each run's median)\n";
    log << std::left << std::setw(20) << "backend" << std::right << std::setw(14) << "insert+pipe ms"
        << std::setw(12) << "insert ms" << std::setw(12) << "prep ms" << std::setw(12) << "isFree ns"
        << std::setw(12) << "segment ns" << std::setw(12) << "nearest ns" << '\n';
    for (const BackendSpec& b : spec.backends) {
      const auto& m = backends.at(b.name);
      for (const auto& [metric, values] : m) {
        sum << scenario << ',' << b.name << ',' << metric << ',' << median(values) << ','
            << *std::min_element(values.begin(), values.end()) << ','
            << *std::max_element(values.begin(), values.end()) << ',' << values.size() << '\n';
      }
      log << std::left << std::setw(20) << b.name << std::right << std::setprecision(3) << std::setw(14)
          << median(m.at("insert_total_ms")) << std::setw(12) << median(m.at("map_insert_ms"))
          << std::setw(12) << median(m.at("pipeline_ms")) << std::setprecision(0) << std::setw(12)
          << median(m.at("isfree_ns")) << std::setw(12) << median(m.at("segment_ns")) << std::setw(12)
          << median(m.at("nearest_ns")) << '\n';
    }
    const std::string& first = spec.backends.front().name;
    for (std::size_t b = 1; b < spec.backends.size(); ++b) {
      const std::string& other = spec.backends[b].name;
      for (const char* metric : {"insert_total_ms", "map_insert_ms"}) {
        std::vector<double> ratios;
        const auto& x = backends.at(first).at(metric);
        const auto& y = backends.at(other).at(metric);
        for (std::size_t r = 0; r < x.size(); ++r) ratios.push_back(y[r] / x[r]);
        sum << scenario << ',' << other << "/" << first << ',' << metric << "_ratio," << median(ratios) << ','
            << *std::min_element(ratios.begin(), ratios.end()) << ','
            << *std::max_element(ratios.begin(), ratios.end()) << ',' << ratios.size() << '\n';
        log << std::setprecision(2) << "  " << other << " / " << first << " " << metric << ": "
            << median(ratios) << "x (runs: " << *std::min_element(ratios.begin(), ratios.end()) << " .. "
            << *std::max_element(ratios.begin(), ratios.end()) << ")\n";
      }
    }
  }
  for (const auto& [backend, series] : insert_all)
    histogramSvg(out_dir + "/insert_" + backend + ".svg", backend + ": per-scan insertion time", series);
  // All backends on one axis, per scenario: the paper's side-by-side comparison.
  std::map<std::string, std::map<std::string, std::vector<double>>> by_scenario;
  for (const auto& [backend, series] : insert_all)
    for (const auto& [scenario, values] : series) by_scenario[scenario][backend] = values;
  for (const auto& [scenario, series] : by_scenario)
    histogramSvg(out_dir + "/insert_" + scenario + "_all_backends.svg",
                 scenario + " scans: per-scan insertion time, all backends", series);
  log << "\nwrote " << out_dir
      << "/results.csv, summary.csv, insert_<backend>.svg, insert_<scenario>_all_backends.svg\n";
  return 0;
}

}  // namespace mavplan::bench

#include "mapping.hpp"

#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>
#include <mavplan/map.hpp>
#include <mavplan/map_file.hpp>
#include <mavplan/perception/cloud_pipeline.hpp>
#include <mavplan/plugin_loader.hpp>
#include <mavplan/svg.hpp>

#include <nlohmann/json.hpp>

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

namespace mavplan::bench::mapping {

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
  double timeout_s = 600.0;     // wall time of one unit's process (mavplan bench)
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
                  "perception", "backends", "description", "timeout_s"});
  if (root.required("kind").asString() != "mapping")
    throw ConfigError(root.required("kind").where() + ": this runner handles `kind: mapping` only");
  MappingSpec s;
  s.runs = static_cast<int>(root.required("runs").asInt(1, 1000));
  s.queries = static_cast<int>(root.required("queries").asInt(1, 100000000));
  s.query_batch = static_cast<int>(root.getInt("query_batch", 32, 1, 4096));
  s.timeout_s = root.getDouble("timeout_s", 600.0, 1.0, 1e6);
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

std::vector<std::string> sourcesOf(const MappingSpec& spec) {
  std::vector<std::string> out;
  if (!spec.real_scan_file.empty()) out.push_back("real");
  if (spec.vlp_scans > 0) out.push_back("vlp16");
  return out;
}

std::vector<MappingUnit> unitsOf(const MappingSpec& spec) {
  const std::vector<std::string> sources = sourcesOf(spec);
  std::vector<MappingUnit> units;
  for (int run = 0; run < spec.runs; ++run)
    for (const std::string& source : sources) units.push_back({units.size(), run, source});
  return units;
}

// Backends resolved against the catalog (unknown type or bad params: ConfigError).
struct Backends {
  PluginCatalog catalog{PluginCatalog::searchPath()};
  std::vector<ParamValues> params;
  explicit Backends(const MappingSpec& spec) {
    for (const BackendSpec& b : spec.backends)
      params.push_back(readPluginParams(b.params, catalog.find(PluginKind::Map, b.type).cls->params));
  }
};

MappingUnitRecord runUnit(const MappingSpec& spec, const Backends& backends, const MappingUnit& unit,
                          const std::vector<SensorScan>& scans) {
  MappingUnitRecord rec;
  rec.index = unit.index;
  rec.run = unit.run;
  rec.source = unit.source;
  rec.scans = scans.size();
  std::vector<std::shared_ptr<ObstacleMap>> maps;
  for (std::size_t b = 0; b < spec.backends.size(); ++b)
    maps.push_back(
        makeMap(backends.catalog.find(PluginKind::Map, spec.backends[b].type), backends.params[b]));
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
      rec.scan_rows.push_back({spec.backends[b].name, static_cast<int>(i), scans[i].cloud.points.size(),
                               cloud.points.size(), prep_ms, insert_ms});
      samples[b]["pipeline_ms"].push_back(prep_ms);
      samples[b]["map_insert_ms"].push_back(insert_ms);
      samples[b]["insert_total_ms"].push_back(prep_ms + insert_ms);
    }
  }
  // scans.csv order: by scan, then backend in file order (independent of the rotation).
  std::map<std::string, std::size_t> backend_at;
  for (std::size_t b = 0; b < spec.backends.size(); ++b) backend_at[spec.backends[b].name] = b;
  std::stable_sort(rec.scan_rows.begin(), rec.scan_rows.end(), [&](const auto& a, const auto& c) {
    return a.scan != c.scan ? a.scan < c.scan : backend_at[a.backend] < backend_at[c.backend];
  });
  rec.points_per_scan = scans.empty() ? 0 : processed_points / scans.size();
  // Queries on the final snapshot, within the crop sphere around the last pose; the same
  // points for every backend, drawn from the unit's own seeded stream (so a unit reproduces
  // alone, in any process and any shard).
  std::seed_seq seq{2024u, static_cast<unsigned>(unit.run), static_cast<unsigned>(unit.index)};
  std::mt19937 rng(seq);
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
    for (const auto& [metric, values] : samples[b]) {
      const Summary s = summarize(values);
      rec.metrics.push_back({spec.backends[b].name, metric, metric.substr(metric.rfind('_') + 1), s.median,
                             s.p90, s.p99, s.count});
    }
  }
  return rec;
}

std::vector<SensorScan> scansFor(const MappingSpec& spec, const std::string& source) {
  return source == "real" ? realScans(spec.real_scan_file, spec.real_poses) : vlp16Scans(spec.vlp_scans);
}

MappingLayout layoutOf(const MappingSpec& spec) {
  MappingLayout l;
  for (const BackendSpec& b : spec.backends) l.backends.push_back(b.name);
  l.sources = sourcesOf(spec);
  l.runs = spec.runs;
  l.timeout_s = spec.timeout_s;
  return l;
}

}  // namespace

MappingLayout planMappingBench(const std::string& bench_yaml, std::vector<MappingUnit>& units) {
  const MappingSpec spec = readSpec(bench_yaml);
  const Backends backends(spec);  // every type and its params checked here
  (void)backends;
  if (!spec.real_scan_file.empty() && !std::filesystem::exists(spec.real_scan_file))
    throw ConfigError(bench_yaml + ": scans: real: file not found: " + spec.real_scan_file);
  if (sourcesOf(spec).empty())
    throw ConfigError(bench_yaml + ": scans: needs `real` or `vlp16` with count > 0");
  units = unitsOf(spec);
  MappingLayout layout = layoutOf(spec);
  layout.description = ConfigNode::loadFile(bench_yaml).getString("description", "");
  return layout;
}

MappingUnitRecord runMappingUnit(const std::string& bench_yaml, std::size_t index) {
  const MappingSpec spec = readSpec(bench_yaml);
  const std::vector<MappingUnit> units = unitsOf(spec);
  if (index >= units.size())
    throw ConfigError(bench_yaml + ": mapping unit " + std::to_string(index) + " out of range (" +
                      std::to_string(units.size()) + " units)");
  const Backends backends(spec);
  return runUnit(spec, backends, units[index], scansFor(spec, units[index].source));
}

std::string unitRecordToJson(const MappingUnitRecord& r) {
  nlohmann::json j = {{"index", r.index},
                      {"run", r.run},
                      {"source", r.source},
                      {"failure", r.failure},
                      {"scans", r.scans},
                      {"points_per_scan", r.points_per_scan},
                      {"metrics", nlohmann::json::array()},
                      {"scan_rows", nlohmann::json::array()}};
  for (const auto& m : r.metrics)
    j["metrics"].push_back({m.backend, m.metric, m.unit, m.median, m.p90, m.p99, m.count});
  for (const auto& s : r.scan_rows)
    j["scan_rows"].push_back({s.backend, s.scan, s.points_in, s.points_inserted, s.prep_ms, s.map_insert_ms});
  return j.dump();
}

MappingUnitRecord unitRecordFromJson(const std::string& text, const std::string& where) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    MappingUnitRecord r;
    r.index = j.at("index");
    r.run = j.at("run");
    r.source = j.at("source");
    r.failure = j.at("failure");
    r.scans = j.at("scans");
    r.points_per_scan = j.at("points_per_scan");
    for (const auto& m : j.at("metrics"))
      r.metrics.push_back({m.at(0), m.at(1), m.at(2), m.at(3), m.at(4), m.at(5), m.at(6)});
    for (const auto& s : j.at("scan_rows"))
      r.scan_rows.push_back({s.at(0), s.at(1), s.at(2), s.at(3), s.at(4), s.at(5)});
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not a mapping unit record: " + e.what());
  }
}

void writeMappingOutputs(const std::string& out_dir, const MappingLayout& layout,
                         const std::vector<MappingUnitRecord>& records, const std::string& header_md,
                         std::ostream& log) {
  std::filesystem::create_directories(out_dir);
  std::ofstream csv(out_dir + "/results.csv");
  csv << "run,scenario,backend,metric,unit,median,p90,p99,count\n";
  std::ofstream per_scan(out_dir + "/scans.csv");
  per_scan << "run,scenario,backend,scan,points_in,points_inserted,prep_ms,map_insert_ms\n";
  // source -> backend -> metric -> run -> the run's median; and all insertion samples.
  std::map<std::string, std::map<std::string, std::map<std::string, std::map<int, double>>>> per_run;
  std::map<std::string, std::map<std::string, std::vector<double>>> insert_all;  // backend -> source
  std::vector<const MappingUnitRecord*> failed;
  for (const MappingUnitRecord& r : records) {
    if (!r.failure.empty()) {
      failed.push_back(&r);
      continue;
    }
    for (const auto& s : r.scan_rows) {
      per_scan << r.run << ',' << r.source << ',' << s.backend << ',' << s.scan << ',' << s.points_in << ','
               << s.points_inserted << ',' << s.prep_ms << ',' << s.map_insert_ms << '\n';
      insert_all[s.backend][r.source].push_back(s.prep_ms + s.map_insert_ms);
    }
    for (const auto& m : r.metrics) {
      csv << r.run << ',' << r.source << ',' << m.backend << ',' << m.metric << ',' << m.unit << ','
          << m.median << ',' << m.p90 << ',' << m.p99 << ',' << m.count << '\n';
      per_run[r.source][m.backend][m.metric][r.run] = m.median;
    }
  }
  auto values = [](const std::map<int, double>& by_run) {
    std::vector<double> v;
    for (const auto& [run, x] : by_run) v.push_back(x);
    return v;
  };
  auto metricOf = [&](const std::string& source, const std::string& backend, const std::string& metric) {
    const auto& s = per_run[source][backend];
    const auto it = s.find(metric);
    return it == s.end() ? std::vector<double>{} : values(it->second);
  };
  auto med = [](const std::vector<double>& v) { return v.empty() ? NAN : median(v); };

  // Summary: medians over runs, and each run's ratios of the first backend against the others,
  // then the median ratio (only runs where both were measured).
  std::ofstream sum(out_dir + "/summary.csv");
  sum << "scenario,backend,metric,median_over_runs,min_run,max_run,runs\n";
  std::ofstream md(out_dir + "/summary.md");
  md << header_md << "\n";
  log << std::fixed;
  for (const std::string& source : layout.sources) {
    if (!per_run.count(source)) continue;
    std::size_t runs = 0;
    for (const auto& r : records) runs += r.failure.empty() && r.source == source;
    log << "\n== " << source << " (median over " << runs << " runs of each run's median)\n";
    log << std::left << std::setw(20) << "backend" << std::right << std::setw(14) << "insert+pipe ms"
        << std::setw(12) << "insert ms" << std::setw(12) << "prep ms" << std::setw(12) << "isFree ns"
        << std::setw(12) << "segment ns" << std::setw(12) << "nearest ns" << '\n';
    md << "## " << source << " scans (median over " << runs << " runs of each run's median)\n\n"
       << "| backend | insertion incl. crop + downsample, ms | map insert only, ms | prep, ms | isFree, ns | "
          "isSegmentFree, ns | nearestObstacle, ns |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
    for (const std::string& b : layout.backends) {
      if (!per_run[source].count(b)) continue;
      for (const auto& [metric, by_run] : per_run[source][b]) {
        const std::vector<double> v = values(by_run);
        sum << source << ',' << b << ',' << metric << ',' << median(v) << ','
            << *std::min_element(v.begin(), v.end()) << ',' << *std::max_element(v.begin(), v.end()) << ','
            << v.size() << '\n';
      }
      const double total = med(metricOf(source, b, "insert_total_ms")),
                   insert = med(metricOf(source, b, "map_insert_ms")),
                   prep = med(metricOf(source, b, "pipeline_ms")),
                   isfree = med(metricOf(source, b, "isfree_ns")),
                   segment = med(metricOf(source, b, "segment_ns")),
                   nearest = med(metricOf(source, b, "nearest_ns"));
      log << std::left << std::setw(20) << b << std::right << std::setprecision(3) << std::setw(14) << total
          << std::setw(12) << insert << std::setw(12) << prep << std::setprecision(0) << std::setw(12)
          << isfree << std::setw(12) << segment << std::setw(12) << nearest << '\n';
      std::ostringstream row;
      row << std::fixed << "| `" << b << "` | " << std::setprecision(3) << total << " | " << insert << " | "
          << prep << " | " << std::setprecision(0) << isfree << " | " << segment << " | " << nearest
          << " |\n";
      md << row.str();
    }
    const std::string& first = layout.backends.front();
    std::ostringstream ratios_md;
    for (std::size_t b = 1; b < layout.backends.size(); ++b) {
      const std::string& other = layout.backends[b];
      for (const char* metric : {"insert_total_ms", "map_insert_ms"}) {
        std::vector<double> ratios;
        const auto& x = per_run[source][first][metric];
        const auto& y = per_run[source][other][metric];
        for (const auto& [run, xv] : x)
          if (y.count(run)) ratios.push_back(y.at(run) / xv);
        if (ratios.empty()) continue;
        const double lo = *std::min_element(ratios.begin(), ratios.end()),
                     hi = *std::max_element(ratios.begin(), ratios.end());
        sum << source << ',' << other << "/" << first << ',' << metric << "_ratio," << median(ratios) << ','
            << lo << ',' << hi << ',' << ratios.size() << '\n';
        log << std::setprecision(2) << "  " << other << " / " << first << " " << metric << ": "
            << median(ratios) << "x (runs: " << lo << " .. " << hi << ")\n";
        ratios_md << std::fixed << std::setprecision(2) << "| " << other << " / " << first << " | " << metric
                  << " | " << median(ratios) << "x | " << lo << " .. " << hi << " |\n";
      }
    }
    if (!ratios_md.str().empty())
      md << "\nRatios measured side by side within each run (median over runs, range):\n\n"
            "| backends | metric | ratio | runs range |\n| --- | --- | ---: | --- |\n"
         << ratios_md.str();
    md << "\n";
  }
  if (!failed.empty()) {
    md << "## Failed units\n\n| index | run | source | reason |\n| ---: | ---: | --- | --- |\n";
    for (const MappingUnitRecord* r : failed)
      md << "| " << r->index << " | " << r->run << " | " << r->source << " | " << r->failure << " |\n";
    md << "\n";
  }
  md << "Per-scan times: `scans.csv`; per-run p90 / p99: `results.csv`; histograms: `insert_*.svg`.\n";
  for (const auto& [backend, series] : insert_all)
    histogramSvg(out_dir + "/insert_" + backend + ".svg", backend + ": per-scan insertion time", series);
  // All backends on one axis, per source: the paper's side-by-side comparison.
  std::map<std::string, std::map<std::string, std::vector<double>>> by_source;
  for (const auto& [backend, series] : insert_all)
    for (const auto& [source, v] : series) by_source[source][backend] = v;
  for (const auto& [source, series] : by_source)
    histogramSvg(out_dir + "/insert_" + source + "_all_backends.svg",
                 source + " scans: per-scan insertion time, all backends", series);
  log << "\nwrote " << out_dir
      << "/results.csv, scans.csv, summary.csv, summary.md, insert_<backend>.svg, "
         "insert_<scenario>_all_backends.svg\n";
}

int runMappingBench(const std::string& bench_yaml, const std::string& out_dir, std::ostream& log) {
  std::vector<MappingUnit> units;
  const MappingLayout layout = planMappingBench(bench_yaml, units);
  const MappingSpec spec = readSpec(bench_yaml);
  const Backends backends(spec);
  std::map<std::string, std::vector<SensorScan>> scans;  // generated once per source here
  for (const std::string& source : layout.sources) {
    scans[source] = scansFor(spec, source);
    log << "scenario " << source << ": " << scans[source].size() << " scans of "
        << scans[source].front().cloud.points.size() << " points\n";
  }
  std::vector<MappingUnitRecord> records;
  for (const MappingUnit& unit : units) {
    records.push_back(runUnit(spec, backends, unit, scans[unit.source]));
    log << "run " << unit.run + 1 << "/" << spec.runs << " " << unit.source << ": "
        << records.back().points_per_scan << " points per scan after crop + downsample\n";
  }
  writeMappingOutputs(
      out_dir, layout, records,
      "# Mapping benchmark\n\nCommand: `mavplan_map_bench " + bench_yaml + " " + out_dir + "`\n", log);
  return 0;
}

}  // namespace mavplan::bench::mapping

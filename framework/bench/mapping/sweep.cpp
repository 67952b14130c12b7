// `mavplan bench` kind: mapping: the units of mapping/mapping.hpp on the shared process pool
// (common/process_pool.hpp), sharding, and `bench merge` of mapping directories.
#include "sweep.hpp"

#include "../common/common.hpp"
#include "../common/process_pool.hpp"
#include "mapping.hpp"

#include <mavplan/config.hpp>
#include <mavplan/errors.hpp>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

namespace mavplan::bench::mapping {

namespace fs = std::filesystem;
namespace mb = ::mavplan::bench::mapping;  // the mapping runner (mapping.hpp)
using mb::MappingLayout;
using mb::MappingUnit;
using mb::MappingUnitRecord;

namespace {

struct MappingManifest : ManifestHeader {  // kind "mapping"
  std::size_t total_units = 0, planned = 0;
  MappingLayout layout;
};

std::string fingerprintOf(const std::string& file) { return bench::textFingerprint({bench::readText(file)}); }

std::string toJson(const MappingManifest& m) {
  nlohmann::json j;
  writeManifestHeader(j, m);
  j["total_units"] = m.total_units;
  j["planned"] = m.planned;
  j["backends"] = m.layout.backends;
  j["sources"] = m.layout.sources;
  j["runs"] = m.layout.runs;
  j["description"] = m.layout.description;
  j["timeout_s"] = m.layout.timeout_s;
  return j.dump(2);
}

MappingManifest manifestFrom(const std::string& path) {
  try {
    const nlohmann::json j = nlohmann::json::parse(bench::readText(path));
    if (j.value("kind", std::string()) != "mapping")
      throw ConfigError(path + ": not a kind: mapping manifest");
    MappingManifest m;
    static_cast<ManifestHeader&>(m) = readManifestHeader(j);
    m.total_units = j.at("total_units");
    m.planned = j.at("planned");
    m.layout.backends = j.at("backends").get<std::vector<std::string>>();
    m.layout.sources = j.at("sources").get<std::vector<std::string>>();
    m.layout.runs = j.at("runs");
    m.layout.description = j.at("description");
    m.layout.timeout_s = j.at("timeout_s");
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path + ": not a mapping bench manifest: " + e.what());
  }
}

std::string headerMd(const MappingManifest& m, std::size_t finished, bool incomplete) {
  std::ostringstream s;
  s << "# " << m.bench_name << " (kind: mapping)\n\n"
    << (m.layout.description.empty() ? "" : m.layout.description + "\n\n") << "Command: `" << m.command
    << "`  \nMachine: " << m.host << ", " << m.cpu << "; started " << m.started_at
    << " UTC  \nUnits (run x scan source): " << finished << " of " << m.planned
    << (incomplete ? " (**incomplete**)" : "") << "; backends: ";
  for (std::size_t i = 0; i < m.layout.backends.size(); ++i)
    s << (i ? ", " : "") << "`" << m.layout.backends[i] << "`" << (i == 0 ? " (reference)" : "");
  s << "\n\nTimes are wall clock on this machine: they differ between sweeps and are only comparable within "
       "a run (the ratios). Counts (scans, points, queries) are the same in every sweep.\n";
  return s.str();
}

void writeAll(const std::string& out, const MappingManifest& m, const std::vector<MappingUnitRecord>& records,
              bool interrupted) {
  const bool incomplete = interrupted || records.size() < m.planned;
  mb::writeMappingOutputs(out, m.layout, records, headerMd(m, records.size(), incomplete), std::cout);
}

MappingUnitRecord failedRecord(const MappingUnit& u, const std::string& why) {
  MappingUnitRecord r;
  r.index = u.index;
  r.run = u.run;
  r.source = u.source;
  r.failure = why;
  return r;
}

void writeRecord(const std::string& path, const MappingUnitRecord& r) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << mb::unitRecordToJson(r) << "\n";
    if (!out) throw Error("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

std::vector<MappingUnitRecord> readRecords(const std::string& dir) {
  std::vector<MappingUnitRecord> out;
  if (!fs::is_directory(dir + "/runs")) return out;
  for (const auto& e : fs::directory_iterator(dir + "/runs"))
    if (e.path().extension() == ".json")
      out.push_back(mb::unitRecordFromJson(bench::readText(e.path()), e.path()));
  return out;
}

}  // namespace

int runMappingSweep(const std::string& bench_file, const std::string& out_dir, const std::string& command,
                    const MappingSweepOptions& options) {
  std::vector<MappingUnit> all;
  const MappingLayout layout = mb::planMappingBench(bench_file, all);  // checked before any unit
  int shard_index = 1, shard_count = 1;
  if (!options.shard.empty()) bench::parseShard(options.shard, shard_index, shard_count);
  std::vector<MappingUnit> units;
  for (const MappingUnit& u : all)
    if (inShard(u.index, shard_index, shard_count)) units.push_back(u);

  const std::string out = out_dir.empty() ? "runs/" + fs::path(bench_file).stem().string() : out_dir;
  fs::create_directories(out);
  fs::remove_all(out + "/runs");  // units of an earlier sweep must not mix with these
  fs::create_directories(out + "/runs");
  MappingManifest m;
  static_cast<ManifestHeader&>(m) =
      ManifestHeader::startingNow("mapping", fs::path(bench_file).stem().string(),
                                  fs::absolute(bench_file).string(), fingerprintOf(bench_file), command);
  m.total_units = all.size();
  m.planned = units.size();
  m.shard_index = shard_index;
  m.shard_count = shard_count;
  m.layout = layout;
  std::ofstream(out + "/manifest.json") << toJson(m) << "\n";
  std::cout << command << "\n";
  const int jobs = std::max(1, options.jobs);
  std::cerr << "mavplan bench: " << units.size() << " units (run x scan source)"
            << (shard_count > 1 ? " (shard " + options.shard + " of " + std::to_string(all.size()) + ")" : "")
            << ", " << jobs << " job" << (jobs > 1 ? "s" : "") << " -> " << out << "\n";
  if (jobs > 1)
    std::cerr << "mavplan bench: note: --jobs " << jobs
              << ": units compete for cores and caches, so the times are not timing-grade (use --jobs 1)\n";

  const std::string exe = bench::selfExe();
  auto base = [&](std::size_t i) { return out + "/runs/" + std::to_string(units[i].index); };
  std::vector<bench::ProcessTask> tasks;
  for (std::size_t i = 0; i < units.size(); ++i) {
    bench::ProcessTask t;
    t.argv = {exe,        "bench-run",       m.bench_file,    "--index",    std::to_string(units[i].index),
              "--result", base(i) + ".json", "--fingerprint", m.fingerprint};
    t.log_path = base(i) + ".log";
    t.timeout_s = layout.timeout_s;
    tasks.push_back(std::move(t));
  }
  std::vector<MappingUnitRecord> records;
  bench::ProcessPoolHooks hooks;
  hooks.prepare = [&](std::size_t i) { fs::remove(base(i) + ".json"); };
  hooks.finished = [&](std::size_t i, const bench::ProcessEnd& end, std::string& note) {
    const std::string json = base(i) + ".json";
    MappingUnitRecord r;
    if (end.exited() && (end.exitCode() == 0 || end.exitCode() == 3) && fs::exists(json)) {
      r = mb::unitRecordFromJson(bench::readText(json), json);
    } else {
      r = failedRecord(units[i], bench::describeFailure(end, tasks[i]));
      writeRecord(json, r);  // so merge sees failed units too
    }
    note = "run " + std::to_string(r.run + 1) + " " + r.source + ": " +
           (r.failure.empty() ? std::to_string(r.points_per_scan) + " points per scan after crop + downsample"
                              : r.failure);
    const bool ok = r.failure.empty();
    records.push_back(std::move(r));
    return ok;
  };
  hooks.has_result = [&](std::size_t i) { return fs::exists(base(i) + ".json"); };
  hooks.discard = [&](std::size_t i) { fs::remove(base(i) + ".json"); };
  bench::ProcessPoolOptions po;
  po.jobs = jobs;
  const auto t0 = std::chrono::steady_clock::now();
  const bool interrupted = bench::runProcessPool(tasks, hooks, po);
  m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::ofstream(out + "/manifest.json") << toJson(m) << "\n";
  std::sort(records.begin(), records.end(),
            [](const MappingUnitRecord& a, const MappingUnitRecord& b) { return a.index < b.index; });
  writeAll(out, m, records, interrupted);
  return interrupted ? 130 : 0;
}

int runMappingChild(const std::string& bench_file, std::size_t index, const std::string& result,
                    const std::string& fingerprint) {
  if (!fingerprint.empty() && fingerprint != fingerprintOf(bench_file))
    throw ConfigError(bench_file + " changed since the sweep started (this unit would not match the others)");
  std::vector<MappingUnit> units;
  mb::planMappingBench(bench_file, units);
  if (index >= units.size()) throw ConfigError("bench-run: index " + std::to_string(index) + " out of range");
  MappingUnitRecord r;
  int status = 0;
  try {
    r = mb::runMappingUnit(bench_file, index);
  } catch (const std::exception& e) {
    r = failedRecord(units[index], std::string("error: ") + e.what());
    status = 3;
  }
  writeRecord(result, r);
  return status;
}

int runMappingMerge(const std::vector<std::string>& dirs, const std::string& out,
                    const std::string& command) {
  std::optional<MappingManifest> merged;
  std::map<std::size_t, MappingUnitRecord> records;
  double wall = 0.0;
  for (const std::string& dir : dirs) {
    const MappingManifest m = manifestFrom(dir + "/manifest.json");
    if (!merged)
      merged = m;
    else if (m.fingerprint != merged->fingerprint || m.total_units != merged->total_units)
      throw ConfigError(dir +
                        "/manifest.json: not a shard of the same mapping sweep (bench file differs from " +
                        dirs.front() + ")");
    merged->started_at = std::min(merged->started_at, m.started_at);
    wall += m.wall_s;
    for (MappingUnitRecord& r : readRecords(dir)) {
      const auto it = records.find(r.index);
      if (it != records.end() && (it->second.run != r.run || it->second.source != r.source))
        throw ConfigError(dir + ": unit " + std::to_string(r.index) +
                          " differs from the same unit in another shard");
      if (it == records.end() || (!it->second.failure.empty() && r.failure.empty())) records[r.index] = r;
    }
  }
  merged->shard_index = merged->shard_count = 1;
  merged->planned = merged->total_units;
  merged->wall_s = wall;
  merged->command = command;
  fs::create_directories(out + "/runs");
  std::vector<MappingUnitRecord> list;
  for (auto& [index, r] : records) {
    writeRecord(out + "/runs/" + std::to_string(index) + ".json", r);
    list.push_back(r);
  }
  std::ofstream(out + "/manifest.json") << toJson(*merged) << "\n";
  writeAll(out, *merged, list, false);
  const bool complete = list.size() == merged->total_units;
  std::cout << "merged " << list.size() << " of " << merged->total_units << " units from " << dirs.size()
            << " directories into " << out << (complete ? "" : " (incomplete)") << "\n";
  return complete ? 0 : 1;
}

}  // namespace mavplan::bench::mapping

// `mavplan bench` kind: mapping end to end on a tiny file (2 generated VLP-16 scans, 3 runs, two
// backends): --jobs and --shard over the units (run x scan source), `bench merge` equal to the
// unsharded sweep on every field that is not a time, bad input rejected before any unit.
#include "test_helpers.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace {

using mavplan::test::CliRun;
using mavplan::test::runCli;
using mavplan::test::writeTestFile;

const std::string kData = MAVPLAN_TEST_DATA_DIR;

std::string tinyMapping(const std::string& name, const std::string& backends_extra = "") {
  return writeTestFile(name + ".yaml",
                       "kind: mapping\nruns: 3\nqueries: 64\nquery_batch: 8\nscans: {vlp16: {count: 2}}\n"
                       "perception: {merge_scans: 1, obs_avoid_distance_m: 5.0, min_range_m: 0.3, "
                       "resolution_m: 0.2, ground: {method: none}}\n"
                       "backends:\n"
                       "  - {name: rtree, type: mavplan::RTreeMap, params: {resolution_m: 0.2}}\n"
                       "  - {name: ringbuffer, type: mavplan::RingBufferMap, params: {resolution_m: 0.2, "
                       "size_voxels: 64}}\n" +
                           backends_extra);
}

std::string outDir(const std::string& name) {
  const std::string dir = kData + "/bench_mapping_" + name;
  fs::remove_all(dir);
  return dir;
}

using Row = std::map<std::string, std::string>;

std::vector<Row> readCsv(const std::string& path) {  // no quoted fields in the mapping CSVs
  std::ifstream in(path);
  std::vector<Row> rows;
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out(1);
    for (char c : l)
      if (c == ',')
        out.emplace_back();
      else
        out.back() += c;
    return out;
  };
  if (!std::getline(in, line)) return rows;
  const auto header = split(line);
  while (std::getline(in, line)) {
    const auto f = split(line);
    EXPECT_EQ(f.size(), header.size()) << line;
    Row r;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) r[header[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

// The non-timing projection of a CSV: `cols` of every row, in order.
std::vector<std::string> project(const std::vector<Row>& rows, const std::vector<std::string>& cols) {
  std::vector<std::string> out;
  for (const Row& r : rows) {
    std::string key;
    for (const auto& c : cols) key += r.at(c) + "|";
    out.push_back(key);
  }
  return out;
}

}  // namespace

TEST(BenchMapping, ShardsMergedEqualTheUnshardedSweepOnCounts) {
  const std::string bench = tinyMapping("bench_mapping_shard");
  const std::string full = outDir("full"), s1 = outDir("s1"), s2 = outDir("s2"), merged = outDir("merged");
  const CliRun f = runCli("bench " + bench + " --out " + full + " --jobs 2");
  ASSERT_EQ(f.status, 0) << f.all();
  const CliRun a = runCli("bench " + bench + " --out " + s1 + " --shard 1/2");
  ASSERT_EQ(a.status, 0) << a.all();
  const CliRun b = runCli("bench " + bench + " --out " + s2 + " --shard 2/2");
  ASSERT_EQ(b.status, 0) << b.all();
  // Shard 1/2 ran units 0 and 2 (runs 1 and 3), shard 2/2 unit 1.
  EXPECT_TRUE(fs::exists(s1 + "/runs/0.json") && fs::exists(s1 + "/runs/2.json"));
  EXPECT_FALSE(fs::exists(s1 + "/runs/1.json"));
  EXPECT_TRUE(fs::exists(s2 + "/runs/1.json"));
  EXPECT_NE(std::ifstream(s1 + "/summary.md").peek(), EOF);
  const CliRun m = runCli("bench merge " + s1 + " " + s2 + " --out " + merged);
  ASSERT_EQ(m.status, 0) << m.all();
  EXPECT_NE(m.out.find("merged 3 of 3 units"), std::string::npos) << m.all();

  const auto rx = readCsv(full + "/results.csv"), ry = readCsv(merged + "/results.csv");
  ASSERT_EQ(rx.size(), 3u * 2u * 6u);  // runs x backends x metrics
  const std::vector<std::string> metric_keys = {"run", "scenario", "backend", "metric", "unit", "count"};
  EXPECT_EQ(project(rx, metric_keys), project(ry, metric_keys));
  const auto sx = readCsv(full + "/scans.csv"), sy = readCsv(merged + "/scans.csv");
  ASSERT_EQ(sx.size(), 3u * 2u * 2u);  // runs x scans x backends
  const std::vector<std::string> scan_keys = {"run",  "scenario",  "backend",
                                              "scan", "points_in", "points_inserted"};
  EXPECT_EQ(project(sx, scan_keys), project(sy, scan_keys));
  const auto ux = readCsv(full + "/summary.csv"), uy = readCsv(merged + "/summary.csv");
  const std::vector<std::string> summary_keys = {"scenario", "backend", "metric", "runs"};
  EXPECT_EQ(project(ux, summary_keys), project(uy, summary_keys));
  for (const Row& r : uy) EXPECT_EQ(r.at("runs"), "3") << r.at("backend") << " " << r.at("metric");
  // Both backends see the same scans through the same pipeline: the same points inserted.
  for (std::size_t i = 0; i + 1 < sy.size(); i += 2)
    EXPECT_EQ(sy[i].at("points_inserted"), sy[i + 1].at("points_inserted")) << i;

  // The merged rows are the shards' rows (timings included), not re-measured.
  const auto r1 = readCsv(s1 + "/results.csv");
  ASSERT_EQ(r1.size(), 2u * 2u * 6u);
  for (const Row& r : r1) {
    bool found = false;
    for (const Row& q : ry) found = found || q == r;
    EXPECT_TRUE(found) << r.at("run") << " " << r.at("backend") << " " << r.at("metric");
  }
  for (const char* f : {"/summary.md", "/insert_rtree.svg", "/insert_vlp16_all_backends.svg"})
    EXPECT_TRUE(fs::exists(merged + f)) << f;
  std::stringstream md;
  md << std::ifstream(merged + "/summary.md").rdbuf();
  EXPECT_NE(md.str().find("Units (run x scan source): 3 of 3;"), std::string::npos) << md.str();
  EXPECT_EQ(md.str().find("incomplete"), std::string::npos) << md.str();
}

TEST(BenchMapping, BadBackendOrKeyIsRejectedBeforeAnyUnit) {
  const std::string out = outDir("bad");
  const CliRun type =
      runCli("bench " + tinyMapping("bench_mapping_bad_type", "  - {name: x, type: mavplan::NoSuchMap}\n") +
             " --out " + out);
  EXPECT_EQ(type.status, 2) << type.all();
  EXPECT_NE(type.all().find("mavplan::NoSuchMap"), std::string::npos) << type.all();
  EXPECT_NE(type.all().find("mavplan::RTreeMap"), std::string::npos) << type.all();  // the known types
  EXPECT_FALSE(fs::exists(out)) << "no unit may start";

  const CliRun key = runCli(
      "bench " + writeTestFile("bench_mapping_bad_key.yaml", "kind: mapping\nrunz: 3\n") + " --out " + out);
  EXPECT_EQ(key.status, 2) << key.all();
  EXPECT_NE(key.all().find("runz"), std::string::npos) << key.all();
  EXPECT_FALSE(fs::exists(out));

  const CliRun flag = runCli("bench " + tinyMapping("bench_mapping_flag") + " --runs 2 --out " + out);
  EXPECT_EQ(flag.status, 2) << flag.all();
  EXPECT_FALSE(fs::exists(out));
  const CliRun shard = runCli("bench " + tinyMapping("bench_mapping_flag") + " --shard 3/2 --out " + out);
  EXPECT_EQ(shard.status, 2) << shard.all();
  EXPECT_FALSE(fs::exists(out));
}

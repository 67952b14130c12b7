// Bench file parsing (kind: planning). Two shapes, both strict (unknown keys are errors):
//   one experiment at the top level:   name, planners, reference, problems|worlds, runs, ...
//   several:                           name, seed, <defaults>, experiments: [{name, planners, ...}]
// Experiment keys given at the top level are defaults for every entry of `experiments`.
#include "planning.hpp"

#include "../kind.hpp"

#include <mavplan/config.hpp>
#include <mavplan/planning.hpp>
#include <mavplan/registry.hpp>
#include <mavplan/world_generator.hpp>
#include <mavplan/world_loader.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace mavplan::bench::planning {

namespace fs = std::filesystem;

const char* ruleName(Termination rule) {
  return rule == Termination::FirstSolution ? "first_solution" : "time_budget";
}

namespace {

const std::vector<std::string> kExperimentKeys = {
    "planners",    "reference",    "problems",        "worlds",   "runs",
    "termination", "time_limit_s", "memory_limit_mb", "timeout_s"};

// File paths or simple globs ("worlds/table1_boxes_*.yaml"), relative to the bench file.
std::vector<std::string> expandGlob(const ConfigNode& item) {
  const std::string path = item.resolvePath(item.asString());
  const fs::path p(path);
  const std::string name = p.filename().string();
  const auto star = name.find('*');
  if (star == std::string::npos) {
    if (!fs::exists(p)) item.fail("file not found: '" + path + "'");
    return {path};
  }
  std::vector<std::string> matches;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(p.parent_path(), ec)) {
    const std::string f = e.path().filename().string();
    if (f.size() >= name.size() - 1 && f.compare(0, star, name, 0, star) == 0 &&
        f.compare(f.size() - (name.size() - star - 1), std::string::npos, name, star + 1) == 0)
      matches.push_back(e.path().string());
  }
  if (matches.empty()) item.fail("no file matches '" + path + "'");
  std::sort(matches.begin(), matches.end());
  return matches;
}

struct Query {
  Vec3 start, goal;
};

std::vector<Query> readQueries(const ConfigNode& list) {
  std::vector<Query> out;
  for (const ConfigNode& q : list.elements()) {
    q.allowOnly({"start", "goal"});
    out.push_back({q.required("start").asVec3(), q.required("goal").asVec3()});
  }
  if (out.empty()) list.fail("list at least one query {start: [x, y, z], goal: [x, y, z]}");
  return out;
}

// Adds one problem per query of a world: <world>_q<i>, or just <world> with its own start/goal.
void addQueries(std::vector<Problem>& out, const std::string& world, const std::string& source,
                const std::function<PlanningProblem()>& load, const std::vector<Query>& queries) {
  if (queries.empty()) {
    out.push_back({world, world, source, load});
    return;
  }
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Query q = queries[i];
    out.push_back({world + "_q" + std::to_string(i), world, source, [load, q] {
                     PlanningProblem p = load();
                     p.start = q.start;
                     p.goal = q.goal;
                     return p;
                   }});
  }
}

bool isMapFile(const std::string& path) {
  const std::string ext = fs::path(path).extension().string();
  return ext == ".bt" || ext == ".ot" || ext == ".pcd";
}

void readWorldEntry(const ConfigNode& item, std::vector<Problem>& out) {
  if (item.isScalar()) {
    for (const std::string& file : expandGlob(item)) {
      if (isMapFile(file))
        item.fail(
            "'" + file +
            "' is a map, not a problem: write it as {name: NAME, world: {bounds: {min: [..], max: [..]}, "
            "octomap: FILE.bt | point_cloud: {file: FILE.pcd}}, robot: {...}, queries: [{start, goal}]}");
      addQueries(out, fs::path(file).stem().string(), file, [file] { return loadProblem(file); }, {});
    }
    return;
  }
  item.allowOnly({"problem", "generate", "seeds", "world", "robot", "name", "queries"});
  const std::vector<Query> queries =
      item.has("queries") ? readQueries(item.required("queries")) : std::vector<Query>{};
  const int forms = item.has("problem") + item.has("generate") + item.has("world");
  if (forms != 1)
    item.fail("a world entry needs exactly one of: problem (file), generate (boxes|forest), world");
  if (item.has("problem")) {
    for (const std::string& file : expandGlob(item.required("problem")))
      addQueries(
          out, fs::path(file).stem().string(), file, [file] { return loadProblem(file); }, queries);
  } else if (item.has("generate")) {
    const std::string generator = item.required("generate").asChoice({"boxes", "forest"});
    const ConfigNode seeds = item.required("seeds");
    std::vector<std::uint64_t> list;
    if (seeds.isSequence()) {
      for (const auto& s : seeds.elements()) list.push_back(static_cast<std::uint64_t>(s.asInt(0)));
    } else {
      seeds.allowOnly({"first", "count"});
      const auto first = static_cast<std::uint64_t>(seeds.getInt("first", 0, 0));
      const auto count = seeds.required("count").asInt(1, 100000);
      for (long long i = 0; i < count; ++i) list.push_back(first + static_cast<std::uint64_t>(i));
    }
    if (list.empty()) seeds.fail("list at least one seed");
    for (std::uint64_t seed : list) {
      const std::string name = generator + "_seed" + std::to_string(seed);
      auto load = [generator, seed, name] {
        GeneratedProblem g;
        if (generator == "boxes") {
          BoxesOptions o;
          o.seed = seed;
          g = generateBoxes(o);
        } else {
          ForestOptions o;
          o.seed = seed;
          g = generateForest(o);
        }
        PlanningProblem p = loadProblem(ConfigNode::parse(g.yaml, name));
        p.name = name;
        return p;
      };
      addQueries(out, name, "mavplan generate " + generator + " --seed " + std::to_string(seed), load,
                 queries);
    }
  } else {
    const std::string name = item.required("name").asString();
    if (queries.empty()) item.fail("a `world:` entry needs `queries: [{start: [x, y, z], goal: [x, y, z]}]`");
    const ConfigNode world = item.required("world");
    const ConfigNode robot = item.required("robot");
    const std::string source = world.isScalar() ? world.resolvePath(world.asString()) : item.file();
    auto load = [world, robot, name] {
      PlanningProblem p;
      p.name = name;
      p.source = world.file();
      p.world = world.isScalar() ? loadWorldFile(world.resolvePath(world.asString())) : loadWorld(world);
      p.robot = loadRobotBody(robot);
      return p;
    };
    addQueries(out, name, source, load, queries);
  }
}

// Reads an experiment's key from the entry, else the top level (defaults), else `fallback`.
struct Scoped {
  const ConfigNode& entry;
  const ConfigNode& root;
  std::optional<ConfigNode> get(const std::string& key) const {
    if (auto v = entry.optional(key)) return v;
    if (&entry != &root) return root.optional(key);
    return std::nullopt;
  }
};

Experiment readExperiment(const ConfigNode& entry, const ConfigNode& root, const std::string& default_name,
                          const PlannerRegistry* registry) {
  const Scoped s{entry, root};
  Experiment e;
  e.name = entry.getString("name", default_name);
  if (e.name.empty() || e.name.find_first_of("/\\ ;") != std::string::npos)
    entry.fail("experiment name '" + e.name + "' must be non-empty without '/', '\\', ';' or spaces");
  const auto planners = s.get("planners");
  if (!planners) entry.fail("missing key 'planners' (registry ids, see `mavplan planners`)");
  for (const ConfigNode& p : planners->elements()) {
    const std::string id = p.asString();
    if (registry) {
      const auto ids = registry->plannerIds();
      if (std::find(ids.begin(), ids.end(), id) == ids.end())
        p.fail("unknown planner id '" + id + "'; valid ids: " + joinList(ids));
    }
    if (std::find(e.planners.begin(), e.planners.end(), id) != e.planners.end())
      p.fail("planner '" + id + "' listed twice");
    e.planners.push_back(id);
  }
  if (e.planners.empty()) planners->fail("list at least one planner id");
  if (auto ref = s.get("reference")) {
    e.reference = ref->asString();
    if (std::find(e.planners.begin(), e.planners.end(), e.reference) == e.planners.end())
      ref->fail("reference '" + e.reference + "' is not one of the planners: " + joinList(e.planners));
  } else {
    e.reference = e.planners.front();
  }
  auto worlds = s.get("worlds");
  if (auto problems = s.get("problems")) {
    if (worlds) problems->fail("give either `problems` or `worlds`, not both");
    worlds = problems;
  }
  if (!worlds) entry.fail("missing key 'worlds' (problem files, globs, {generate: ...} or {world: ...})");
  for (const ConfigNode& item : worlds->elements()) readWorldEntry(item, e.problems);
  if (e.problems.empty()) worlds->fail("list at least one world");
  std::set<std::string> names;
  for (const auto& p : e.problems)
    if (!names.insert(p.name).second) worlds->fail("world/query name '" + p.name + "' occurs twice");
  if (auto v = s.get("runs")) e.runs = static_cast<int>(v->asInt(1, 1000000));
  if (auto v = s.get("termination"))
    e.rule = v->asChoice({"first_solution", "time_budget"}) == "first_solution" ? Termination::FirstSolution
                                                                                : Termination::TimeLimit;
  if (auto v = s.get("time_limit_s")) e.time_limit_s = v->asDouble(1e-3, 86400.0);
  if (auto v = s.get("memory_limit_mb")) e.memory_limit_mb = v->asDouble(0.0, 1e9);
  e.timeout_s = 3.0 * e.time_limit_s + 30.0;  // generous: startup, world loading, smoothing
  if (auto v = s.get("timeout_s")) {
    e.timeout_s = v->asDouble(1e-3, 1e7);
    if (e.timeout_s <= e.time_limit_s) v->fail("timeout_s must exceed time_limit_s");
  }
  return e;
}

}  // namespace

BenchSpec loadBenchSpec(const std::string& path, const Overrides& overrides, bool validate_worlds) {
  const ConfigNode root = ConfigNode::loadFile(path);
  std::vector<std::string> top = {"name", "kind", "planners_file", "seed", "experiments"};
  top.insert(top.end(), kExperimentKeys.begin(), kExperimentKeys.end());
  root.allowOnly(top);
  BenchSpec spec;
  spec.file = fs::absolute(path).string();
  spec.name = root.getString("name", fs::path(path).stem().string());
  spec.kind = benchFileKind(path);
  if (spec.kind != "planning") root.required("kind").fail("this parser reads kind: planning only");
  spec.planners_file = root.has("planners_file") ? root.resolvePath(root.required("planners_file").asString())
                                                 : PlannerRegistry::defaultFile();
  spec.seed = static_cast<std::uint64_t>(root.getInt("seed", 1, 0, ConfigNode::kIntMax));
  if (overrides.seed) spec.seed = *overrides.seed;

  // The registry only when validating: loading it creates OMPL random generators, and a run's
  // process must seed OMPL before that.
  std::optional<PlannerRegistry> registry;
  if (validate_worlds) registry = PlannerRegistry::fromFile(spec.planners_file);
  const PlannerRegistry* reg = registry ? &*registry : nullptr;

  if (auto list = root.optional("experiments")) {
    for (const ConfigNode& entry : list->elements()) {
      std::vector<std::string> keys = {"name"};
      keys.insert(keys.end(), kExperimentKeys.begin(), kExperimentKeys.end());
      entry.allowOnly(keys);
      spec.experiments.push_back(
          readExperiment(entry, root, spec.name + "_" + std::to_string(spec.experiments.size()), reg));
    }
    if (spec.experiments.empty()) list->fail("list at least one experiment");
    std::set<std::string> names;
    for (const auto& e : spec.experiments)
      if (!names.insert(e.name).second) list->fail("experiment name '" + e.name + "' occurs twice");
  } else {
    spec.experiments.push_back(readExperiment(root, root, spec.name, reg));
  }
  if (overrides.runs > 0)
    for (auto& e : spec.experiments) e.runs = overrides.runs;

  if (validate_worlds)
    for (const auto& e : spec.experiments)
      for (const auto& p : e.problems) {
        try {
          validateQuery(p.load());
        } catch (const Error& err) {
          throw ConfigError(spec.file + ": experiment '" + e.name + "', world '" + p.name +
                            "': " + err.what());
        }
      }

  // The planner registry is part of the sweep: a run must not see a registry edited mid-sweep.
  spec.fingerprint =
      textFingerprint({readText(spec.file), "|planners=" + readText(spec.planners_file),
                       "|runs=" + std::to_string(overrides.runs) + "|seed=" + std::to_string(spec.seed)});
  return spec;
}

std::uint32_t runSeed(std::uint64_t bench_seed, std::size_t index) {
  // splitmix64 of (seed, index): independent of sharding and job count. Never 0 (OMPL ignores 0).
  std::uint64_t z = bench_seed * 0x9E3779B97F4A7C15ull + index + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<std::uint32_t>(z % 2147483646ull) + 1u;
}

std::vector<RunSpec> makeRunList(const BenchSpec& spec) {
  std::vector<RunSpec> out;
  for (int e = 0; e < static_cast<int>(spec.experiments.size()); ++e) {
    const Experiment& x = spec.experiments[e];
    for (int r = 0; r < x.runs; ++r)
      for (int p = 0; p < static_cast<int>(x.problems.size()); ++p)
        for (int q = 0; q < static_cast<int>(x.planners.size()); ++q) {
          RunSpec run;
          run.index = out.size();
          run.experiment = e;
          run.problem = p;
          run.planner = q;
          run.run = r;
          run.seed = runSeed(spec.seed, run.index);
          out.push_back(run);
        }
  }
  return out;
}

std::vector<RunSpec> shardOf(const std::vector<RunSpec>& runs, int shard_index, int shard_count) {
  std::vector<RunSpec> out;
  for (const RunSpec& r : runs)
    if (inShard(r.index, shard_index, shard_count)) out.push_back(r);
  return out;
}

}  // namespace mavplan::bench::planning

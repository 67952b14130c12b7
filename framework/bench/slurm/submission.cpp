#include "submission.hpp"

#include "shell.hpp"

#include <mavplan/errors.hpp>

#include <nlohmann/json.hpp>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace mavplan::bench::slurm {

namespace fs = std::filesystem;

namespace {
constexpr double kClientTimeoutS = 30.0;  // Slurm's own MessageTimeout is 10 s

std::string localTime() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", std::localtime(&t));
  return buf;
}

// "12345" or "12345;cluster" (sbatch --parsable).
std::string jobIdOf(const std::string& output, const std::string& what) {
  std::string line = output.substr(0, output.find('\n'));
  line = line.substr(0, line.find(';'));
  if (line.empty() || line.find_first_not_of("0123456789") != std::string::npos)
    throw Error("sbatch " + what + " gave no job id: " + output);
  return line;
}
}  // namespace

void writeSubmission(const Submission& s) {
  nlohmann::json j;
  j["dir"] = s.dir;
  j["kind"] = s.kind;
  j["name"] = s.name;
  j["bench_file"] = s.bench_file;
  j["tasks"] = s.tasks;
  j["units"] = s.units;
  j["resumable"] = s.resumable;
  j["jobs"] = nlohmann::json::array();
  for (const Submitted& b : s.jobs)
    j["jobs"].push_back(
        {{"array_job", b.array_job}, {"merge_job", b.merge_job}, {"tasks", b.tasks}, {"at", b.at}});
  fs::create_directories(s.slurmDir());
  const std::string path = s.slurmDir() + "/submission.json", tmp = path + ".tmp";
  std::ofstream(tmp) << j.dump(2) << "\n";
  fs::rename(tmp, path);
}

Submission readSubmission(const std::string& dir) {
  const std::string path = dir + "/slurm/submission.json";
  std::ifstream f(path);
  if (!f)
    throw ConfigError(path + ": not found: " + dir +
                      " is not the --out of a `mavplan bench --slurm` submission");
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  if (!j.is_object()) throw ConfigError(path + ": damaged (not JSON)");
  try {
    Submission s;
    s.dir = fs::absolute(dir).lexically_normal().string();
    s.kind = j.at("kind");
    s.name = j.at("name");
    s.bench_file = j.at("bench_file");
    s.tasks = j.at("tasks");
    s.units = j.at("units");
    s.resumable = j.at("resumable");
    for (const auto& b : j.at("jobs"))
      s.jobs.push_back({b.at("array_job"), b.at("merge_job"), b.at("tasks"), b.at("at")});
    if (s.tasks < 1) throw ConfigError(path + ": tasks must be at least 1");
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path + ": damaged: " + e.what());
  }
}

std::vector<MissingShard> missingShards(const Submission& s) {
  std::vector<MissingShard> missing;
  for (int i = 1; i <= s.tasks; ++i) {
    std::ifstream f(s.statusFile(i));
    std::string status;
    if (!(f >> status)) {
      missing.push_back({i, "no exit status: queued, running, cancelled or killed (" + s.taskLog(i) + ")"});
    } else if (status != "0") {
      missing.push_back({i, "exited " + status + " (" + s.taskLog(i) + ")"});
    }
  }
  return missing;
}

std::string arrayList(const std::vector<MissingShard>& missing) {
  std::string list;
  for (const MissingShard& m : missing) list += (list.empty() ? "" : ",") + std::to_string(m.index);
  return list;
}

void requireController() {
  if (findOnPath("sbatch").empty())
    throw ConfigError(
        "no sbatch on the PATH: install Slurm's clients (Debian: slurm-client or slurm-wlm) or load your "
        "cluster's slurm module");
  const CommandResult ping = runCommand({"scontrol", "ping"}, kClientTimeoutS);
  if (ping.status != 0 || ping.output.find(" is UP") == std::string::npos)
    throw ConfigError(
        "no Slurm controller answers (`scontrol ping`: " +
        (ping.output.empty() ? std::string("no output") : ping.output.substr(0, ping.output.find('\n'))) +
        "): is slurmctld running, and SLURM_CONF or /etc/slurm/slurm.conf the cluster's?");
}

Submitted submitJobs(const Submission& s, const std::string& tasks) {
  Submitted b;
  b.tasks = tasks;
  b.at = localTime();
  const CommandResult array =
      runCommand({"sbatch", "--parsable", "--array=" + tasks, s.arrayScript()}, kClientTimeoutS);
  if (array.status != 0) throw Error("sbatch " + s.arrayScript() + " failed: " + array.output);
  b.array_job = jobIdOf(array.output, s.arrayScript());
  const CommandResult merge = runCommand(
      {"sbatch", "--parsable", "--dependency=afterany:" + b.array_job, s.mergeScript()}, kClientTimeoutS);
  if (merge.status != 0)
    throw Error("sbatch " + s.mergeScript() + " failed (the array job " + b.array_job +
                " is submitted): " + merge.output);
  b.merge_job = jobIdOf(merge.output, s.mergeScript());
  return b;
}

}  // namespace mavplan::bench::slurm

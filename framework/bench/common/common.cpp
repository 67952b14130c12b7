#include "common.hpp"
#include <mavplan/input_file.hpp>

#include <mavplan/errors.hpp>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cmath>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace mavplan::bench {

std::string fmt(double v, int precision) {
  if (std::isnan(v)) return "–";
  std::ostringstream out;
  out << std::fixed << std::setprecision(precision) << v;
  return out.str();
}

std::string hostName() {
  char name[256] = {};
  return gethostname(name, sizeof(name) - 1) == 0 && name[0] ? std::string(name) : std::string("UNKNOWN");
}

std::string cpuDescription() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " cores";
}

void parseShard(const std::string& text, int& index, int& count) {
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t a = 0, b = 0;
    index = std::stoi(text.substr(0, slash), &a);
    count = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw ConfigError("--shard '" + text + "': expected I/N, e.g. 1/4");
  }
  if (count < 1 || index < 1 || index > count) throw ConfigError("--shard '" + text + "': need 1 <= I <= N");
}

std::string readText(const std::string& path) {
  checkInputFile(path, kMaxConfigFileBytes);
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": file not found");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

std::string textFingerprint(const std::vector<std::string>& parts) {
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& part : parts)
    for (unsigned char c : part) h = (h ^ c) * 1099511628211ull;
  std::ostringstream s;
  s << std::hex << h;
  return s.str();
}

ManifestHeader ManifestHeader::startingNow(std::string kind, std::string bench_name, std::string bench_file,
                                           std::string fingerprint, std::string command) {
  ManifestHeader h;
  h.kind = std::move(kind);
  h.bench_name = std::move(bench_name);
  h.bench_file = std::move(bench_file);
  h.fingerprint = std::move(fingerprint);
  h.command = std::move(command);
  h.host = hostName();
  h.cpu = cpuDescription();
  h.started_at = utcNow();
  return h;
}

void writeManifestHeader(nlohmann::json& j, const ManifestHeader& h) {
  j["kind"] = h.kind;
  j["bench_name"] = h.bench_name;
  j["bench_file"] = h.bench_file;
  j["fingerprint"] = h.fingerprint;
  j["command"] = h.command;
  j["host"] = h.host;
  j["cpu"] = h.cpu;
  j["started_at"] = h.started_at;
  j["shard"] = {h.shard_index, h.shard_count};
  j["wall_s"] = h.wall_s;
}

ManifestHeader readManifestHeader(const nlohmann::json& j) {
  ManifestHeader h;
  h.kind = j.value("kind", std::string("planning"));
  h.bench_name = j.at("bench_name");
  h.bench_file = j.at("bench_file");
  h.fingerprint = j.at("fingerprint");
  h.command = j.at("command");
  h.host = j.at("host");
  h.cpu = j.at("cpu");
  h.started_at = j.at("started_at");
  h.shard_index = j.at("shard").at(0);
  h.shard_count = j.at("shard").at(1);
  h.wall_s = j.at("wall_s");
  return h;
}

}  // namespace mavplan::bench

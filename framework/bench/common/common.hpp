#pragma once
// What every bench kind shares besides the process pool and the plots: formatting, the
// machine's description, shards, file text and fingerprints, and the header fields every
// kind's manifest.json starts with (written and read here, once).
#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mavplan::bench {

std::string fmt(double v, int precision = 3);  // fixed; "–" for NaN
std::string hostName();
std::string cpuDescription();                                      // "AMD EPYC ..., 2 cores"
void parseShard(const std::string& text, int& index, int& count);  // "I/N"; ConfigError naming it
// Shard i of n (1-based): the units whose index % n == i - 1 (every kind's rule).
inline bool inShard(std::size_t index, int shard_index, int shard_count) {
  return static_cast<int>(index % static_cast<std::size_t>(shard_count)) == shard_index - 1;
}
std::string readText(const std::string& path);  // ConfigError when missing
std::string utcNow();                           // 2026-12-13T10:35:29Z
// FNV-1a over the parts, hex: shards must come from the same files (their text, not their names).
std::string textFingerprint(const std::vector<std::string>& parts);

// The first fields of every manifest.json. `kind` is absent from planning manifests written
// before kinds existed: readManifestHeader() takes that as "planning".
struct ManifestHeader {
  std::string kind, bench_name, bench_file, fingerprint, command, host, cpu, started_at;
  int shard_index = 1, shard_count = 1;
  double wall_s = 0.0;
  // A header for a sweep starting now on this machine.
  static ManifestHeader startingNow(std::string kind, std::string bench_name, std::string bench_file,
                                    std::string fingerprint, std::string command);
};
void writeManifestHeader(nlohmann::json& j, const ManifestHeader& header);
ManifestHeader readManifestHeader(const nlohmann::json& j);  // nlohmann exceptions on missing fields

}  // namespace mavplan::bench

#pragma once
// Every file mavplan reads is first checked here: it must exist, be a regular file (a FIFO
// would block forever, /dev/zero never ends, a directory is no file) and fit its size cap, so
// no input can hang a read or exhaust memory before a parser sees it.
#include <cstdint>
#include <string>

namespace mavplan {

inline constexpr std::uintmax_t kMaxConfigFileBytes = std::uintmax_t(16) << 20;  // YAML, CSV: 16 MiB
inline constexpr std::uintmax_t kMaxDataFileBytes = std::uintmax_t(4) << 30;     // maps, clouds, scans: 4 GiB

// Why `path` cannot be read as an input of at most max_bytes ("file not found", "is a FIFO,
// expected a regular file", "is 20.0 GiB, more than the 4.0 GiB an input may be"), or "".
std::string inputFileProblem(const std::string& path, std::uintmax_t max_bytes);

// Throws ConfigError("<what> <path>: <problem>") when inputFileProblem finds one.
void checkInputFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what = "file");

}  // namespace mavplan

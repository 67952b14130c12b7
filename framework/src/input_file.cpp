#include <mavplan/errors.hpp>
#include <mavplan/input_file.hpp>

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace mavplan {

namespace {
std::string size(std::uintmax_t bytes) {
  char b[32];
  if (bytes >= (std::uintmax_t(1) << 30))
    std::snprintf(b, sizeof b, "%.1f GiB", double(bytes) / double(std::uintmax_t(1) << 30));
  else
    std::snprintf(b, sizeof b, "%.1f MiB", double(bytes) / double(1 << 20));
  return b;
}
}  // namespace

std::string inputFileProblem(const std::string& path, std::uintmax_t max_bytes) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0)
    return errno == ENOENT || errno == ENOTDIR ? "file not found"
                                               : std::string("cannot stat: ") + std::strerror(errno);
  if (S_ISDIR(st.st_mode)) return "is a directory, expected a regular file";
  if (S_ISFIFO(st.st_mode)) return "is a FIFO, expected a regular file";
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode)) return "is a device, expected a regular file";
  if (S_ISSOCK(st.st_mode)) return "is a socket, expected a regular file";
  if (!S_ISREG(st.st_mode)) return "is not a regular file";
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    return "is " + size(st.st_size) + ", more than the " + size(max_bytes) + " such an input may be";
  return "";
}

void checkInputFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  if (const std::string why = inputFileProblem(path, max_bytes); !why.empty())
    throw ConfigError(what + " " + path + ": " + why);
}

}  // namespace mavplan

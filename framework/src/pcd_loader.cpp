#include "pcd_loader.hpp"

#include <mavplan/input_file.hpp>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace mavplan::detail {

namespace {

constexpr std::uint64_t kMaxPoints = 100'000'000;

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("point cloud file " + path + ": " + why);
}

// PCL's reader trusts the header: a bit-flipped one crashes it (no FIELDS), makes it allocate
// WIDTH x HEIGHT points whatever the file holds, or silently yields zeros for x, y, z stored as
// anything but float32. So the header is parsed and checked against the file first.
void checkHeader(const std::string& path) {
  checkInputFile(path, kMaxDataFileBytes, "point cloud file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be opened");
  in.seekg(0, std::ios::end);
  const std::uint64_t file_bytes = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  std::map<std::string, std::vector<std::string>> h;
  std::string line, data;
  for (int lines = 0; lines < 200 && std::getline(in, line); ++lines) {
    if (line.size() > 4096) fail(path, "not a .pcd file (a header line longer than 4 KB)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string key, v;
    fields >> key;
    while (fields >> v) h[key].push_back(v);
    if (key == "DATA") {
      data = h[key].empty() ? "" : h[key][0];
      break;
    }
  }
  if (data.empty()) fail(path, "not a valid .pcd header (no DATA line)");
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    fail(path, "DATA must be ascii, binary or binary_compressed, not '" + data + "'");
  const std::uint64_t header_bytes = static_cast<std::uint64_t>(in.tellg());

  const auto& names = h["FIELDS"];
  if (names.empty() || names.size() > 256) fail(path, "needs FIELDS (1 to 256 of them)");
  const auto& sizes = h["SIZE"];
  const auto& types = h["TYPE"];
  std::vector<std::string> counts = h["COUNT"];
  if (counts.empty()) counts.assign(names.size(), "1");
  if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size())
    fail(path, "FIELDS, SIZE, TYPE and COUNT must list as many entries each");
  auto number = [&](const std::string& text, const char* key) {
    std::uint64_t v = 0;
    std::size_t used = 0;
    try {
      v = std::stoull(text, &used);
    } catch (const std::exception&) {
      fail(path, std::string(key) + " '" + text + "' is not a non-negative integer");
    }
    if (used != text.size() || text[0] == '-')
      fail(path, std::string(key) + " '" + text + "' is not a non-negative integer");
    return v;
  };
  std::uint64_t point_bytes = 0, values = 0;
  int xyz = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::uint64_t size = number(sizes[i], "SIZE"), count = number(counts[i], "COUNT");
    if (size != 1 && size != 2 && size != 4 && size != 8)
      fail(path, "SIZE " + sizes[i] + " is not 1, 2, 4 or 8");
    if (types[i] != "F" && types[i] != "I" && types[i] != "U")
      fail(path, "TYPE " + types[i] + " is not F, I or U");
    if (count < 1 || count > 1'000'000) fail(path, "COUNT " + counts[i] + " is not in [1, 1000000]");
    if (names[i] == "x" || names[i] == "y" || names[i] == "z") {
      if (types[i] != "F" || size != 4 || count != 1)
        fail(path, "field " + names[i] + " must be a single float32 (TYPE F, SIZE 4, COUNT 1)");
      ++xyz;
    }
    point_bytes += size * count;
    values += count;
  }
  if (xyz != 3) fail(path, "needs fields x, y and z");
  if (h["WIDTH"].size() != 1 || h["HEIGHT"].size() != 1) fail(path, "needs WIDTH and HEIGHT");
  const std::uint64_t width = number(h["WIDTH"][0], "WIDTH"), height = number(h["HEIGHT"][0], "HEIGHT");
  if (width > kMaxPoints || height > kMaxPoints || width * height > kMaxPoints)
    fail(path, "WIDTH x HEIGHT is more than 100,000,000 points");
  const std::uint64_t points = width * height;
  if (!h["POINTS"].empty() && number(h["POINTS"][0], "POINTS") != points)
    fail(path, "POINTS must equal WIDTH x HEIGHT");
  const std::uint64_t body = file_bytes - std::min(file_bytes, header_bytes);
  if (data == "binary" && points * point_bytes > body)
    fail(path, "truncated (" + std::to_string(points) + " points of " + std::to_string(point_bytes) +
                   " bytes need more than the " + std::to_string(body) + " bytes after its header)");
  if (data == "ascii" && points * values * 2 > body + 1)
    fail(path, "truncated (" + std::to_string(points) + " points cannot fit in " + std::to_string(body) +
                   " bytes of text)");
  if (data == "binary_compressed") {
    std::uint32_t sizes_of[2] = {0, 0};  // compressed, uncompressed
    if (body < 8 || !in.read(reinterpret_cast<char*>(sizes_of), sizeof sizes_of))
      fail(path, "truncated (no compressed block sizes)");
    if (sizes_of[1] != points * point_bytes || sizes_of[0] > body - 8)
      fail(path, "corrupt (its compressed block sizes disagree with its header or the file)");
  }
}

}  // namespace

std::vector<Vec3> loadPcdPoints(const std::string& path) {
  checkHeader(path);
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_offset = 0;
  if (reader.readHeader(path, header, origin, orientation, version, data_type, data_offset) != 0)
    fail(path, "not a valid .pcd header");
  if (static_cast<std::size_t>(header.width) * header.height == 0) return {};

  pcl::PointCloud<pcl::PointXYZ> cloud;
  if (reader.read(path, cloud) != 0) fail(path, "corrupt or truncated .pcd");
  std::vector<Vec3> points;
  points.reserve(cloud.size());
  for (const auto& p : cloud.points) points.emplace_back(p.x, p.y, p.z);
  return points;
}

}  // namespace mavplan::detail

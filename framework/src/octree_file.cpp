#include "octree_file.hpp"

#include "octomap_quiet.hpp"

#include <mavplan/input_file.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mavplan::detail {

namespace {

constexpr int kTreeDepth = 16;  // OctoMap's fixed depth: nodes at depth 16 are leaves

struct Header {
  std::string id;
  double res = std::nan("");
  long long size = -1;
  std::size_t data_offset = 0;  // first byte after the "data" line
};

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error("OctoMap file " + path + ": " + why);
}

// The text header liboctomap writes: a magic first line, then `id`, `size`, `res` and `data`
// lines (comments start with '#').
Header readHeader(const std::string& bytes, const std::string& magic, const std::string& path) {
  Header h;
  std::size_t pos = 0;
  auto nextLine = [&](std::string& line) {
    if (pos >= bytes.size()) return false;
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos || end - pos > 1024) return false;
    line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = end + 1;
    return true;
  };
  std::string line;
  if (!nextLine(line) || line.compare(0, magic.size(), magic) != 0)
    fail(path, "not an OctoMap file (its first line is not '" + magic + "')");
  for (int lines = 0; lines < 100 && nextLine(line); ++lines) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    if (key == "data") {
      h.data_offset = pos;
      if (h.id.empty()) fail(path, "its header has no 'id' line");
      if (h.size < 0) fail(path, "its header has no valid 'size' line");
      if (!(h.res >= 1e-4 && h.res <= 1e3)) fail(path, "its resolution (res) must be in [0.0001, 1000] m");
      return h;
    }
    if (key == "id") fields >> h.id;
    if (key == "size" && !(fields >> h.size)) h.size = -1;
    if (key == "res" && !(fields >> h.res)) h.res = std::nan("");
  }
  fail(path, "its header does not end in a 'data' line");
}

// Counts of a walked node structure.
struct Walk {
  std::size_t nodes = 0, occupied_leaves = 0;
};

// .bt: each inner node is two bytes, two bits per child (01 free leaf, 10 occupied leaf, 11
// inner node, 00 none), children's records follow depth first.
Walk walkBinary(const std::string& bytes, std::size_t pos, const std::string& path) {
  Walk w;
  w.nodes = 1;
  std::vector<int> stack{0};  // depths of inner nodes whose record is still to be read
  while (!stack.empty()) {
    const int depth = stack.back();
    stack.pop_back();
    if (pos + 2 > bytes.size()) fail(path, "truncated (its data ends inside the tree)");
    const unsigned char c[2] = {static_cast<unsigned char>(bytes[pos]),
                                static_cast<unsigned char>(bytes[pos + 1])};
    pos += 2;
    int inner[8], n_inner = 0;
    for (int i = 0; i < 8; ++i) {
      const unsigned bits = (c[i / 4] >> (2 * (i % 4))) & 3u;
      if (bits == 0) continue;
      ++w.nodes;
      if (bits == 2) ++w.occupied_leaves;
      if (bits == 3) inner[n_inner++] = i;
    }
    if (n_inner > 0 && depth + 1 >= kTreeDepth) fail(path, "corrupt (its nodes nest deeper than 16 levels)");
    if (w.nodes > kMaxOctreeNodes) fail(path, "corrupt or too large (more than 50,000,000 nodes)");
    for (int k = n_inner - 1; k >= 0; --k) stack.push_back(depth + 1);  // read in child order
  }
  return w;
}

// .ot: each node is its value (float log-odds) and a byte of child flags, depth first.
Walk walkFull(const std::string& bytes, std::size_t pos, const std::string& path) {
  Walk w;
  std::vector<int> stack{0};
  while (!stack.empty()) {
    const int depth = stack.back();
    stack.pop_back();
    if (pos + 5 > bytes.size()) fail(path, "truncated (its data ends inside the tree)");
    float value;
    std::memcpy(&value, bytes.data() + pos, sizeof value);
    const unsigned char children = static_cast<unsigned char>(bytes[pos + 4]);
    pos += 5;
    ++w.nodes;
    if (!std::isfinite(value)) fail(path, "corrupt (a node's occupancy is not a finite number)");
    if (children == 0 && value > 0.0f) ++w.occupied_leaves;  // log-odds > 0: occupied
    if (children != 0 && depth + 1 > kTreeDepth) fail(path, "corrupt (its nodes nest deeper than 16 levels)");
    if (w.nodes > kMaxOctreeNodes) fail(path, "corrupt or too large (more than 50,000,000 nodes)");
    for (int i = 7; i >= 0; --i)
      if (children & (1u << i)) stack.push_back(depth + 1);
  }
  return w;
}

}  // namespace

std::unique_ptr<octomap::OcTree> readOctreeFile(const std::string& path) {
  const bool binary = path.size() >= 3 && path.compare(path.size() - 3, 3, ".bt") == 0;
  checkInputFile(path, std::uintmax_t(1) << 30, "OctoMap file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot be opened");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  const Header h = readHeader(bytes, binary ? "# Octomap OcTree binary file" : "# Octomap OcTree file", path);
  if (h.id != "OcTree") fail(path, "holds a " + h.id + ", expected an OcTree");
  const Walk w = binary ? walkBinary(bytes, h.data_offset, path) : walkFull(bytes, h.data_offset, path);
  if (static_cast<long long>(w.nodes) != h.size)
    fail(path, "corrupt (its header says " + std::to_string(h.size) + " nodes, its data holds " +
                   std::to_string(w.nodes) + ")");
  if (w.occupied_leaves == 0)
    fail(path, "holds no occupied voxel (an empty map is refused: it would let a planner through anything)");

  const QuietOctomap quiet;
  std::istringstream stream(bytes);
  std::unique_ptr<octomap::OcTree> tree;
  if (binary) {
    tree = std::make_unique<octomap::OcTree>(h.res);
    if (!tree->readBinary(stream)) fail(path, "liboctomap could not read it");
  } else {
    std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(stream));
    auto* octree = dynamic_cast<octomap::OcTree*>(any.get());
    if (!octree) fail(path, "liboctomap could not read it");
    any.release();
    tree.reset(octree);
  }
  if (tree->size() != w.nodes) fail(path, "liboctomap read a different tree than its data describes");
  return tree;
}

}  // namespace mavplan::detail

#pragma once
// Internal: OctoMap files (.bt binary, .ot full) read as a damaged file may come. liboctomap
// trusts its input: a truncated or bit-flipped data section makes it read past the end with
// stale bytes and grow the tree without bound (a 653-byte .bt reached 4 GB), and a bad `res`
// divides by zero. So the header and the whole node structure are checked here first, in
// memory, without recursion; only a file that passes reaches liboctomap.
#include <octomap/OcTree.h>

#include <memory>
#include <string>

namespace mavplan::detail {

inline constexpr std::size_t kMaxOctreeNodes = 50'000'000;  // ~1.5 GB of OcTree nodes

// The tree in `path` (.bt or .ot by extension), or std::runtime_error naming the file and what
// is wrong with it: not an OctoMap file, another tree type, a resolution outside 0.1 mm–1 km,
// truncated, nested deeper than OctoMap's 16 levels, more than kMaxOctreeNodes nodes, a node
// count that disagrees with the header, non-finite occupancies, or no occupied voxel at all (an
// empty map is refused, never taken as free space).
std::unique_ptr<octomap::OcTree> readOctreeFile(const std::string& path);

}  // namespace mavplan::detail

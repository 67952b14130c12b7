// Map files a world may name (.bt, .ot, .pcd): the first byte picks the format, the rest is the
// file. A damaged file is a mavplan::Error, never a crash or an unbounded allocation; one the
// loader accepts must hold at least one obstacle (an empty world is never taken for a map).
#include "fuzz_common.hpp"

#include <mavplan/config.hpp>
#include <mavplan/world_loader.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kinds[] = {".bt", ".ot", ".pcd"};
  const std::string ext = kinds[data[0] % 3];
  const std::string path =
      mavplan::fuzz::writeScratch("worlds", "fuzzed" + ext, mavplan::fuzz::text(data + 1, size - 1));
  const std::string key = ext == ".pcd" ? "point_cloud: {file: " + path + ", resolution_m: 0.25}"
                                        : "octomap: " + path;
  try {
    const mavplan::LoadedWorld world =
        mavplan::loadWorld(mavplan::ConfigNode::parse("bounds: {min: [0, 0, 0], max: [10, 10, 10]}\n" + key));
    if (world.obstacles->obstacleCount() == 0) __builtin_trap();  // accepted as an empty world
  } catch (const mavplan::Error&) {
  }
  return 0;
}

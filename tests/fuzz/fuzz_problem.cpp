// Problem and world YAML (world_loader.hpp): any text is a problem or a mavplan::Error.
#include "fuzz_common.hpp"

#include <mavplan/world_loader.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Written next to config/problems (linked), so ../worlds/wall_gap.bt resolves.
  const std::string path = mavplan::fuzz::writeScratch("problems", "fuzzed.yaml", mavplan::fuzz::text(data, size));
  try {
    mavplan::loadProblem(path);
  } catch (const mavplan::Error&) {
  }
  return 0;
}
